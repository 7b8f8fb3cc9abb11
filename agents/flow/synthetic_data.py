"""Synthetic demos in the collector's HDF5 layout, so the flow pipeline runs without the sim.

Each "task" has its own background palette and path shape; each demo (one seed) draws a
textured background, a colored square "gripper" that moves along a smooth bent path from a
random start to a random end (ease-in-out timing), and exact tracks of a 10 x 10 query grid:
grid points on the gripper at frame 0 move with it, the others stay (occluded while the
gripper covers them). numpy + h5py only.

Layout per file `DIR/<Task>.hdf5` (the demo collector's contract): `data.attrs["env_args"]`;
`data/demo_K/{actions (T, 8), states (T+1, S), obs/head_fixed_rgb (T+1, R, R, 3), ee_mask,
goal_rgb, flow/{tracks, visible, query_uv, point_body, point_is_ee, K, T_world_cam}}` with attrs
`instruction, seed, success_step, num_samples`; `mask/{train, valid, test}` demo names.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np

TASKS = (
    "BinPicking", "BussingTable", "PushBinIntoShelf", "PushChair", "OpenDrawer", "CloseDrawer",
    "PutFruitOnPlate", "CloseBox", "WaterPlant", "TakeTowel", "CloseLaptop", "StackBlock",
    "StackCup",
)  # fmt: skip
GRID = 10  # query grid side: N = GRID**2 points
GRIPPER_RGB = (230, 40, 200)


def query_grid(image_px: int, grid: int = GRID) -> np.ndarray:
    """Cell centres of a uniform grid, row-major, `(grid², 2)` (u, v) [px]."""
    centres = (np.arange(grid) + 0.5) * image_px / grid
    v, u = np.meshgrid(centres, centres, indexing="ij")
    return np.stack([u.ravel(), v.ravel()], axis=-1).astype(np.float32)


def _background(rng: np.random.Generator, task_index: int, image_px: int) -> np.ndarray:
    """Smooth texture in the task's palette, `(R, R, 3)` float in [0, 255]."""
    task_rng = np.random.default_rng(1000 + task_index)
    palette = task_rng.uniform(40, 200, size=(2, 3))
    coords = np.arange(image_px) / image_px
    v, u = np.meshgrid(coords, coords, indexing="ij")
    weight = np.zeros((image_px, image_px))
    for _ in range(4):
        fu, fv = rng.uniform(1, 5, size=2) * (1 + task_index % 3)
        phase = rng.uniform(0, 2 * np.pi)
        weight += np.sin(2 * np.pi * (fu * u + fv * v) + phase)
    weight = 0.5 + 0.5 * np.tanh(weight / 2)
    image = palette[0] * weight[..., None] + palette[1] * (1 - weight[..., None])
    return image + rng.normal(0, 6, size=image.shape)


def _path(rng, task_index: int, frames: int, success_step: int, image_px: int, size: int):
    """Gripper top-left corners `(frames, 2)` [px]: a bent path, still after success_step."""
    margin = 2
    lo, hi = margin, image_px - size - margin
    start = rng.uniform(lo, hi, size=2)
    end = rng.uniform(lo, hi, size=2)
    while np.linalg.norm(end - start) < 0.3 * image_px:
        end = rng.uniform(lo, hi, size=2)
    bend = (0.35 if task_index % 2 else -0.35) * (1 + 0.3 * (task_index % 4) / 3)
    chord = end - start
    normal = np.array([-chord[1], chord[0]])
    s = np.clip(np.arange(frames) / success_step, 0.0, 1.0)
    s = s * s * (3 - 2 * s)  # ease in-out
    path = start + s[:, None] * chord + (bend * np.sin(np.pi * s))[:, None] * normal
    return np.clip(path, 0, image_px - size)


def policy_observations(centres: np.ndarray, frames: np.ndarray, image_px: int) -> dict:
    """What a policy trains on, made up to fit the synthetic gripper: the gripper's image
    position as a top-down hand pose over a 0.4 m square, the robot still at the origin, the
    hand closing halfway through, and the frames as both policy cameras (the hand camera's
    upside down, so the two differ)."""
    T1 = len(centres)
    xyz = np.stack(
        [0.4 + 0.4 * centres[:, 1] / image_px, 0.2 - 0.4 * centres[:, 0] / image_px,
         np.full(T1, 0.9)], axis=1,
    )  # fmt: skip
    top_down = np.array([0.0, 1.0, 0.0, 0.0])  # 180 deg about x: the hand's z points down
    gripper = (np.arange(T1) >= T1 // 2).astype(np.float64)[:, None]
    qpos = np.zeros((T1, 11))
    qpos[:, 3] = 0.25  # arm lift, for a state that is not all zeros
    ee_pose = np.concatenate([xyz, np.repeat(top_down[None], T1, 0)], axis=1)
    actions = np.concatenate([ee_pose[1:], gripper[1:]], axis=1).astype(np.float32)
    return {
        "actions": actions,
        "obs/qpos": qpos,
        "obs/qvel": np.zeros_like(qpos),
        "obs/ee_pose": ee_pose,
        "obs/gripper": gripper,
        "obs/head_rgbd_sensor_rgb": frames,
        "obs/hand_camera_rgb": frames[:, ::-1].copy(),
    }


def make_demo(task_index: int, seed: int, image_px: int = 64, policy_obs: bool = False) -> dict:
    """One synthetic demo as the arrays and attributes of `data/demo_K`; `policy_obs` adds
    what a policy trains on (`policy_observations`), with `ee_pose` actions."""
    rng = np.random.default_rng([task_index, seed])
    size = max(4, round(image_px / 5))  # gripper side [px]
    num_samples = int(rng.integers(30, 50))  # T actions, T + 1 frames
    success_step = num_samples - int(rng.integers(0, 5))
    corners = _path(rng, task_index, num_samples + 1, success_step, image_px, size)
    background = _background(rng, task_index, image_px)
    frames = np.empty((num_samples + 1, image_px, image_px, 3), dtype=np.uint8)
    query = query_grid(image_px)
    inside0 = _inside(query, corners[0], size)  # (N,) points on the gripper at frame 0
    tracks = np.repeat(query[None], num_samples + 1, axis=0)  # (T+1, N, 2)
    tracks[:, inside0] += (corners - corners[0])[:, None, :].astype(np.float32)
    visible = np.ones(tracks.shape[:2], dtype=bool)
    for t, corner in enumerate(corners):
        frame = background.copy()
        u0, v0 = np.round(corner).astype(int)
        frame[v0 : v0 + size, u0 : u0 + size] = GRIPPER_RGB
        frame[v0 : v0 + size, u0 : u0 + 1] = frame[v0 : v0 + size, u0 + size - 1] = (40, 10, 40)
        frames[t] = np.clip(frame, 0, 255).astype(np.uint8)
        visible[t, ~inside0] = ~_inside(query[~inside0], corner, size)
    ee_mask = np.zeros((image_px, image_px), dtype=np.uint8)
    u0, v0 = np.round(corners[0]).astype(int)
    ee_mask[v0 : v0 + size, u0 : u0 + size] = 1
    centres = corners + size / 2
    extra = policy_observations(centres, frames, image_px) if policy_obs else {}
    return extra | {
        "actions": extra.get(
            "actions",
            np.concatenate([np.diff(centres, axis=0), np.zeros((num_samples, 6))], axis=1).astype(
                np.float32
            ),
        ),
        "states": centres.astype(np.float64),
        "head_fixed_rgb": frames,
        "ee_mask": ee_mask,
        "goal_rgb": frames[success_step].copy(),
        "tracks": tracks.astype(np.float32),
        "visible": visible,
        "query_uv": query,
        "point_body": inside0.astype(np.int32),
        "point_is_ee": inside0,
        "K": np.array([[image_px, 0, image_px / 2], [0, image_px, image_px / 2], [0, 0, 1.0]]),
        "T_world_cam": np.eye(4),
        "instruction": f"synthetic {TASKS[task_index % len(TASKS)]}",
        "seed": seed,
        "success_step": success_step,
        "num_samples": num_samples,
    }


def _inside(points: np.ndarray, corner: np.ndarray, size: int) -> np.ndarray:
    rel = points - corner
    return np.all((rel >= 0) & (rel < size), axis=-1)


def write_task_file(
    path: Path,
    task: str,
    demos: int,
    image_px: int,
    test_fraction=0.1,
    seed_start: int = 0,
    policy_obs: bool = False,
) -> None:
    """Write `demos` demos (seeds seed_start..seed_start+demos−1) of one synthetic task,
    named demo_0.. in seed order; the last seeds are test. `policy_obs`: with the robot
    observations and policy cameras of `policy_observations`."""
    task_index = TASKS.index(task) if task in TASKS else len(TASKS)
    tmp = path.with_suffix(".tmp")
    with h5py.File(tmp, "w") as f:
        data = f.create_group("data")
        data.attrs["env_args"] = json.dumps(
            {"env_name": f"faf_sim/{task}-v0", "synthetic": True, "image_px": image_px}
        )
        for i in range(demos):
            demo = make_demo(task_index, seed_start + i, image_px, policy_obs)
            g = data.create_group(f"demo_{i}")
            for key in [k for k in demo if k.startswith("obs/") and k != "obs/head_fixed_rgb"]:
                g.create_dataset(key, data=demo[key])
            for key in ("actions", "states", "ee_mask", "goal_rgb"):
                g.create_dataset(key, data=demo[key])
            g.create_dataset("obs/head_fixed_rgb", data=demo["head_fixed_rgb"], compression="gzip")
            for key in ("tracks", "visible", "query_uv", "point_body", "point_is_ee", "K"):
                g.create_dataset(f"flow/{key}", data=demo[key])
            g.create_dataset("flow/T_world_cam", data=demo["T_world_cam"])
            for key in ("instruction", "seed", "success_step", "num_samples"):
                g.attrs[key] = demo[key]
        test = max(1, round(test_fraction * demos)) if demos > 1 else 0
        valid = 1 if demos - test > 1 else 0
        names = [f"demo_{i}".encode() for i in range(demos)]
        mask = f.create_group("mask")
        mask.create_dataset("train", data=np.array(names[: demos - test - valid]))
        mask.create_dataset("valid", data=np.array(names[demos - test - valid : demos - test]))
        mask.create_dataset("test", data=np.array(names[demos - test :]))
    os.replace(tmp, path)


def write_synthetic_dataset(
    out_dir, image_px=64, demos_per_task=30, tasks=TASKS, seed_start: int = 0
) -> Path:
    """One HDF5 file per task under `out_dir`; files already there are kept."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for task in tasks:
        path = out / f"{task}.hdf5"
        if not path.exists():
            write_task_file(path, task, demos_per_task, image_px, seed_start=seed_start)
    return out


def resolve_data_dir(spec: str) -> Path:
    """A data directory, or `synthetic:R[:D]` (R px images, D demos per task, default 30),
    generated once under $FAF_SIM_CACHE (default ~/.cache/faf_sim)."""
    if not spec.startswith("synthetic:"):
        path = Path(spec)
        if not path.is_dir():
            raise FileNotFoundError(f"data directory {spec!r} does not exist")
        return path
    parts = spec.split(":")[1:]
    try:
        image_px = int(parts[0])
        demos = int(parts[1]) if len(parts) > 1 else 30
    except (IndexError, ValueError):
        raise ValueError(f"bad synthetic data spec {spec!r}; expected synthetic:R[:D]") from None
    cache = Path(os.environ.get("FAF_SIM_CACHE", Path.home() / ".cache" / "faf_sim"))
    return write_synthetic_dataset(cache / f"synthetic_{image_px}px_{demos}", image_px, demos)
