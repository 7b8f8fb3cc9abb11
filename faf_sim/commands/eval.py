"""`faf-sim eval`: per-task success rates of a policy (paper Table 3 layout, Wilson 95% CIs)."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from faf_sim.commands.errors import (
    UserError,
    non_negative_float,
    output_dir,
    output_file,
    positive_int,
    require_run_dir,
    shard,
    task_list,
)
from faf_sim.eval.provenance import git_commit, software_versions


def register(subparsers) -> None:
    from faf_sim.eval.rollout import POLICIES

    p = subparsers.add_parser(
        "eval",
        help="per-task success rates of a policy (Table 3 layout, Wilson 95%% intervals)",
        description="Runs N episodes per task with seeds S..S+N-1, each until success or "
        "max_episode_steps, prints the success table (rows: policies, columns: tasks + Avg., "
        "in %%) and writes a JSON report (and a Markdown table next to it).",
    )
    p.add_argument("--policy", required=True, choices=sorted(POLICIES))
    p.add_argument(
        "--policy-run",
        default=None,
        metavar="RUN",
        help="learned policies: the train-policy run (its snapshots/<run>_stepS/ too)",
    )
    p.add_argument(
        "--flow-run",
        default=None,
        metavar="RUN",
        help="faf, fm, diffusion: the train-flow run that generates each episode's flow",
    )
    p.add_argument(
        "--goal-cache",
        default=None,
        metavar="DIR",
        help="learned policies: keep each episode's goal (G, the reference flow: an expert run "
        "on a twin) here and reuse it in later evals of the same seeds",
    )
    p.add_argument(
        "--threads",
        type=positive_int,
        default=None,
        help="torch threads per worker for learned policies (default: cores / workers)",
    )
    p.add_argument(
        "--ode-steps",
        type=positive_int,
        default=None,
        help="learned policies: Euler steps of the action ODE per chunk (default: the policy "
        "run's, 10 in its presets); fewer make a call cheaper",
    )
    p.add_argument(
        "--execute",
        type=positive_int,
        default=None,
        help="learned policies: actions of each chunk executed before the next call (default: "
        "the policy run's, 8 of 16 in its presets); at most the run's chunk",
    )
    p.add_argument(
        "--noise-scale",
        type=non_negative_float,
        default=None,
        help="learned policies: scale of the action ODE's starting noise (default: the policy "
        "run's, 1, which samples the learned chunk distribution); 0 starts each chunk at the "
        "noise's mean, a deterministic chunk near the distribution's mode",
    )
    p.add_argument(
        "--gripper-draws",
        type=positive_int,
        default=None,
        help="learned policies: chunks drawn per call in one batch; the executed chunk takes "
        "the first draw's poses and the median of the N draws' gripper commands, a vote on "
        "when to close (default: the policy run's, 1)",
    )
    p.add_argument(
        "--temporal-ensemble",
        type=non_negative_float,
        default=None,
        metavar="M",
        help="learned policies: ACT's temporal ensemble: each step executes the mean of every "
        "stored chunk's action for it, weighted exp(-M i) from the oldest chunk (i = 0); a "
        "chunk is still predicted every --execute steps (ACT: --execute 1, M 0.01). Default: "
        "the policy run's, off",
    )
    p.add_argument(
        "--prop-contacts",
        choices=("firm", "soft"),
        default=None,
        help="the light props' contacts of the episodes' envs (faf_sim/scene/contacts.py; "
        "default: a learned policy's training data's, the env default firm for expert and "
        "random); soft is the physics of results/ made before the firm contacts",
    )
    p.add_argument(
        "--tasks", type=task_list, default="all", help='"all" (the 13 benchmark tasks) or Name,Name'
    )
    p.add_argument("--episodes", type=positive_int, default=20, help="episodes per task")
    p.add_argument("--seed-start", type=int, default=0, help="first seed S")
    p.add_argument("--workers", type=positive_int, default=1, help="processes (spawn)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--shard",
        type=shard,
        default=(0, 1),
        metavar="i/n",
        help="run only the seeds whose index (0..N-1) is i modulo n",
    )
    p.add_argument("--json", required=True, help="output JSON path")
    p.add_argument("--markdown", default=None, help="Markdown table (default: JSON path .md)")
    p.add_argument(
        "--label",
        default=None,
        help="the row's name in eval-table (default: the policy's), e.g. oracle@step1000 for a "
        "snapshot",
    )
    p.add_argument(
        "--video",
        default=None,
        metavar="DIR",
        help="one mp4 per episode here (learned policies: the conditioning over head_fixed "
        "frame 0 beside the policy's cameras)",
    )
    p.set_defaults(func=run)


def policy_request(args: argparse.Namespace):
    """The policy to run, for a learned one what its runs are (checked before any episode runs:
    a missing run, a run of the wrong kind or of another conditioning is refused), and the env
    physics its episodes run with."""
    import os

    from faf_sim.eval.rollout import LEARNED_POLICIES, PolicyRequest

    if args.policy not in LEARNED_POLICIES:
        inference = (
            args.ode_steps, args.execute, args.noise_scale, args.gripper_draws,
            args.temporal_ensemble,
        )  # fmt: skip
        if args.policy_run or args.flow_run or any(v is not None for v in inference):
            raise UserError(
                f"--policy {args.policy} takes no --policy-run, --flow-run, --ode-steps, "
                "--execute, --noise-scale, --gripper-draws or --temporal-ensemble"
            )
        request = PolicyRequest(args.policy, prop_contacts=args.prop_contacts)
        return request, None, env_physics(**request.env_overrides())
    if not args.policy_run:
        raise UserError(f"--policy {args.policy} needs --policy-run RUN (faf-sim train-policy)")
    require_run_dir(args.policy_run, "--policy-run")
    if args.flow_run:
        require_run_dir(args.flow_run, "--flow-run")
    from faf_sim.agents.policy.actor import RunError, check_runs, run_summary

    try:
        cfg, _ = check_runs(args.policy, args.policy_run, args.flow_run)
    except RunError as err:
        raise UserError(str(err)) from None
    if args.execute and args.execute > cfg.chunk:
        raise UserError(
            f"--execute {args.execute}: more than the {cfg.chunk} actions of a chunk of "
            f"--policy-run {args.policy_run}"
        )
    threads = args.threads or max(1, (os.cpu_count() or 1) // args.workers)
    if args.goal_cache:
        output_dir(Path(args.goal_cache), "--goal-cache")
    request = PolicyRequest(
        args.policy,
        args.policy_run,
        args.flow_run,
        threads,
        args.goal_cache,
        args.ode_steps,
        args.execute,
        args.noise_scale,
        args.prop_contacts,
        args.gripper_draws,
        args.temporal_ensemble,
    )
    runs = {"policy": run_summary(args.policy_run)}
    if args.flow_run:
        runs["flow"] = run_summary(args.flow_run)
    return request, runs, env_physics(**{**cfg.data_physics(), **request.env_overrides()})


def env_physics(**given) -> dict[str, Any]:
    """The env settings the episodes run with: a learned policy's come from its training data,
    a scripted one's are the env's defaults (faf_sim.envs.base_env.FafEnv)."""
    import inspect

    from faf_sim.envs.base_env import FafEnv

    params = inspect.signature(FafEnv.__init__).parameters
    return {key: given.get(key, params[key].default) for key in PHYSICS_KEYS}


PHYSICS_KEYS = ("gaze", "ik_feedback", "prop_contacts")


def run(args: argparse.Namespace) -> int:
    import faf_sim
    from faf_sim.eval.rollout import run_episodes
    from faf_sim.eval.success_stats import summarize_episodes
    from faf_sim.eval.tables import order_tasks, success_table

    names = order_tasks(args.tasks)
    request, runs, physics = policy_request(args)
    index, count = args.shard
    all_seeds = [args.seed_start + i for i in range(args.episodes)]
    seeds = [s for i, s in enumerate(all_seeds) if i % count == index]
    if not seeds:
        raise UserError(f"shard {index}/{count} of {args.episodes} episodes has no seeds")
    output_file(args.json, "--json")
    video_dir = None
    if args.video:
        video_dir = str(Path(args.video))
        Path(video_dir).mkdir(parents=True, exist_ok=True)

    jobs = [(name, seed) for name in names for seed in seeds]
    commit = git_commit()  # read before the run: the code the episodes ran on
    start = time.perf_counter()
    results = run_episodes(request, jobs, args.workers, video_dir, progress=not args.no_progress)
    episodes = [r.to_dict() for r in results]
    summary = summarize_episodes(episodes, names)
    report: dict[str, Any] = {
        "policy": args.policy,
        "label": args.label or args.policy,
        **summary,
        "seeds": seeds,
        "seed_start": args.seed_start,
        "episodes_per_task": args.episodes,
        "shard": {"index": index, "count": count},
        "workers": args.workers,
        # torch's threads per worker (a learned policy's; None for scripted ones): it changes
        # the float sums, so an episode is reproduced bit for bit only with the same count
        "threads": request.threads,
        "wall_s": time.perf_counter() - start,
        "faf_sim_version": faf_sim.__version__,
        "git_commit": commit,
        "software": software_versions(commit=False),
        "command_line": shlex.join(sys.argv),
        "args": {k: v for k, v in vars(args).items() if k != "func"},
        "video_dir": video_dir,
        "runs": runs,
        "env_physics": physics,  # gaze, IK feedback and prop contacts of the episodes' envs
        "episodes": episodes,
    }
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2) + "\n")
    label = args.label or args.policy
    table = success_table({label: report}, names)
    title = f"Success rates [%], {label}, seeds {seeds[0]}..{seeds[-1]}"
    if count > 1:
        title += f" (shard {index}/{count}: {len(seeds)} of {args.episodes} per task)"
    markdown = "\n".join(
        [
            title,
            "",
            table,
            "",
            "Wilson 95% intervals:",
            "",
            success_table({label: report}, names, show_ci=True),
            "",
        ]
    )
    Path(args.markdown or out.with_suffix(".md")).write_text(markdown)
    print(title)
    print(table)
    errors = [r for r in results if r.error]
    if errors:
        counts = {name: sum(r.task == name for r in errors) for name in names}
        listed = ", ".join(f"{name} {n}/{len(seeds)}" for name, n in counts.items() if n)
        print(f"\nepisodes that raised (counted as failures): {listed}", file=sys.stderr)
        for name in (name for name, n in counts.items() if n):  # the first traceback of each
            first = next(r for r in errors if r.task == name)
            print(f"\n{name} seed {first.seed}:\n{first.error}", file=sys.stderr)
        return 1
    return 0
