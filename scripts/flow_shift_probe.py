"""Does a sideways error of the flow's hand track alone fail an episode? The Oracle's episodes
again, its exact conditioning flow with the EE points' tracks displaced `--shift-px` (px of a
256 px image, x: right) at every step after the first (step 0 stays where the hand is), the
rest as `faf-sim eval --policy oracle` runs it. Shift 0 replays the Oracle's own episodes (at
the same `--threads` as its report, the same successes: the check that this is the eval).

python scripts/flow_shift_probe.py --policy-run RUN --tasks OpenDrawer --seeds 1000-1019 \
    --shift-px 12 --goal-cache runs/goals --threads 1 --json shift12.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from grasp_diagnosis import seed_range, write_report  # scripts/, beside this file

# the shift's unit: px of a 256 px image, as the conditioning flows' ADE
from faf_sim.agents.policy.actor import METRIC_IMAGE_PX


def shifted(reference_px: np.ndarray, is_ee: np.ndarray, shift_px: float, R: float):
    """`reference_px (H, N, 2)` [px of R] with the EE points' x moved `shift_px` [px of 256]
    at steps 1..H-1."""
    out = np.array(reference_px, dtype=np.float64, copy=True)
    out[1:, is_ee, 0] += shift_px * R / METRIC_IMAGE_PX
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy-run", required=True, help="a flow-conditioned policy run")
    p.add_argument("--goal-cache", default=None)
    p.add_argument("--tasks", required=True, help="comma-separated")
    p.add_argument("--seeds", type=seed_range, default=seed_range("1000-1019"))
    p.add_argument("--shift-px", type=float, required=True)
    p.add_argument("--threads", type=int, default=1, help="torch threads: the report's")
    p.add_argument("--json", type=Path, required=True)
    args = p.parse_args(argv)

    import gymnasium as gym

    import faf_sim  # noqa: F401  (registers the tasks)
    from faf_sim.agents.policy import actor as actor_module
    from faf_sim.eval.rollout import PolicyRequest, load_policy, run_episode
    from faf_sim.registry import env_id

    source = load_policy(
        PolicyRequest("oracle", args.policy_run, threads=args.threads, goal_cache=args.goal_cache)
    )
    plain = actor_module.EpisodeActor.__init__

    def init(self, policy, env, seed, obs, info):  # the Oracle's flow, shifted, then as before
        is_ee = np.asarray(info["goal_point_is_ee"], dtype=bool)
        R = float(info["goal_rgb"].shape[0])
        info = {**info, "goal_flow": shifted(info["goal_flow"], is_ee, args.shift_px, R)}
        plain(self, policy, env, seed, obs, info)

    actor_module.EpisodeActor.__init__ = init
    rows = {}
    for task in args.tasks.split(","):
        env = gym.make(env_id(task), **source.env_kwargs())
        rows[task] = []
        for seed in args.seeds:
            result = run_episode(env, task, seed, source)
            rows[task].append({"seed": seed, "success": result.success, "steps": result.steps})
            print(f"{task} seed {seed}: success {result.success}", flush=True)
        env.close()
        print(f"{task}: {sum(r['success'] for r in rows[task])} of {len(rows[task])}", flush=True)
    write_report(args.json, policy_run=args.policy_run, shift_px=args.shift_px, tasks=rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
