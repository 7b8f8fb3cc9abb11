"""One scripted-expert episode with its exact ground truth: frames, states, tracks, EE mask, G.

The recorder renders the frames itself after `mj_forward`, so that each frame shows exactly the
state stored beside it (after `mj_step` MuJoCo's positions are one substep behind `qpos`), and
replaying `states` through `env.set_state` reproduces the frames bit for bit. `mj_forward`
changes no part of the integration state, so the trajectory is the same as without it.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from faf_sim.registry import make_expert
from faf_sim.robot import constants as C
from faf_sim.tracking.grid import pixel_of, query_grid
from faf_sim.tracking.tracker import PointTracker, TrackConfig
from faf_sim.tracking.views import CameraViews, geom_mask

STATE_OBS_KEYS = ("qpos", "qvel", "ee_pose", "gripper")


@dataclass(frozen=True)
class RecordConfig:
    """What an episode records.

    image_size: side of every stored image [px] (the paper: 256).
    cameras: cameras stored as `obs/<camera>_rgb`; head_fixed (the flow camera) is always first.
    track: the point grid and visibility test.
    post_success_steps: control steps recorded after the first success step.
    hold_steps: control steps the last action is held once the expert is done, waiting for
        success (e.g. an object settling); the episode fails if none comes.
    action_noise_m, action_noise_tau_s: DART-style demos (Laskey et al. 2017): while the
        expert acts, the position of each action it executes is its planned one plus a
        Gaussian noise of std `action_noise_m` [m] per axis, correlated over `action_noise_tau_s`
        (a first-order autoregression: a drift, not a jitter that the arm's dynamics would
        filter out), seeded by the episode's seed. The recorded `actions` stay the planned
        ones, so the demos show the hand off the plan with the action that takes it back: the
        states a policy's own drift leads to, labelled. 0 (the default) executes the plan.
    """

    image_size: int = 128
    # head_rgbd_sensor (a policy's camera) before hand_camera: the hand camera is then still
    # rendered last in every frame, so head_fixed's depth (and so the tracks) is the same as
    # with (head_fixed, hand_camera) alone, the cameras of the flow studies' data
    cameras: tuple[str, ...] = (C.FIXED_CAMERA, C.HEAD_CAMERA, C.HAND_CAMERA)
    track: TrackConfig = field(default_factory=TrackConfig)
    post_success_steps: int = 0
    hold_steps: int = 60  # 6 s: a released towel or object may take that long to settle
    action_noise_m: float = 0.0
    action_noise_tau_s: float = 0.5

    def __post_init__(self):
        if not self.cameras or self.cameras[0] != C.FIXED_CAMERA:
            raise ValueError(f"cameras must start with {C.FIXED_CAMERA!r}, got {self.cameras}")
        for camera in self.cameras:
            if camera not in C.CAMERAS:
                raise ValueError(f"camera {camera!r} not in {C.CAMERAS}")
        if not (self.action_noise_m >= 0 and self.action_noise_tau_s > 0):  # NaN too
            raise ValueError(
                f"action_noise_m must be >= 0 and action_noise_tau_s > 0, got "
                f"{self.action_noise_m} and {self.action_noise_tau_s}"
            )


@dataclass
class Episode:
    """The arrays and attributes of one demo (the `data/demo_K` group of the HDF5 layout)."""

    seed: int
    success: bool
    success_step: int  # index into frames of the first success; -1 when none
    num_samples: int  # T actions, T + 1 frames
    instruction: str
    arrays: dict[str, np.ndarray]  # HDF5 paths relative to the demo group -> data
    failure: str = ""  # why an unsuccessful episode failed

    @property
    def goal_rgb(self) -> np.ndarray:
        return self.arrays["goal_rgb"]


def state_obs(env) -> dict[str, np.ndarray]:
    """The state part of a FafEnv observation, from its public accessors."""
    return {
        "qpos": env.robot.qpos(env.data),
        "qvel": env.robot.qvel(env.data),
        "ee_pose": env.ee_pose(),
        "gripper": np.array([env.gripper_state()]),
    }


class EpisodeRecorder:
    """Frames, states, observations and tracks of one episode of `env` (a FafEnv)."""

    def __init__(self, env, config: RecordConfig):
        self.env = env
        self.config = config
        self.views = views_of(env, config.image_size)
        self.frames: dict[str, list[np.ndarray]] = {}
        self.tracker: PointTracker | None = None

    def start(self) -> None:
        """Attach the grid on the current frame (frame 0) and record it."""
        env, cfg = self.env, self.config
        mujoco.mj_forward(env.model, env.data)
        R = cfg.image_size
        K = env.camera_intrinsics(C.FIXED_CAMERA, R)
        T_wc = env.camera_pose(C.FIXED_CAMERA)
        # The renderer's result depends (by ~1e-5 m of depth) on the camera it rendered last:
        # render the camera that ends every frame first, so that episodes are bit-identical
        # whatever the renderer did before.
        self.views.rgb(env.data, cfg.cameras[-1])
        _, depth = self.views.rgb_depth(env.data, C.FIXED_CAMERA)
        obj_id, obj_type = self.views.objects(env.data, C.FIXED_CAMERA)
        query = query_grid(R, cfg.track.grid_size, cfg.track.margin_fraction)
        self.tracker = PointTracker.attach(
            env.model, env.data, query, depth, obj_id, obj_type, K, T_wc, cfg.track
        )
        self.ee_mask = geom_mask(obj_id, obj_type, env.robot.ee_geom_ids)
        row, col = pixel_of(query, R)
        self.point_is_ee = self.ee_mask[row, col].astype(bool)
        self.frames = {"states": [], "actions": [], "tracks": [], "visible": []}
        self._record()

    def step(self, action: np.ndarray) -> None:
        """Record the frame after `env.step(action)`."""
        mujoco.mj_forward(self.env.model, self.env.data)
        self.frames["actions"].append(np.asarray(action, dtype=np.float32))
        self._record()

    def _record(self) -> None:
        env, views = self.env, self.views
        f = self.frames
        f["states"].append(env.get_state())
        for key, value in state_obs(env).items():
            f.setdefault(key, []).append(value)
        rgb, depth = views.rgb_depth(env.data, C.FIXED_CAMERA)
        f.setdefault(f"{C.FIXED_CAMERA}_rgb", []).append(rgb)
        for camera in self.config.cameras[1:]:
            f.setdefault(f"{camera}_rgb", []).append(views.rgb(env.data, camera))
        uv, visible = self.tracker.track(env.data, depth)
        f["tracks"].append(uv)
        f["visible"].append(visible)

    def arrays(self, success_step: int) -> dict[str, np.ndarray]:
        """The demo's datasets, paths relative to `data/demo_K`."""
        f, tr = self.frames, self.tracker
        head = np.stack(f[f"{C.FIXED_CAMERA}_rgb"])
        out = {
            "actions": np.array(f["actions"], dtype=np.float32).reshape(-1, 8),
            "states": np.stack(f["states"]).astype(np.float64),
            "ee_mask": self.ee_mask,
            "goal_rgb": head[success_step].copy(),
            "flow/tracks": np.stack(f["tracks"]).astype(np.float32),
            "flow/visible": np.stack(f["visible"]).astype(bool),
            "flow/query_uv": tr.query_uv,
            "flow/point_body": tr.body.astype(np.int32),
            "flow/point_is_ee": self.point_is_ee,
            "flow/point_kind": tr.kind,
            "flow/point_flex_vertex": tr.flex_vertex,
            "flow/point_local": tr.local,
            "flow/K": tr.K,
            "flow/T_world_cam": tr.T_world_cam,
        }
        for key in STATE_OBS_KEYS:
            out[f"obs/{key}"] = np.stack(f[key])
        for camera in self.config.cameras:
            out[f"obs/{camera}_rgb"] = np.stack(f[f"{camera}_rgb"])
        return out


_VIEWS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def views_of(env, image_px: int) -> CameraViews:
    """The renderer of `env` at image_px, made once (making one costs ~1 s with Mesa)."""
    per_env = _VIEWS.setdefault(env, {})
    if image_px not in per_env:
        per_env[image_px] = CameraViews(env.model, image_px)
    return per_env[image_px]


class ActionNoise:
    """RecordConfig's DART noise on the position of the expert's executed actions: n_t = rho
    n_(t-1) + sqrt(1 - rho^2) sigma eps_t, rho = exp(-dt / tau), so each axis is N(0, sigma^2)
    at every step and drifts over ~tau. Its own generator, seeded by the episode's seed, so
    the expert's draws and the env's are the same as without it."""

    def __init__(self, config: RecordConfig, dt: float, seed: int):
        self.sigma = float(config.action_noise_m)
        self.rho = float(np.exp(-dt / config.action_noise_tau_s))
        self.rng = np.random.default_rng([int(seed), 0xDA27])
        self.value = self.sigma * self.rng.standard_normal(3)

    def apply(self, action: np.ndarray) -> np.ndarray:
        """`action` ([x, y, z, quat, gripper]) with the noise added to its position; the
        noise then takes its next step."""
        out = np.array(action, dtype=np.float32, copy=True)
        out[:3] += self.value.astype(np.float32)
        step = self.rng.standard_normal(3)
        self.value = self.rho * self.value + np.sqrt(1 - self.rho**2) * self.sigma * step
        return out


def record_expert_episode(
    env,
    seed: int,
    config: RecordConfig = RecordConfig(),
    max_steps: int = 200,
    options: dict[str, Any] | None = None,
    reset: bool = True,
    keep_failed: bool = False,
    expert=None,
) -> Episode:
    """Reset `env` (a FafEnv, unwrapped) with `seed`, run its expert and record the episode.

    With `reset=False` the episode starts from the env's current state (the expert is still
    drawn from `seed`); `expert`: a factory `expert(env, seed)` in place of the task's expert
    (e.g. faf_sim/data/recovery.py's). Successful when the task's success check passes within
    `max_steps`. A failed episode carries no arrays unless `keep_failed` (then its goal is the
    last frame).
    """
    if reset:
        obs, info = env.reset(seed=seed, options=options)
    else:
        obs, info = state_obs(env), {"instruction": env.instruction()}
    instruction = str(info.get("instruction", env.instruction()))
    recorder = EpisodeRecorder(env, config)
    if info.get("success"):
        return Episode(seed, False, -1, 0, instruction, {}, "already successful at reset")
    expert = (expert or make_expert)(env, seed)
    noise = ActionNoise(config, env.control_dt, seed) if config.action_noise_m > 0 else None
    recorder.start()
    success_step, held, action = -1, 0, None
    for t in range(1, max_steps + 1):
        executed = action
        if expert.done:
            held += 1
            if held > config.hold_steps or action is None:
                break
        else:
            action = np.asarray(expert.act(obs), dtype=np.float32)
            executed = action if noise is None else noise.apply(action)
        obs, _, _, _, info = env.step(executed)
        recorder.step(action)  # the planned action (DART: not the noisy one executed)
        if success_step < 0 and info.get("success"):
            success_step = t
        if success_step >= 0 and t - success_step >= config.post_success_steps:
            break
    steps = len(recorder.frames["actions"])
    if success_step < 0:
        why = "expert done without success" if expert.done else f"no success in {max_steps} steps"
        arrays = recorder.arrays(steps) if keep_failed else {}
        return Episode(seed, False, -1, steps, instruction, arrays, why)
    return Episode(seed, True, success_step, steps, instruction, recorder.arrays(success_step))
