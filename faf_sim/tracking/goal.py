"""Goal image and reference flow for any initial state (DESIGN §7), for the goal option.

`env.reset(seed=s, options={"goal": True})` calls `goal_specification(env, s, options)`: the
task's expert runs on a twin of the env (a second instance of its class, built once and kept,
reset with the same seed and options, then given the env's exact physics state), and the
`head_fixed` frame at success is G, the exact tracks of the grid the reference flow. A twin
rather than a rollout on the env itself: the episode is more than `get_state()` (targets and
choices drawn at reset, model fields such as the `head_fixed` pose, success timers), and the
twin's reset rebuilds all of it; the env itself is only read, so its state is unchanged bit for
bit. The twin's rollout is the one `faf-sim collect` records for the same seed, so G equals the
demo's `goal_rgb`.
"""

from __future__ import annotations

import weakref
from typing import Any

import numpy as np

from faf_sim.robot import constants as C
from faf_sim.tracking.episode import RecordConfig, record_expert_episode
from faf_sim.tracking.tracker import TrackConfig

_TWINS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _twin(env):
    twin = _TWINS.get(env)
    if twin is None:
        kwargs = dict(env.spec.kwargs) if env.spec is not None else {}
        kwargs.update(
            obs_mode="state",
            render_mode=None,
            image_size=env.image_size,
            gaze=env.gaze,
            ik_feedback=env.ik_feedback,
            prop_contacts=env.prop_contacts,
        )
        twin = type(env)(**kwargs)
        _TWINS[env] = twin
    return twin


def goal_specification(
    env,
    seed: int | None,
    options: dict[str, Any] | None = None,
    config: RecordConfig | None = None,
    max_steps: int | None = None,
) -> dict[str, Any]:
    """The goal of `env`'s current episode (call right after its reset with `seed`).

    Returns `goal_rgb` (R, R, 3) uint8 (R = env.image_size), `goal_initial_rgb` (the head_fixed
    frame I at reset, the same R), `goal_success` (bool; False when
    the expert failed, and then the arrays hold the last frame), `goal_success_step`,
    `goal_tracks` (T+1, N, 2) float32 [px], `goal_visible` (T+1, N), `goal_query_uv` (N, 2),
    `goal_point_is_ee` (N,), `goal_ee_mask` (R, R) and `goal_flow` (H=8, N, 2): the tracks at
    the flow model's H frames from 0 to the success step.
    """
    from faf_sim.data.reader import frame_indices
    from faf_sim.registry import tasks

    if seed is None:
        raise ValueError("the goal option needs reset(seed=...): the expert is drawn from it")
    env = env.unwrapped
    if config is None:
        grid = int((options or {}).get("goal_grid_size", TrackConfig().grid_size))
        # head_fixed alone: G and the tracks are all the goal needs (the tracks' positions do
        # not depend on what else is rendered), and the other cameras would cost two renders
        # a step of an expert episode at every reset
        config = RecordConfig(
            image_size=env.image_size,
            cameras=(C.FIXED_CAMERA,),
            track=TrackConfig(grid_size=grid),
        )
    if max_steps is None:
        info = tasks().get(getattr(env, "task_name", ""), None)
        max_steps = info.max_episode_steps if info is not None else 200
    state = env.get_state()
    cache_dir = (options or {}).get("goal_cache")
    if cache_dir:
        cached = GoalCache(cache_dir).load(env, seed, state, config, max_steps)
        if cached is not None:
            return cached
    twin = _twin(env)
    twin_options = {k: v for k, v in (options or {}).items() if k not in ("goal", "goal_cache")}
    twin.reset(seed=seed, options=twin_options)
    twin.set_state(state)
    episode = record_expert_episode(twin, seed, config, max_steps, reset=False, keep_failed=True)
    a = episode.arrays
    step = episode.success_step if episode.success else len(a["flow/tracks"]) - 1
    goal = {
        "goal_rgb": a["obs/head_fixed_rgb"][step].copy(),
        "goal_initial_rgb": a["obs/head_fixed_rgb"][0].copy(),
        "goal_success": bool(episode.success),
        "goal_success_step": int(step),
        "goal_tracks": a["flow/tracks"],
        "goal_visible": a["flow/visible"],
        "goal_query_uv": a["flow/query_uv"],
        "goal_point_is_ee": a["flow/point_is_ee"],
        "goal_ee_mask": a["ee_mask"],
        "goal_flow": a["flow/tracks"][frame_indices(0, step, 8)],
        "goal_actions": a["actions"],
    }
    if cache_dir:
        GoalCache(cache_dir).save(env, seed, state, config, max_steps, goal)
    return goal


_SOURCE_DIGEST: list[str] = []


def episode_source_digest() -> str:
    """SHA-256 of the code and assets an expert episode runs on (computed once a process)."""
    if not _SOURCE_DIGEST:
        import hashlib
        from pathlib import Path

        import faf_sim
        import faf_sim.tasks
        from faf_sim.scene.assets import asset_path

        root = Path(faf_sim.__file__).resolve().parent
        parts = [root / d for d in ("envs", "control", "tracking", "robot", "scene", "cameras")]
        parts += [Path(faf_sim.tasks.__file__).resolve().parent, Path(asset_path("hsr")).parent]
        h = hashlib.sha256()
        for part in parts:
            for path in sorted(p for p in part.rglob("*") if p.suffix in (".py", ".xml")):
                h.update(path.name.encode() + path.read_bytes())
        _SOURCE_DIGEST.append(h.hexdigest())
    return _SOURCE_DIGEST[0]


class GoalCache:
    """Goals kept on disk (`reset(options={"goal": True, "goal_cache": DIR})`), so that methods
    evaluated on the same seeds run each expert twin once: one `.npz` per goal, named by the
    SHA-256 of everything the goal depends on (the task, seed, the env's exact state after
    reset, its image size, gaze, IK and contact settings, the recording config, the step limit, the
    MuJoCo version and the source of everything that makes an expert episode: the envs,
    control, tracking, robot, scene and camera code, the tasks and the assets). Writes are
    atomic; an unreadable entry is recomputed."""

    def __init__(self, directory):
        from pathlib import Path

        self.directory = Path(directory)

    def key(self, env, seed, state, config, max_steps) -> str:
        import dataclasses
        import hashlib
        import json

        import mujoco

        h = hashlib.sha256(np.ascontiguousarray(state).tobytes())
        settings = {
            "task": getattr(env, "task_name", type(env).__name__),
            "seed": int(seed),
            "image_size": env.image_size,
            "gaze": env.gaze,
            "ik_feedback": env.ik_feedback,
            "prop_contacts": env.prop_contacts,
            "config": dataclasses.asdict(config),
            "max_steps": max_steps,
            "mujoco": mujoco.__version__,
            "source": episode_source_digest(),
        }
        h.update(json.dumps(settings, sort_keys=True, default=str).encode())
        return h.hexdigest()

    def path(self, *args):
        return self.directory / f"{self.key(*args)}.npz"

    def load(self, env, seed, state, config, max_steps) -> dict | None:
        path = self.path(env, seed, state, config, max_steps)
        if not path.exists():
            return None
        try:
            with np.load(path) as f:
                goal = {name: f[name] for name in f.files}
        except (OSError, ValueError):
            return None
        goal["goal_success"] = bool(goal["goal_success"])
        goal["goal_success_step"] = int(goal["goal_success_step"])
        return goal

    def save(self, env, seed, state, config, max_steps, goal: dict) -> None:
        import os

        self.directory.mkdir(parents=True, exist_ok=True)
        path = self.path(env, seed, state, config, max_steps)
        tmp = path.with_name(path.name + f".{os.getpid()}.tmp.npz")
        np.savez(tmp, **goal)
        os.replace(tmp, path)


def same_state(a: np.ndarray, b: np.ndarray) -> bool:
    """Bit-for-bit equality of two get_state() vectors (NaN-safe)."""
    return a.shape == b.shape and a.tobytes() == b.tobytes()
