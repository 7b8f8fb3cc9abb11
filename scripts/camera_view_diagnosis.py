"""What do the policy's cameras see of the object just before the grasp?

For the tasks that carry an object, the scripted expert runs each seed; at its first close
command and LAG steps before it, the segmentation of each camera (at --size px) gives the
carried object's pixels and the robot's share of the image. The expert's episodes, not a
policy's: where the object should be seen, and by which camera. Segmentation is read for this
diagnosis only; no policy sees it.

  python scripts/camera_view_diagnosis.py --seeds 2000-2004 --lags 0,10,20 --json views.json
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import numpy as np
from grasp_diagnosis import (  # scripts/, beside this file
    C_GRIPPER,
    CARRYING,
    CLOSE_COMMAND,
    carrying_tasks,
    seed_range,
    write_report,
)

CAMERAS = ("head_rgbd_sensor", "hand_camera", "head_fixed")


def episode(source, env, seed: int, size: int, lags: list[int]) -> dict:
    """Per lag and camera: the object's pixels and the robot's share at close step - lag."""
    from faf_sim.cameras.rendering import CameraRenderer

    obs, info = env.reset(seed=seed, options=source.reset_options() or None)
    actor = source.episode(env, seed, obs, info)
    u = env.unwrapped
    object_geoms = np.flatnonzero(u.model.geom_bodyid == u.carried_body())
    robot_geoms = u.robot.robot_geom_ids
    renderer = CameraRenderer(u.model, size, size)
    views, close_step = [], None
    try:
        while True:
            action = actor.act(obs)
            segs = {c: renderer.segmentation(u.data, c) for c in CAMERAS}
            views.append(
                {
                    c: (int(np.isin(s, object_geoms).sum()), float(np.isin(s, robot_geoms).mean()))
                    for c, s in segs.items()
                }
            )
            if float(action[C_GRIPPER]) > CLOSE_COMMAND:
                close_step = len(views) - 1
                break
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
    finally:
        renderer.close()
    if close_step is None:
        return {"seed": seed, "close_step": None}
    out = {"seed": seed, "close_step": close_step}
    for lag in lags:
        view = views[max(0, close_step - lag)]
        out[f"lag{lag}"] = {
            c: {"object_px": px, "robot_share": share} for c, (px, share) in view.items()
        }
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tasks", default=",".join(CARRYING))
    p.add_argument("--seeds", type=seed_range, default=seed_range("2000-2004"))
    p.add_argument("--lags", default="0,10,20", help="steps before the close command")
    p.add_argument("--size", type=int, default=64, help="segmentation image side [px]")
    p.add_argument("--json", type=Path, required=True)
    args = p.parse_args(argv)
    tasks = carrying_tasks(p, args.tasks)
    lags = [int(v) for v in args.lags.split(",")]

    import gymnasium as gym

    import faf_sim  # noqa: F401  (registers the tasks)
    from faf_sim.eval.rollout import PolicyRequest, load_policy
    from faf_sim.registry import env_id

    source = load_policy(PolicyRequest("expert", None, None))
    rows = {}
    for task in tasks:
        env = gym.make(env_id(task), **source.env_kwargs())
        rows[task] = [episode(source, env, seed, args.size, lags) for seed in args.seeds]
        env.close()
        closed = [r for r in rows[task] if r["close_step"] is not None]
        for lag in lags:
            parts = []
            for c in CAMERAS:
                px = [r[f"lag{lag}"][c]["object_px"] for r in closed]
                share = [r[f"lag{lag}"][c]["robot_share"] for r in closed]
                parts.append(
                    f"{c} object {statistics.median(px):g} px (seen in {sum(v > 0 for v in px)}"
                    f"/{len(px)}), robot {100 * statistics.median(share):.0f}%"
                )
            print(f"{task}, {lag} steps before the close: " + "; ".join(parts), flush=True)
    write_report(args.json, size_px=args.size, tasks=rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
