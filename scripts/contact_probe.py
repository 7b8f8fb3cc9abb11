"""A probe of stiffer contacts, for the squeezed-object fault (results/closed_loop/recovery/):
the scripted experts' success and a learned policy's squeezes with the contacts of the model
changed after the env is made (never saved: the project's physics stays as it is).

`--stiffen all`: solref 0.004 (the finger pads') on every geom of priority 0; `table_top`: the
table top alone, with a priority above the pads'; `props`: the geoms of every free-floating
prop (the objects the tasks carry and push), with the pads' priority, so that their every
contact takes 0.004 and the robot's, the table's and the towel's others stay as they are.
Per expert episode its success; per policy episode (the Oracle of --policy-run on TASK:SEED
pairs) the object's lowest point before any lift of 5 cm and its deepest contact.

python scripts/contact_probe.py --stiffen all --expert-seeds 0-2 \
    --policy-run runs/policy_flow --episodes BinPicking:0,BinPicking:3,PutFruitOnPlate:2003 \
    --goal-cache runs/goals --json probe.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

STIFF_SOLREF = (0.004, 1.0)  # the pads' (assets/hsr/hsr.xml): 2 timesteps, critical damping


def free_bodies(model) -> set[int]:
    """The bodies on a free joint (the props that lie loose in the scene)."""
    import mujoco

    return {
        int(model.jnt_bodyid[j])
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
    }


def stiffen(model, which: str) -> None:
    loose = free_bodies(model) if which == "props" else set()
    for g in range(model.ngeom):
        if which == "props" and int(model.geom_bodyid[g]) in loose:
            model.geom_priority[g] = 1
            model.geom_solref[g] = STIFF_SOLREF
        elif which == "all" and model.geom_priority[g] == 0:
            model.geom_solref[g] = STIFF_SOLREF
        elif which == "table_top" and model.geom(g).name == "table_top":
            model.geom_priority[g] = 2
            model.geom_solref[g] = STIFF_SOLREF


PROBE_KEYS = ("seed", "success", "drop_cm", "max_penetration_mm")


def main(argv=None) -> int:
    from grasp_diagnosis import episode, seed_range, write_report

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--stiffen", choices=("none", "all", "table_top", "props"), required=True)
    p.add_argument("--expert-seeds", type=seed_range, default=None)
    p.add_argument("--policy-run", default=None)
    p.add_argument("--episodes", default="", help="TASK:SEED,... of the policy's Oracle")
    p.add_argument("--goal-cache", default=None)
    p.add_argument("--json", type=Path, required=True)
    args = p.parse_args(argv)

    import gymnasium as gym

    import faf_sim  # noqa: F401  (registers the tasks)
    from faf_sim.eval.rollout import PolicyRequest, load_policy, run_episode
    from faf_sim.registry import env_id, tasks

    experts = {}
    for task in tasks(benchmark_only=True) if args.expert_seeds else ():
        env = gym.make(env_id(task))
        stiffen(env.unwrapped.model, args.stiffen)
        experts[task] = [
            bool(run_episode(env, task, s, "expert").success) for s in args.expert_seeds
        ]
        print(task, experts[task], flush=True)
        env.close()
    squeezes = []
    if args.episodes:
        request = PolicyRequest("oracle", args.policy_run, threads=1, goal_cache=args.goal_cache)
        source = load_policy(request)
        for item in args.episodes.split(","):
            task, seed = item.split(":")
            env = gym.make(env_id(task), **source.env_kwargs())
            stiffen(env.unwrapped.model, args.stiffen)
            measured = episode(source, env, int(seed))  # grasp_diagnosis.py's measures
            row = {"task": task, **{key: measured[key] for key in PROBE_KEYS}}
            print(row, flush=True)
            squeezes.append(row)
            env.close()
    n = sum(len(v) for v in experts.values())
    print(f"experts: {sum(map(sum, experts.values()))} of {n} succeed")
    write_report(args.json, stiffen=args.stiffen, experts=experts, policy_episodes=squeezes)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
