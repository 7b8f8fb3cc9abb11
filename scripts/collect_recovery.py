"""Recovery demos (DAgger-style): a learned policy acts from reset up to a branch step (its first
close command, or on odd seeds a step drawn before it), the task's expert finishes the episode
from there, recorded as a demo that keeps the episode's reference flow, G and frame
(faf_sim/data/recovery.py). Train on them beside the demos with
`faf-sim train-policy --data data --extra-data DIR`.

python scripts/collect_recovery.py --policy oracle --policy-run runs/policy_flow \
    --tasks BinPicking,StackCup --seeds 0-59 --out data_recovery --workers 2 --goal-cache runs/goals
"""

from __future__ import annotations

import argparse
import json
import sys

from grasp_diagnosis import seed_range  # scripts/, beside this file


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", default="oracle", help="a learned policy of faf-sim eval")
    p.add_argument("--policy-run", required=True)
    p.add_argument("--flow-run", default=None)
    p.add_argument("--tasks", required=True, help="comma list of tasks, or all")
    p.add_argument("--seeds", type=seed_range, required=True, help="LO-HI, e.g. 0-59")
    p.add_argument("--out", required=True, help="directory of the recovery <Task>.hdf5 files")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--threads", type=int, default=1, help="torch threads per worker")
    p.add_argument("--goal-cache", default=None)
    p.add_argument("--max-prefix", type=int, default=150, help="latest branch step")
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)
    if not args.seeds:
        p.error("--seeds: an empty range (LO-HI with LO <= HI)")

    from faf_sim.data.recovery import RecoveryConfig, collect_recovery
    from faf_sim.eval.rollout import LEARNED_POLICIES, PolicyRequest
    from faf_sim.registry import resolve_task_names
    from faf_sim.tracking.episode import RecordConfig

    if args.policy not in LEARNED_POLICIES:
        p.error(f"--policy {args.policy}: not a learned policy ({', '.join(LEARNED_POLICIES)})")
    try:
        tasks = resolve_task_names(args.tasks)
    except ValueError as err:
        p.error(str(err))
    request = PolicyRequest(
        args.policy, args.policy_run, args.flow_run, threads=args.threads,
        goal_cache=args.goal_cache,
    )  # fmt: skip
    from faf_sim.agents.policy.actor import RunError, check_runs

    try:  # a bad run refused before any episode, as faf-sim eval does
        cfg, _ = check_runs(args.policy, args.policy_run, args.flow_run)
    except RunError as err:
        p.error(str(err))
    config = RecoveryConfig(RecordConfig(image_size=cfg.data_image_size), args.max_prefix)
    summary = collect_recovery(
        request, tasks, args.seeds, args.out, args.workers, config, progress=not args.quiet
    )
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
