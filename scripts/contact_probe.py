"""A probe of stiffer contacts, for the squeezed-object fault (results/closed_loop/recovery/,
results/prop_contacts/): the scripted experts' success and a learned policy's squeezes with the
contacts of the model changed after the env is made with MuJoCo's default contacts
(`prop_contacts="soft"`); `none` leaves them so.

`--stiffen all`: solref 0.004 (the finger pads') on every geom of priority 0; `table_top`: the
table top alone, with a priority above the pads'; `props`: the geoms of every free-floating
prop (the objects the tasks carry and push), with the pads' priority, so that their every
contact takes 0.004 and the robot's, the table's and the towel's others stay as they are;
`props_over_pads`: the same with the pads raised above the props (priority 2), so that a
grasp's pad contacts keep today's parameters; `light_props`: that for the props under 0.5 kg;
`stiff_mix`: solref 0.004 on the props under 0.5 kg with a `solmix` that makes their
parameters win the pair's average (priority, friction and condim mix as before); `deep_mix`:
an impedance rising to 0.99 at 4 mm instead, on every free prop; `firm`: that on the props
under 0.5 kg, the env's `prop_contacts="firm"` (faf_sim/scene/contacts.py).
Per expert episode its success; per policy episode (the Oracle of --policy-run on TASK:SEED
pairs) the object's lowest point before any lift of 5 cm and its deepest contact.

python scripts/contact_probe.py --stiffen all --expert-seeds 0-2 \
    --policy-run runs/policy_flow --episodes BinPicking:0,BinPicking:3,PutFruitOnPlate:2003 \
    --goal-cache runs/goals --json probe.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

# FIRM_SOLREF: the pads' solref (2 timesteps, critical damping); FIRM_SOLMIX: the `*_mix`
# variants' weight, so that the prop's parameters win the pair's average
from faf_sim.scene.contacts import (
    FIRM_SOLMIX,
    FIRM_SOLREF,
    apply_prop_contacts,
    free_bodies,
    light_free_bodies,
)

DEEP_SOLIMP = (0.9, 0.99, 0.004, 0.5, 2.0)  # `deep_mix`: 0.9 at contact, 0.99 from 4 mm


def stiffen(model, which: str) -> None:
    if which in ("firm", "stiff_mix"):  # the probe that became the env default (contacts.py)
        apply_prop_contacts(model, "firm")
        return
    if which in ("stiff8_mix", "deep_mix"):
        loose = free_bodies(model) if which == "deep_mix" else light_free_bodies(model)
        for g in range(model.ngeom):
            if int(model.geom_bodyid[g]) in loose:
                model.geom_solmix[g] = FIRM_SOLMIX
                if which == "stiff8_mix":
                    model.geom_solref[g] = (0.008, 1.0)
                else:
                    model.geom_solimp[g] = DEEP_SOLIMP
        return
    if which == "light_props":
        loose = light_free_bodies(model)
    elif which in ("props", "props_over_pads"):
        loose = free_bodies(model)
    else:
        loose = set()
    over_pads = which in ("props_over_pads", "light_props")
    for g in range(model.ngeom):
        if over_pads and model.geom_priority[g] == 1 and int(model.geom_bodyid[g]) not in loose:
            model.geom_priority[g] = 2  # the pads keep winning against a prop: grasps unchanged
    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) in loose:
            model.geom_priority[g] = 1
            model.geom_solref[g] = FIRM_SOLREF
        elif which == "all" and model.geom_priority[g] == 0:
            model.geom_solref[g] = FIRM_SOLREF
        elif which == "table_top" and model.geom(g).name == "table_top":
            model.geom_priority[g] = 2
            model.geom_solref[g] = FIRM_SOLREF


STIFFEN = (
    "none",
    "all",
    "table_top",
    "props",
    "props_over_pads",
    "light_props",
    "stiff_mix",
    "stiff8_mix",
    "deep_mix",
    "firm",
)
PROBE_KEYS = ("seed", "success", "drop_cm", "max_penetration_mm")


def main(argv=None) -> int:
    from grasp_diagnosis import episode, seed_range, write_report

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--stiffen", choices=STIFFEN, required=True)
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
        env = gym.make(env_id(task), prop_contacts="soft")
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
            env = gym.make(env_id(task), **{**source.env_kwargs(), "prop_contacts": "soft"})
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
