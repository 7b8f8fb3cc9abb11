"""`faf-sim eval`: per-task success rates of a policy (paper Table 3 layout, Wilson 95% CIs)."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from faf_sim.eval.provenance import git_commit


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not >= 1")
    return value


def parse_shard(text: str) -> tuple[int, int]:
    """Parse "i/n" into (i, n), 0 <= i < n."""
    try:
        index, count = (int(part) for part in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"shard {text!r} is not of the form i/n (e.g. 0/4)"
        ) from None
    if count < 1 or not 0 <= index < count:
        raise argparse.ArgumentTypeError(f"shard {text!r} needs n >= 1 and 0 <= i < n")
    return index, count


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
    p.add_argument("--tasks", default="all", help='"all" (the 13 benchmark tasks) or Name,Name')
    p.add_argument("--episodes", type=positive_int, default=20, help="episodes per task")
    p.add_argument("--seed-start", type=int, default=0, help="first seed S")
    p.add_argument("--workers", type=positive_int, default=1, help="processes (spawn)")
    p.add_argument(
        "--shard",
        type=parse_shard,
        default=(0, 1),
        metavar="i/n",
        help="run only the seeds whose index (0..N-1) is i modulo n",
    )
    p.add_argument("--json", required=True, help="output JSON path")
    p.add_argument("--markdown", default=None, help="Markdown table (default: JSON path .md)")
    p.add_argument("--video", default=None, metavar="DIR", help="one mp4 per episode here")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import faf_sim
    from faf_sim.eval.rollout import run_episodes
    from faf_sim.eval.success_stats import summarize_episodes
    from faf_sim.eval.tables import order_tasks, success_table
    from faf_sim.registry import resolve_task_names
    from faf_sim.registry import tasks as registered_tasks

    try:
        names = resolve_task_names(args.tasks)
    except ValueError as err:
        print(f"faf-sim eval: {err}", file=sys.stderr)
        return 2
    if not names:
        print(
            "faf-sim eval: --tasks all, but no benchmark task is registered yet (registered: "
            f"{', '.join(registered_tasks()) or 'none'}); name tasks with --tasks Name,Name",
            file=sys.stderr,
        )
        return 2
    names = order_tasks(names)
    index, count = args.shard
    all_seeds = [args.seed_start + i for i in range(args.episodes)]
    seeds = [s for i, s in enumerate(all_seeds) if i % count == index]
    if not seeds:
        print(
            f"faf-sim eval: shard {index}/{count} of {args.episodes} episodes has no seeds",
            file=sys.stderr,
        )
        return 2
    video_dir = None
    if args.video:
        video_dir = str(Path(args.video))
        Path(video_dir).mkdir(parents=True, exist_ok=True)

    jobs = [(name, seed) for name in names for seed in seeds]
    commit = git_commit()  # read before the run: the code the episodes ran on
    start = time.perf_counter()
    results = run_episodes(args.policy, jobs, args.workers, video_dir)
    episodes = [r.to_dict() for r in results]
    summary = summarize_episodes(episodes, names)
    report: dict[str, Any] = {
        "policy": args.policy,
        **summary,
        "seeds": seeds,
        "seed_start": args.seed_start,
        "episodes_per_task": args.episodes,
        "shard": {"index": index, "count": count},
        "workers": args.workers,
        "wall_s": time.perf_counter() - start,
        "faf_sim_version": faf_sim.__version__,
        "git_commit": commit,
        "command_line": shlex.join(sys.argv),
        "args": {k: v for k, v in vars(args).items() if k != "func"},
        "video_dir": video_dir,
        "episodes": episodes,
    }
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2) + "\n")
    table = success_table({args.policy: report}, names)
    title = f"Success rates [%], {args.policy}, seeds {seeds[0]}..{seeds[-1]}"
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
            success_table({args.policy: report}, names, show_ci=True),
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
