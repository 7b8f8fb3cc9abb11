"""The closed loop: a trained policy (and, for the flow-based methods, a flow run) acting on
the env, as `faf-sim eval --policy faf|fm|diffusion|oracle|static|dp-goal|dp-lang` runs it.

Per episode (paper §6): the reset's goal option gives G and the reference flow (the expert's
exact tracks from the same initial scene, as the paper took them from a teleoperated run).
The conditioning is made once: the Oracle takes the reference flow (the `static` control its
frame 0 held still, a flow in which nothing moves); faf, fm and diffusion
generate a flow from I (head_fixed frame 0 + EE mask) and G with the named flow run; DP-Goal
takes G, DP-Lang the instruction. The policy then predicts a chunk of `chunk` actions from
(O_t, s_t, conditioning), the first `execute` of them are executed, and it predicts again
(receding horizon) until the episode ends; with a temporal ensemble (`temporal_ensemble`,
ACT's) each step executes instead the weighted mean of every stored chunk's action for it.
"""

from __future__ import annotations

import statistics
import time
import warnings
from collections import deque
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch

from faf_sim.eval.flow_metrics import per_sample_scores

from ..common.checkpoint import CHECKPOINT_NAME, CONFIG_NAME, load_checkpoint
from ..common.data_record import read_record
from ..flow.config import load_config as load_flow_config
from ..flow.dataset import flow_inputs, to_normalized, to_pixels
from ..flow.models import load_run as load_flow_run
from .actions import EpisodeFrame, decode_actions, encode_pose, from_ee_frame, robot_state
from .config import PolicyConfig, is_policy_config, load_config
from .dataset import resize_images, word_ids
from .model import ChunkPolicy
from .privileged import env_object_state

# `faf-sim eval --policy` name -> the policy's conditioning and, for generated flows, the
# flow-generation method whose run makes them
METHODS = {
    "faf": ("flow", "faf"),
    "fm": ("flow", "fm"),
    "diffusion": ("flow", "diffusion"),
    "oracle": ("flow", None),
    # a control, not a method of the paper: the flow-conditioned policy given the static flow
    # (every point stays where it is in frame 0), to see how much of its success its flow makes
    "static": ("flow", None),
    "dp-goal": ("goal", None),
    "dp-lang": ("lang", None),
}
METRIC_IMAGE_PX = 256  # the conditioning flow's ADE is reported in pixels of a 256 px image


class RunError(ValueError):
    """A --policy-run / --flow-run that cannot serve the asked method (a user's mistake)."""


def _read_json(path: Path) -> dict:
    import json

    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise RunError(f"{path} is not a readable run config ({err})") from None


def check_run_dir(run_dir: str | Path, what: str) -> dict:
    """The config of a run directory as a dict; RunError naming what is missing."""
    path = Path(run_dir)
    if not path.is_dir():
        raise RunError(f"{what} {path} is not a directory")
    for name in (CONFIG_NAME, CHECKPOINT_NAME):
        if not (path / name).is_file():
            raise RunError(f"{what} {path} has no {name}: not a trained run directory")
    return _read_json(path / CONFIG_NAME)


def check_runs(method: str, policy_run, flow_run=None) -> tuple[PolicyConfig, object]:
    """Refuse, before any episode, a policy run or flow run that cannot serve `method`: missing,
    of the wrong kind (a flow run as the policy, a policy as the flow run), of another
    conditioning or flow method, or with another horizon, number of points or data image size.
    Returns the policy config and the flow config (None where no flow is generated)."""
    if method not in METHODS:
        raise RunError(f"unknown learned policy {method!r}; expected one of {sorted(METHODS)}")
    check_physics(policy_run, flow_run)
    cond, flow_method = METHODS[method]
    values = check_run_dir(policy_run, "--policy-run")
    if not is_policy_config(values):
        raise RunError(
            f"--policy-run {policy_run} is a flow-generation run, not a policy: train one with "
            "faf-sim train-policy"
        )
    cfg = load_config(Path(policy_run) / CONFIG_NAME)
    if cfg.cond != cond:
        raise RunError(
            f"--policy {method} needs a policy trained with --cond {cond}; {policy_run} was "
            f"trained with --cond {cfg.cond}"
        )
    if flow_method is None:
        if flow_run is not None:
            raise RunError(f"--policy {method} generates no flow: leave out --flow-run")
        return cfg, None
    if flow_run is None:
        raise RunError(f"--policy {method} needs --flow-run: a {flow_method} flow-generation run")
    flow_values = check_run_dir(flow_run, "--flow-run")
    if is_policy_config(flow_values):
        raise RunError(f"--flow-run {flow_run} is a policy run, not a flow-generation run")
    flow_cfg = load_flow_config(Path(flow_run) / CONFIG_NAME)
    if flow_cfg.flow.method != flow_method:
        raise RunError(
            f"--policy {method} needs a {flow_method} flow run; {flow_run} is "
            f"{flow_cfg.flow.method}"
        )
    if (flow_cfg.flow.horizon, flow_cfg.flow.num_points) != (cfg.horizon, cfg.num_points):
        raise RunError(
            f"--flow-run {flow_run} makes flows of H={flow_cfg.flow.horizon}, "
            f"N={flow_cfg.flow.num_points}; the policy was trained on H={cfg.horizon}, "
            f"N={cfg.num_points}"
        )
    sizes = (read_record(flow_run) or {}).get("image_px")  # None: a run from before records had it
    if sizes and sizes != [cfg.data_image_size]:
        raise RunError(
            f"--flow-run {flow_run} was trained on images of {sizes} px; the policy's demos (and "
            f"so the episodes' I and G) are {cfg.data_image_size} px: train both on one dataset"
        )
    return cfg, flow_cfg


def run_summary(run_dir) -> dict:
    """What a success table says of a run: its path, kind, step, config and training data."""
    from ..common.data_record import summary

    path = Path(run_dir)
    state = load_checkpoint(path)
    return {
        "run": str(path),
        "step": None if state is None else int(state["step"]),
        "config": _read_json(path / CONFIG_NAME),
        "data": summary(read_record(path)),
    }


def check_physics(policy_run, flow_run=None) -> None:
    """RunError if the policy's and the flow run's training data were collected with different
    MuJoCo versions; a warning if the episodes (this install's MuJoCo) would run in another
    physics than the policy's demos."""
    import warnings

    from faf_sim.eval.provenance import check_one_mujoco, package_version

    from ..common.data_record import data_mujoco

    sources = {f"{policy_run} (its demos)": data_mujoco(read_record(policy_run))}
    if flow_run is not None:
        sources[f"{flow_run} (its demos)"] = data_mujoco(read_record(flow_run))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # runs from before versions were recorded
            version = check_one_mujoco(sources, "evaluate together runs trained on")
    except ValueError as err:
        raise RunError(str(err)) from None
    installed = package_version("mujoco")
    if version is not None and installed != version:
        warnings.warn(
            f"the policy's demos were collected with mujoco {version}; this install runs the "
            f"episodes with mujoco {installed}: the policy acts in another physics than it "
            "learned from (pip install -e '.[dev]' -c constraints.txt installs the pinned one)",
            UserWarning,
            stacklevel=2,
        )


def load_policy(run_dir, device="cpu", use_ema: bool = True) -> tuple[ChunkPolicy, PolicyConfig]:
    """The trained policy of a run (EMA weights by default), in eval mode, and its config."""
    cfg = load_config(Path(run_dir) / CONFIG_NAME)
    state = load_checkpoint(run_dir)
    if state is None:
        raise FileNotFoundError(f"{run_dir} has no {CHECKPOINT_NAME}")
    model = ChunkPolicy(cfg)
    model.load_state_dict(state["ema" if use_ema else "model"])
    return model.to(device).for_inference(), cfg


def flow_ade_px(flow_norm: np.ndarray, reference_px: np.ndarray, is_ee: np.ndarray, R: float):
    """ADE [px of a 256 px image] of a conditioning flow `(H, N, 2)` (normalized) against the
    reference `(H, N, 2)` [px of R] over the exact EE points; None if no grid point lies on
    the EE in frame 0 (the hand out of head_fixed's view at reset)."""
    if not np.any(is_ee):
        return None
    scale = METRIC_IMAGE_PX / R
    pred = to_pixels(np.asarray(flow_norm, dtype=np.float64), R) * scale
    scores = per_sample_scores(pred[None], reference_px[None] * scale, is_ee[None])
    return float(scores["ee_exact"]["ade"][0])


def reference_condition(reference_px: np.ndarray, method: str) -> np.ndarray:
    """The conditioning flow `(H, N, 2)` [px] that comes from the reference flow: the reference
    itself (oracle), or its frame 0 held for all H steps (static: nothing moves)."""
    if method == "static":
        return np.repeat(reference_px[:1], len(reference_px), axis=0)
    return reference_px


@dataclass
class EpisodeStats:
    """What one closed-loop episode reports beside success."""

    flow_ade_px: float | None = None  # conditioning flow vs the reference, exact EE region
    flow_ms: float | None = None  # time to generate the flow (None: not generated)
    policy_calls: int = 0
    policy_ms: float | None = None  # median ms of a policy call (chunk prediction)
    goal_success: bool | None = None  # whether the expert reached the goal on the twin


class LearnedPolicy:
    """A policy run (and flow run), loaded once per process; `episode(...)` makes the actor of
    one episode. `env_kwargs()` / `reset_options()` say how the env must be made and reset."""

    def __init__(
        self,
        method: str,
        policy_run,
        flow_run=None,
        device: str = "cpu",
        threads=None,
        goal_cache=None,
        ode_steps: int | None = None,
        execute: int | None = None,
        noise_scale: float | None = None,
        gripper_draws: int | None = None,
        temporal_ensemble: float | None = None,
    ):
        self.goal_cache = None if goal_cache is None else str(goal_cache)
        if threads:
            torch.set_num_threads(int(threads))
        self.method = method
        self.cfg, self.flow_cfg = check_runs(method, policy_run, flow_run)
        if ode_steps is not None:  # Euler steps per chunk at inference (PolicyConfig checks them)
            self.cfg = replace(self.cfg, ode_steps=int(ode_steps))
        if execute is not None:  # receding horizon at inference (PolicyConfig checks it)
            self.cfg = replace(self.cfg, execute=int(execute))
        if noise_scale is not None:  # the ODE's starting noise (PolicyConfig checks it)
            self.cfg = replace(self.cfg, noise_scale=float(noise_scale))
        if gripper_draws is not None:  # the gripper's vote over draws (PolicyConfig checks it)
            self.cfg = replace(self.cfg, gripper_draws=int(gripper_draws))
        if temporal_ensemble is not None:  # ACT's averaging of chunks (PolicyConfig checks it)
            self.cfg = replace(self.cfg, temporal_ensemble=float(temporal_ensemble))
        self.device = device
        self.model, _ = load_policy(policy_run, device)
        if self.cfg.privileged_object:
            warnings.warn(
                f"{policy_run} reads the carried object's position from the simulator "
                "(train-policy --privileged-object): a diagnostic, not a method's row",
                stacklevel=2,
            )
        self.flow_model = None
        if self.flow_cfg is not None:
            self.flow_model, _ = load_flow_run(flow_run, device)

    def env_kwargs(self) -> dict:
        """obs_mode rgb with the policy's cameras only (the goal option gives I and G), at the
        training data's image size (the goal option renders them at it), with the gaze, IK
        feedback and contacts the demos were collected with."""
        cfg = self.cfg
        return {
            "obs_mode": "rgb",
            "cameras": tuple(cfg.model.cameras),
            "image_size": cfg.data_image_size,
            **cfg.data_physics(),
        }

    def reset_options(self) -> dict:
        """The goal option: G and the reference flow of the episode's initial scene
        (faf_sim.tracking.goal), from `goal_cache` where an earlier run computed them."""
        options = {"goal": True}
        if self.goal_cache:
            options["goal_cache"] = self.goal_cache
        return options

    def episode(self, env, seed: int, obs: dict, info: dict) -> EpisodeActor:
        return EpisodeActor(self, env, seed, obs, info)


class EpisodeActor:
    """The policy on one episode: conditioning made at reset, chunks predicted as needed."""

    def __init__(self, policy: LearnedPolicy, env, seed: int, obs: dict, info: dict):
        self.policy, self.cfg = policy, policy.cfg
        self.env = env
        self.device = policy.device
        self.frame = EpisodeFrame.from_qpos(obs["qpos"])
        self.generator = torch.Generator().manual_seed(int(seed))
        self.queue: deque = deque()
        self.steps = 0  # actions returned so far
        # temporal ensembling: (step of the chunk's first action, chunk (C, 10) episode frame)
        self.chunks: deque = deque()
        self.call_ms: list[float] = []
        self.stats = EpisodeStats(goal_success=bool(info.get("goal_success")))
        R = float(info["goal_rgb"].shape[0])
        self.reference_flow_px = np.asarray(info["goal_flow"], dtype=np.float64)  # (H, N, 2)
        self.point_is_ee = np.asarray(info["goal_point_is_ee"], dtype=bool)
        self._first_frame = np.asarray(info["goal_initial_rgb"])
        self._goal_frame = np.asarray(info["goal_rgb"])
        self._instruction = str(info.get("instruction", ""))
        self._condition_panel = None
        condition = self._condition(obs, info, R, seed)
        self.flow = condition.get("flow")
        with torch.inference_mode():  # once per episode: the same at every call
            self.condition_embedding = policy.model.condition(condition)
        if self.flow is not None:
            flow = self.flow[0].cpu().numpy()
            self.stats.flow_ade_px = flow_ade_px(flow, self.reference_flow_px, self.point_is_ee, R)

    def _condition(self, obs: dict, info: dict, R: float, seed: int) -> dict:
        cfg, policy = self.cfg, self.policy
        size = cfg.model.image_size
        if cfg.cond == "goal":
            goal = resize_images(info["goal_rgb"][None], size)
            return {"goal": torch.from_numpy(goal).float().div(255.0).to(self.device)}
        if cfg.cond == "lang":
            ids = word_ids(str(info.get("instruction", "")), cfg.vocabulary)
            return {"words": torch.from_numpy(ids)[None].to(self.device)}
        is_ee = torch.from_numpy(self.point_is_ee)[None].to(self.device)
        if policy.flow_model is None:  # the Oracle's reference flow, or the static control's
            flow_px = reference_condition(self.reference_flow_px, policy.method)
            flow = to_normalized(torch.from_numpy(flow_px).float(), R)
            return {"flow": flow[None].to(self.device), "point_is_ee": is_ee}
        batch = flow_inputs(
            info["goal_initial_rgb"],
            info["goal_ee_mask"],
            info["goal_rgb"],
            np.asarray(info["goal_tracks"][0]),
            policy.flow_cfg.model.image_size,
        )
        batch = {key: val.to(self.device) for key, val in batch.items()}
        start = time.perf_counter()
        with torch.no_grad():
            flow = policy.flow_model.generate(
                batch, generator=torch.Generator(self.device).manual_seed(int(seed))
            )
        self.stats.flow_ms = 1000.0 * (time.perf_counter() - start)
        return {"flow": flow.float(), "point_is_ee": is_ee}

    def observation_batch(self, obs: dict) -> dict:
        """O_t and s_t of `obs` in the policy's batch format (batch 1), with the conditioning."""
        size = self.cfg.model.image_size
        batch = {
            camera: torch.from_numpy(resize_images(obs[f"{camera}_rgb"][None], size))
            .float()
            .div(255.0)
            .to(self.device)
            for camera in self.cfg.model.cameras
        }
        state = robot_state(self.frame, obs["qpos"], obs["ee_pose"], obs["gripper"])
        if self.cfg.privileged_object:  # the diagnostic's simulator reading (privileged.py)
            state = np.concatenate([state, env_object_state(self.env, self.frame)])
        batch["state"] = torch.from_numpy(state.astype(np.float32))[None].to(self.device)
        batch["condition"] = self.condition_embedding
        return batch

    def predict_chunk(self, obs: dict) -> np.ndarray:
        """(chunk, 8) `ee_pose` actions (world) from the current observation."""
        return decode_actions(self.frame, self.predict_encoded(obs))

    def predict_encoded(self, obs: dict) -> np.ndarray:
        """(chunk, 10) actions [p, r6, gripper] in the episode frame from the observation."""
        start = time.perf_counter()
        chunk = self.policy.model.predict(
            self.observation_batch(obs),
            steps=self.cfg.ode_steps,
            generator=self.generator,
            noise_scale=self.cfg.noise_scale,
            gripper_draws=self.cfg.gripper_draws,
        )
        self.call_ms.append(1000.0 * (time.perf_counter() - start))
        actions = chunk[0].cpu().double().numpy()
        if self.cfg.action_frame == "ee":  # relative to the grasp site now
            actions = from_ee_frame(encode_pose(self.frame, obs["ee_pose"]), actions)
        return actions

    def act(self, obs: dict) -> np.ndarray:
        if self.cfg.temporal_ensemble is not None:
            action = self._ensembled(obs)
        else:
            if not self.queue:
                self.queue.extend(self.predict_chunk(obs)[: self.cfg.execute])
            action = self.queue.popleft()
        self.steps += 1
        return np.asarray(action, dtype=np.float32)

    def _ensembled(self, obs: dict) -> np.ndarray:
        """ACT's temporal ensemble: a new chunk every `execute` steps; this step's action is
        the mean of every stored chunk's action for this step, weighted exp(-m i) with i = 0
        the oldest chunk's (ACT's order: the earlier predictions weigh more, so the hand does
        not jump to each new draw). Averaged in the episode frame, where r6 is a pair of
        vectors: decoding re-orthonormalizes the mean (Gram-Schmidt)."""
        t, chunk = self.steps, self.cfg.chunk
        if t % self.cfg.execute == 0:
            self.chunks.append((t, self.predict_encoded(obs)))
        while self.chunks and self.chunks[0][0] + chunk <= t:  # chunks that end before t
            self.chunks.popleft()
        actions = np.stack([c[t - start] for start, c in self.chunks])  # oldest first
        weights = np.exp(-self.cfg.temporal_ensemble * np.arange(len(actions)))
        mean = (weights[:, None] * actions).sum(0) / weights.sum()
        return decode_actions(self.frame, mean[None])[0]

    def video_frame(self, obs: dict, picture: np.ndarray) -> np.ndarray:
        """One video frame: the conditioning (the flow over head_fixed frame 0, or G, or I with
        the instruction) and head_fixed now (`picture`, the env's render) above the policy's
        cameras, every panel at the render's size."""
        import cv2

        from ..flow.visualize import draw_flow

        size = picture.shape[0]
        if self._condition_panel is None:
            first = self._first_frame
            R = first.shape[0]
            if self.flow is not None:
                flow_px = to_pixels(self.flow[0].cpu().double().numpy(), R)
                scale = max(1, size // R)
                panel = draw_flow(first, flow_px, scale=scale, highlight=self.point_is_ee)
            elif self.cfg.cond == "goal":
                panel = self._goal_frame
            else:
                panel = first.copy()
                cv2.putText(panel, self._instruction[:24], (2, 12), cv2.FONT_HERSHEY_SIMPLEX,
                            0.35, (255, 255, 255), 1, cv2.LINE_AA)  # fmt: skip
            self._condition_panel = cv2.resize(panel, (size, size), interpolation=cv2.INTER_AREA)
        cams = [
            cv2.resize(obs[f"{camera}_rgb"], (size, size), interpolation=cv2.INTER_NEAREST)
            for camera in self.cfg.model.cameras
        ]
        top = np.concatenate([self._condition_panel, picture], axis=1)
        bottom = np.concatenate(cams + [np.zeros_like(picture)] * (2 - len(cams)), axis=1)
        return np.concatenate([top, bottom[:, : top.shape[1]]], axis=0)

    def episode_stats(self) -> dict:
        stats = self.stats
        stats.policy_calls = len(self.call_ms)
        stats.policy_ms = statistics.median(self.call_ms) if self.call_ms else None
        return dict(vars(stats))
