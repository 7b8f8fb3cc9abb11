"""Configuration of the Action Generation module: frozen dataclasses and the presets.

A policy run's resolved `PolicyConfig` is saved as JSON next to its checkpoints
(`config.json`), so that `faf-sim eval` rebuilds exactly the trained policy.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field, replace
from pathlib import Path

from faf_sim.robot import constants as C

from ..common.train_config import TrainConfig, build_dataclass, check_precision
from .actions import ACTION_FRAMES, STATE_DIM
from .privileged import PRIVILEGED_DIM

CONDITIONS = ("flow", "goal", "lang")
FLOW_ENCODERS = ("flat", "points")  # PolicyModelConfig.flow_encoder (agents/policy/model.py)
IMAGE_POOLS = ("avg", "spatial_softmax")  # PolicyModelConfig.image_pool (agents/policy/model.py)


@dataclass(frozen=True)
class PolicyModelConfig:
    """Encoders and DiT trunk."""

    image_size: int = 32  # side of the observation images the encoders see [px]
    cameras: tuple[str, ...] = (C.HEAD_CAMERA, C.HAND_CAMERA)  # O_t; `head_fixed` is an option
    hidden: int = 256  # DiT width d = size of the conditioning vector
    depth: int = 4  # DiT blocks
    heads: int = 4
    mlp_ratio: float = 4.0
    gn_group_size: int = 16  # channels per GroupNorm group in each ResNet-18
    resnet_weights: str | None = None  # local ResNet-18 state dict (e.g. ImageNet); None = random
    flow_hidden: int = 512  # width of the MLP that encodes the conditioning flow
    # how the flow is encoded (agents/policy/model.py): "flat", one MLP over all points'
    # coordinates in grid order; "points", each point's track through a shared MLP, pooled over
    # the hand's points and over all. Runs from before this option are "flat".
    flow_encoder: str = "flat"
    lang_dim: int = 128  # size of the learned word embeddings (DP-Lang)
    # how each ResNet-18's last feature map becomes a vector (agents/policy/model.py): "avg",
    # torchvision's global average (where a feature fires is lost); "spatial_softmax", the
    # expected image position of each of `keypoints` learned keypoints (robomimic's and
    # Diffusion Policy's pooling). Runs from before this option are "avg".
    image_pool: str = "avg"
    keypoints: int = 32


@dataclass(frozen=True)
class FlowNoiseConfig:
    """Noise on the conditioning flow while training (`cond = flow`), so that the policy
    tolerates generated flows (EE ADE ~18 px of 256 for Flow as Flow at the cpu preset) after
    training on exact ones. Each sample, with probability `prob`: the whole flow is shifted by
    N(0, offset_std²), each point's displacement from its query is scaled by U(1 ± scale), and
    step h gets N(0, (point_std h / (H - 1))²) per coordinate (no noise on the query grid,
    which a generated flow reproduces exactly). Units: normalized coordinates (2 / R per px)."""

    prob: float = 0.8
    offset_std: float = 0.04  # ~5 px of 256
    scale: float = 0.2
    point_std: float = 0.08  # ~10 px of 256 at the last step


@dataclass(frozen=True)
class PolicyConfig:
    """Everything a policy run needs."""

    preset: str = "cpu"
    cond: str = "flow"  # flow | goal | lang
    chunk: int = 16  # actions predicted per call (1.6 s at 10 Hz)
    execute: int = 8  # of them executed before the next call (receding horizon)
    ode_steps: int = 10  # Euler steps of the action ODE from r = 0 to 1
    # scale of the ODE's starting noise at inference: 1 samples the learned distribution of
    # chunks; below 1 narrows it towards its mode (a lower sampling temperature); 0 starts
    # every chunk at the noise's mean, so a call is deterministic given its inputs
    noise_scale: float = 1.0
    # chunks drawn per call at inference, whose median gripper command each executed chunk
    # takes (its pose is the first draw's): a majority vote on when to close and open, where
    # one draw closes at a demo's grasp in only about two thirds of the draws. Measured, it
    # does not make the picks (results/closed_loop/single_task/: 9 draws, 3 of 40 episodes
    # against 4) and costs 2.7 times the call. 1: the one draw's own command.
    gripper_draws: int = 1
    # temporal ensembling at inference (ACT, Zhao et al. 2023): None executes each chunk's
    # first `execute` actions as they are; m >= 0 executes at each step the weighted mean of
    # every stored chunk's action for that step, weights exp(-m i), i = 0 the oldest chunk's
    # (its r6 re-orthonormalized when decoded). With execute 1, a chunk is predicted at every
    # step and up to `chunk` of them are averaged: consecutive chunks drawn from new noise
    # cannot switch the hand between two ways of doing the task from one call to the next.
    temporal_ensemble: float | None = None
    # the frame of the predicted chunk (agents/policy/actions.py): "episode", the base's frame
    # at reset; "ee", relative to the grasp site's pose when the chunk is predicted. Runs from
    # before this option are "episode".
    action_frame: str = "episode"
    horizon: int = 8  # H of the conditioning flow
    num_points: int = 100  # N of the conditioning flow
    model: PolicyModelConfig = field(default_factory=PolicyModelConfig)
    flow_noise: FlowNoiseConfig = field(default_factory=FlowNoiseConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    tasks: tuple[str, ...] = ()  # tasks trained on; () = every task file in the data
    data_image_size: int = 0  # R of the training data's images [px]; set when training starts
    # the env settings the demos were collected with (faf_sim.envs.base_env), set when training
    # starts; evaluation makes its envs with them, so the policy acts in the physics it saw
    data_gaze: bool = True
    data_ik_feedback: str = "split"
    data_prop_contacts: str = "soft"  # runs from before the option were trained on soft contacts
    vocabulary: tuple[str, ...] = ()  # DP-Lang's words, fixed from the training instructions
    # a diagnostic, never a method (agents/policy/privileged.py): s_t gets the carried object's
    # position, read from the simulator. Runs from before this option have none.
    privileged_object: bool = False

    def __post_init__(self):
        if self.cond not in CONDITIONS:
            raise ValueError(f"unknown conditioning {self.cond!r}; expected one of {CONDITIONS}")
        if not 1 <= self.execute <= self.chunk:
            raise ValueError(f"execute {self.execute} must be in 1..chunk ({self.chunk})")
        if self.model.flow_encoder not in FLOW_ENCODERS:
            raise ValueError(
                f"unknown flow_encoder {self.model.flow_encoder!r}; expected one of {FLOW_ENCODERS}"
            )
        if self.model.image_pool not in IMAGE_POOLS:
            raise ValueError(
                f"unknown image_pool {self.model.image_pool!r}; expected one of {IMAGE_POOLS}"
            )
        if self.action_frame not in ACTION_FRAMES:
            raise ValueError(
                f"unknown action_frame {self.action_frame!r}; expected one of {ACTION_FRAMES}"
            )
        if self.ode_steps < 1:
            raise ValueError(f"ode_steps must be >= 1, got {self.ode_steps}")
        if not self.noise_scale >= 0:  # NaN too
            raise ValueError(f"noise_scale must be >= 0, got {self.noise_scale}")
        if self.gripper_draws < 1:
            raise ValueError(f"gripper_draws must be >= 1, got {self.gripper_draws}")
        if self.temporal_ensemble is not None and not 0 <= self.temporal_ensemble < float("inf"):
            raise ValueError(
                f"temporal_ensemble must be None or a finite m >= 0, got {self.temporal_ensemble}"
            )
        check_precision(self.train, self.model.image_size)

    @property
    def state_dim(self) -> int:
        """Size of the policy state s_t: the robot's, and the privileged object's if any."""
        return STATE_DIM + (PRIVILEGED_DIM if self.privileged_object else 0)

    def data_physics(self) -> dict:
        """The env settings of the training data (faf_sim.envs.base_env kwargs): what the
        policy's evaluation envs are made with."""
        return {
            "gaze": self.data_gaze,
            "ik_feedback": self.data_ik_feedback,
            "prop_contacts": self.data_prop_contacts,
        }

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def to_json(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=2, sort_keys=True) + "\n")


def from_dict(values: dict) -> PolicyConfig:
    return build_dataclass(PolicyConfig, values)


def load_config(path: str | Path) -> PolicyConfig:
    return from_dict(json.loads(Path(path).read_text()))


def is_policy_config(values: dict) -> bool:
    """Whether a run's config.json (as a dict) is a policy's (a flow run's has `flow`)."""
    return "cond" in values and "flow" not in values


def preset(name: str, cond: str = "flow") -> PolicyConfig:
    """`cpu`: 64 px, DiT 256 x 4, trains within the hour on this 2-core machine (64 px
    observations since results/closed_loop/image_size/; its runs before were 32 px, shift 3).
    `paper`: 256 px observations, DiT 1024 x 12, paper Table 5's optimisation.
    `tiny`: 16 px, DiT 64 x 1, for tests."""
    if name == "cpu":
        return PolicyConfig(
            preset="cpu",
            cond=cond,
            model=PolicyModelConfig(image_size=64),
            train=TrainConfig(
                steps=1800, batch_size=64, lr=3e-4, warmup_steps=180, shift_px=6, ckpt_every=200
            ),
        )
    if name == "paper":
        return PolicyConfig(
            preset="paper",
            cond=cond,
            model=PolicyModelConfig(image_size=256, hidden=1024, depth=12, heads=16),
            train=TrainConfig(
                steps=100_000,
                batch_size=512,
                lr=1e-4,
                warmup_steps=9_000,
                ema_decay=0.9999,
                num_workers=8,
                log_every=50,
                ckpt_every=2_000,
                shift_px=12,
            ),
        )
    if name == "tiny":
        return PolicyConfig(
            preset="tiny",
            cond=cond,
            model=PolicyModelConfig(image_size=16, hidden=64, depth=1, heads=2, flow_hidden=64),
            train=TrainConfig(steps=100, batch_size=8, lr=1e-3, warmup_steps=10, ema_decay=0.99),
        )
    raise ValueError(f"unknown preset {name!r}; expected 'cpu', 'paper' or 'tiny'")


def with_overrides(cfg: PolicyConfig, **train_overrides) -> PolicyConfig:
    """`cfg` with TrainConfig fields replaced (None values are ignored)."""
    overrides = {key: val for key, val in train_overrides.items() if val is not None}
    return replace(cfg, train=replace(cfg.train, **overrides))
