"""Where does a pick fail? For the tasks that carry an object, per episode: the step of the
first close command (gripper > 0.5), the grasp site's horizontal and vertical offset from the
carried object's centre of mass then, the same offsets of the position that close's action
commands (the target), the object's highest lift above where reset left it, its lowest
point below it before it was ever lifted 5 cm (`drop_cm`: beyond FELL_CM it fell off the
table rather than was carried down to a place), and the deepest penetration of
any of its contacts (`max_penetration_mm`: a light object squeezed into the table by the arm
sinks into it, and once centimetres deep MuJoCo's soft contact can shoot it off).
Before the first close (over the whole episode where the hand never closes), the grasp site's
nearest approach to the object (`nearest_open_*`: its 3-D distance, horizontal and vertical
offset, step) and the steps it spends open within NEAR_CM horizontally (`open_steps_near`):
a hand that reaches the grasp pose and stays there open has not decided to close; one that
never gets there has not reached it.
The object's pose is read for this diagnosis only (a `--privileged-object` run sees its position).

python scripts/grasp_diagnosis.py --policy oracle --policy-run runs/policy_flow_3600 \
    --tasks StackBlock,StackCup --seeds 2000-2004 --goal-cache runs/goals --json grasp.json
python scripts/grasp_diagnosis.py --policy expert --tasks StackBlock --seeds 2000-2004 ...
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

import numpy as np

from faf_sim.data.recovery import CLOSE_COMMAND  # a gripper command above it closes the hand
from faf_sim.data.recovery import GRIPPER as C_GRIPPER  # the gripper in an ee_pose action
from faf_sim.eval.success_stats import LIFTED_M  # eval-table's "lifted"

CARRYING = ("BinPicking", "PutFruitOnPlate", "BussingTable", "StackCup", "StackBlock")
FELL_CM = 20.0  # an object this far below where reset left it is off the table (0.75 m high)
NEAR_CM = 2.0  # grasp_table.py's "within 2 cm horizontally"
CLOSE_KEYS = ("close_step", "close_dxy_cm", "close_dz_cm", "target_dxy_cm", "target_dz_cm")


def seed_range(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def carrying_tasks(parser: argparse.ArgumentParser, text: str) -> list[str]:
    """The --tasks list, each a task that carries an object (else a parser error)."""
    tasks = [t for t in text.split(",") if t]
    unknown = [t for t in tasks if t not in CARRYING]
    if unknown:
        parser.error(f"--tasks {','.join(unknown)}: not a task that carries an object ({CARRYING})")
    return tasks


def write_report(path: Path, **fields) -> None:
    """A diagnosis' JSON: its command line, the software versions, then `fields`."""
    from faf_sim.eval.provenance import software_versions

    path.parent.mkdir(parents=True, exist_ok=True)
    report = {"command_line": " ".join(sys.argv), **software_versions(), **fields}
    path.write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {path}")


def deepest_contact_m(u, body: int) -> float:
    """The deepest penetration of a contact of `body` now [m] (0 without one)."""
    depth = 0.0
    for i in range(u.data.ncon):
        c = u.data.contact[i]
        if body in (u.model.geom_bodyid[c.geom1], u.model.geom_bodyid[c.geom2]):
            depth = max(depth, -float(c.dist))
    return depth


def grasp_offset_cm(u, body: int) -> dict:
    """The grasp site's offset from `body`'s centre of mass now [cm]: horizontal, vertical, 3-D."""
    offset = u.data.site_xpos[u.robot.grasp_site_id] - u.data.xipos[body]
    return {
        "dxy_cm": 100 * float(np.hypot(*offset[:2])),
        "dz_cm": 100 * float(offset[2]),
        "d3_cm": 100 * float(np.linalg.norm(offset)),
    }


def episode(source, env, seed: int) -> dict:
    """One episode of `source` on `env` from `reset(seed)`, with the close and lift record."""
    obs, info = env.reset(seed=seed, options=source.reset_options() or None)
    actor = source.episode(env, seed, obs, info)
    u = env.unwrapped
    body = u.carried_body()
    z0 = float(u.data.xipos[body][2])
    close, lift, drop, depth, steps = None, 0.0, 0.0, 0.0, 0
    nearest, near_steps = None, 0  # the open hand's approach, up to the first close
    while True:
        action = actor.act(obs)
        if close is None:
            offset = grasp_offset_cm(u, body)
            near_steps += int(offset["dxy_cm"] <= NEAR_CM)
            if nearest is None or offset["d3_cm"] < nearest["nearest_open_cm"]:
                nearest = {
                    "nearest_open_cm": offset["d3_cm"],
                    "nearest_open_dxy_cm": offset["dxy_cm"],
                    "nearest_open_dz_cm": offset["dz_cm"],
                    "nearest_open_step": steps,
                }
        if close is None and float(action[C_GRIPPER]) > CLOSE_COMMAND:
            # where the close's own action puts the grasp site: far from the object, the
            # chunk aims wrong; near it while the hand is not, the hand lags and the close is early
            target = np.asarray(action[:3], dtype=np.float64) - u.data.xipos[body]
            close = {
                "close_step": steps,
                "close_dxy_cm": offset["dxy_cm"],
                "close_dz_cm": offset["dz_cm"],
                "target_dxy_cm": 100 * float(np.hypot(*target[:2])),
                "target_dz_cm": 100 * float(target[2]),
            }
        obs, _, terminated, truncated, info = env.step(action)
        steps += 1
        lift = max(lift, float(info["carried_lift_m"]))
        if lift < LIFTED_M:  # not carried yet: a drop now is a fall
            drop = min(drop, float(u.data.xipos[body][2]) - z0)
        depth = max(depth, deepest_contact_m(u, body))
        if terminated or truncated:
            break
    return {
        "seed": seed,
        "success": bool(info.get("success")),
        "steps": steps,
        "lift_cm": 100 * lift,
        "drop_cm": 100 * drop,
        "max_penetration_mm": 1000 * depth,
        "start_z_m": z0,
        **(close or dict.fromkeys(CLOSE_KEYS)),
        **nearest,
        "open_steps_near": near_steps,
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", required=True, help="expert, oracle, faf, ... (faf-sim eval's)")
    p.add_argument("--policy-run", default=None)
    p.add_argument("--flow-run", default=None)
    p.add_argument("--goal-cache", default=None)
    p.add_argument("--tasks", default=",".join(CARRYING))
    p.add_argument("--seeds", type=seed_range, default=seed_range("2000-2004"))
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--noise-scale", type=float, default=None, help="faf-sim eval's")
    p.add_argument("--gripper-draws", type=int, default=None, help="faf-sim eval's")
    p.add_argument("--json", type=Path, required=True)
    args = p.parse_args(argv)
    tasks = carrying_tasks(p, args.tasks)

    import gymnasium as gym

    import faf_sim  # noqa: F401  (registers the tasks)
    from faf_sim.eval.rollout import PolicyRequest, load_policy
    from faf_sim.registry import env_id

    request = PolicyRequest(
        args.policy,
        args.policy_run,
        args.flow_run,
        threads=args.threads,
        goal_cache=args.goal_cache,
        noise_scale=args.noise_scale,
        gripper_draws=args.gripper_draws,
    )
    source = load_policy(request)
    rows = {}
    for task in tasks:
        env = gym.make(env_id(task), **source.env_kwargs())
        rows[task] = [episode(source, env, seed) for seed in args.seeds]
        env.close()
        closes = [r["close_dxy_cm"] for r in rows[task] if r["close_dxy_cm"] is not None]
        print(
            f"{task}: closed in {len(closes)}/{len(rows[task])}, median offset at the close "
            f"{statistics.median(closes) if closes else float('nan'):.1f} cm, lifted >= "
            f"{100 * LIFTED_M:g} cm in {sum(r['lift_cm'] >= 100 * LIFTED_M for r in rows[task])}, "
            f"off the table in {sum(r['drop_cm'] <= -FELL_CM for r in rows[task])}, "
            f"succeeded in "
            f"{sum(r['success'] for r in rows[task])}",
            flush=True,
        )
    write_report(args.json, policy=vars(request), tasks=rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
