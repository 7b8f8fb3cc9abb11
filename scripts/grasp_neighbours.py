"""Where do a pick's neighbours stand relative to the expert's fingers? For episodes of the
table pick tasks (BinPicking, BussingTable), at reset: the target, and each other object on
the table with its centre distance from the target and its bearing from the finger line of
the target's own grasp yaw (0 deg: on the line the fingers close along, where an open finger
comes down on it; 90 deg: beside the hand). That is the yaw the experts took before they turned
their grasp away from such neighbours (tasks/_pick_place.clear_grasp_yaw, firm contacts), and
the one they still take under soft contacts. Also which other grasp yaws the target allows
(Graspable.yaw_step_rad: a can or an apple any, a block every quarter turn, the box-shaped
sponge and snack box only the half turn the hand's symmetry gives anyway).

python scripts/grasp_neighbours.py BussingTable:1000-1049 --eval expert.json --json n.json

With `--eval` (a `faf-sim eval` report of the same episodes) each episode gets its success,
and a summary compares the failed episodes with the successful ones: how many have a neighbour
within `--near-cm` of the target and `--line-deg` of the finger line.
"""

from __future__ import annotations

import argparse
import json
import sys

import gymnasium as gym
import numpy as np

from faf_sim.tasks import _pick_place as pp


def episode(task: str, seed: int) -> dict:
    env = gym.make(f"faf_sim/{task}-v0", obs_mode="state")
    env.reset(seed=seed)
    u = env.unwrapped
    target = u.target
    base = u._objects[target].pos(u.data)
    yaw = u._objects[target].yaw(u.data) + pp.GRASPABLES[target].grasp_yaw_offset_rad
    names = {obj.body_id: name for name, obj in u._objects.items()}
    others = [obj for name, obj in u._objects.items() if name != target]
    neighbours = []
    for obj in pp.on_table(u.data, others):
        offset = obj.pos(u.data)[:2] - base[:2]
        bearing = np.degrees(pp.bearing_from_finger_line(offset, yaw))
        neighbours.append({
            "object": names[obj.body_id],
            "distance_cm": round(100.0 * float(np.linalg.norm(offset)), 1),
            "bearing_from_finger_line_deg": round(float(bearing), 1),
        })  # fmt: skip
    env.close()
    neighbours.sort(key=lambda n: n["bearing_from_finger_line_deg"])
    step = pp.GRASPABLES[target].yaw_step_rad  # 0: any yaw
    freedom = None if step == 0 else float(np.degrees(step))
    return {"task": task, "seed": seed, "target": target, "yaw_freedom_deg": freedom,
            "neighbours": neighbours}  # fmt: skip


def seeds_of(text: str) -> list[int]:
    """ "3,5,10-12" -> [3, 5, 10, 11, 12]."""
    seeds = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        seeds += list(range(int(lo), int(hi or lo) + 1))
    return seeds


def on_the_line(row: dict, near_cm: float, line_deg: float) -> bool:
    return any(
        n["distance_cm"] <= near_cm and n["bearing_from_finger_line_deg"] <= line_deg
        for n in row["neighbours"]
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("episodes", nargs="+", help="TASK:SEED[,SEED...]")
    p.add_argument("--eval", help="a faf-sim eval report of these episodes: their success")
    p.add_argument("--near-cm", type=float, default=17.0)
    p.add_argument("--line-deg", type=float, default=10.0)
    p.add_argument("--json")
    args = p.parse_args()
    rows = []
    for item in args.episodes:
        task, _, seeds = item.partition(":")
        if task not in ("BinPicking", "BussingTable") or not seeds:
            p.error(f"{item}: expected BinPicking:SEEDS or BussingTable:SEEDS")
        rows += [episode(task, s) for s in seeds_of(seeds)]
    summary = None
    if args.eval:
        with open(args.eval) as f:
            success = {(e["task"], e["seed"]): e["success"] for e in json.load(f)["episodes"]}
        summary = {}
        for r in rows:
            r["success"] = success.get((r["task"], r["seed"]))
            key = {True: "succeeded", False: "failed", None: "not in the report"}[r["success"]]
            group = summary.setdefault(key, {"episodes": 0, "neighbour_on_the_line": 0})
            group["episodes"] += 1
            group["neighbour_on_the_line"] += on_the_line(r, args.near_cm, args.line_deg)
    for r in rows:
        near = "; ".join(
            f"{n['object']} {n['distance_cm']} cm at {n['bearing_from_finger_line_deg']} deg"
            for n in r["neighbours"]
        )
        outcome = {True: " success", False: " FAILED", None: ""}[r.get("success")]
        print(f"{r['task']} {r['seed']}{outcome}: {r['target']} | {near}")
    if summary is not None:
        print(f"a neighbour within {args.near_cm} cm and {args.line_deg} deg of the finger line:")
        for key, group in summary.items():
            print(f"  {key}: {group['neighbour_on_the_line']} of {group['episodes']}")
    if args.json:
        report = {"command_line": " ".join(sys.argv), "near_cm": args.near_cm,
                  "line_deg": args.line_deg, "summary": summary, "episodes": rows}  # fmt: skip
        with open(args.json, "w") as f:
            json.dump(report, f, indent=2)
            f.write("\n")


if __name__ == "__main__":
    main()
