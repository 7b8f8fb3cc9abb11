"""Configuration of the Flow Generation module: frozen dataclasses and the `cpu`/`paper` presets.

A run's resolved `FlowGenConfig` is saved as JSON next to its checkpoints (`config.json`) and
read back by `from_dict`, so that evaluation rebuilds exactly the trained model.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field, replace
from operator import attrgetter
from pathlib import Path

from ..common.train_config import TrainConfig, build_dataclass, check_precision

METHODS = ("faf", "fm", "diffusion")
DEFAULT_ZERO_SHOT_TASKS = ("StackCup", "CloseLaptop", "WaterPlant")


@dataclass(frozen=True)
class ModelConfig:
    """Encoders and DiT trunk, shared by every method."""

    image_size: int = 64  # side of the model's input images [px]; data is resized to it
    hidden: int = 256  # DiT width d = size of the conditioning vector
    depth: int = 4  # number of DiT blocks
    heads: int = 4  # attention heads
    mlp_ratio: float = 4.0  # MLP hidden size / d
    gn_group_size: int = 16  # channels per GroupNorm group in ResNet-18 (Diffusion Policy: 16)
    resnet_weights: str | None = None  # local ResNet-18 state dict (e.g. ImageNet); None = random


@dataclass(frozen=True)
class FlowConfig:
    """The flow and each method's generative process. Coordinates are normalized to [-1, 1]."""

    method: str = "faf"  # faf | fm | diffusion
    horizon: int = 8  # H, steps of a flow (step 0 = the query grid)
    num_points: int = 100  # N, points of the query grid (10 x 10)
    k: float = 1.0  # Flow as Flow feedback gain (Eq. 4) [1/step]; 0 = "no feedback" ablation
    sigma0: float = 0.05  # Flow as Flow noise std at h = 0 [normalized units]; 0 = "sparse"
    # Euler steps of the flow-matching baseline's ODE (= model calls). 200 reproduces the
    # paper's setting: its FM ran 24x slower than the 8-call Flow as Flow on the same trunk.
    fm_steps: int = 200
    diffusion_train_steps: int = 1000  # DDPM training timesteps
    diffusion_sample_steps: int = 250  # respaced DDPM sampling steps (model calls)
    beta_start: float = 1e-4  # DDPM linear beta schedule
    beta_end: float = 0.02
    # DDPM samples scale x displacement: DDPM's schedule assumes unit-size data, and EE
    # displacements are ~0.1-0.5 normalized units (at scale 1 most timesteps carry no signal)
    diffusion_scale: float = 4.0
    clip_x0: float = 8.0  # DDPM clips its x0 estimate to [-clip, clip] (8 = 2 / 4 units: any)
    # Fourier bands of the query point in each diffusion token (agents/diffusion.py); 0 = the
    # raw coordinates only. Overfitting 8 synthetic samples (tiny preset; static 63.16 px),
    # 6 bands gave 61.76 px after 300 steps (raw 63.18) but 64.29 after 1000 (raw 61.76): no
    # steady gain, so the presets keep 0. The 600-step results/flow_600/flow_cpu_600.json
    # diffusion run used 6; results/flow/flow_cpu.json's uses 0.
    query_fourier_bands: int = 0


@dataclass(frozen=True)
class DataConfig:
    """Splits and evaluation."""

    zero_shot_tasks: tuple[str, ...] = DEFAULT_ZERO_SHOT_TASKS  # tasks held out of training
    metric_image_size: int = 256  # metrics are in pixels of an image this size [px]
    ltdr_max_px: int = 100  # LTDR thresholds m = 1..M [px]


@dataclass(frozen=True)
class FlowGenConfig:
    """Everything a flow-generation run needs."""

    preset: str = "cpu"
    model: ModelConfig = field(default_factory=ModelConfig)
    flow: FlowConfig = field(default_factory=FlowConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    data: DataConfig = field(default_factory=DataConfig)

    def __post_init__(self):
        check_precision(self.train, self.model.image_size)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def to_json(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=2, sort_keys=True) + "\n")


def from_dict(values: dict) -> FlowGenConfig:
    """Inverse of `FlowGenConfig.to_dict` (e.g. a run's `config.json`)."""
    return build_dataclass(FlowGenConfig, values)


def load_config(path: str | Path) -> FlowGenConfig:
    return from_dict(json.loads(Path(path).read_text()))


def preset(name: str) -> FlowGenConfig:
    """`cpu`: 64 px, small DiT, trains on 13 x 30 demos within an hour on 2 cores.
    `paper`: 256 px, DiT 1024 x 24 (~480M parameters with the encoders), paper Table 5.
    `tiny`: 16 px, DiT 256 x 2, for tests."""
    if name == "cpu":
        # shift 4 px of 64: on the 390-demo test set (seeds 1000+) faf's EE ADE went from
        # 20.3 to 19.4 px in-domain and from 150.1 to 123.1 px zero-shot
        # (results/flow_noshift/README.md)
        return FlowGenConfig(preset="cpu", train=TrainConfig(shift_px=4))
    if name == "paper":
        return FlowGenConfig(
            preset="paper",
            model=ModelConfig(image_size=256, hidden=1024, depth=24, heads=16),
            train=TrainConfig(
                steps=100_000,
                batch_size=512,
                lr=1e-4,
                weight_decay=0.01,
                warmup_steps=9_000,
                ema_decay=0.9999,
                num_workers=8,
                log_every=50,
                ckpt_every=2_000,
                shift_px=16,  # the cpu preset's 4 px of 64, at 256 px
            ),
        )
    if name == "tiny":  # for tests and smoke runs: seconds per hundred steps
        return FlowGenConfig(
            preset="tiny",
            # hidden >= 2N: the FM trunk must be able to carry a whole step's 2N coordinates
            model=ModelConfig(image_size=16, hidden=256, depth=2, heads=4),
            train=TrainConfig(steps=100, batch_size=8, lr=1e-3, warmup_steps=10, ema_decay=0.99),
        )
    raise ValueError(f"unknown preset {name!r}; expected 'cpu', 'paper' or 'tiny'")


def with_method(cfg: FlowGenConfig, method: str, **flow_overrides) -> FlowGenConfig:
    """`cfg` for `method` with optional FlowConfig overrides (None values are ignored)."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {METHODS}")
    overrides = {key: val for key, val in flow_overrides.items() if val is not None}
    return replace(cfg, flow=replace(cfg.flow, method=method, **overrides))


def method_name(cfg: FlowGenConfig) -> str:
    """Row name in the results: faf, faf_k0, faf_sigma0, fm or diffusion."""
    flow = cfg.flow
    if flow.method != "faf":
        return flow.method
    if flow.k == 0:
        return "faf_k0"
    if flow.sigma0 == 0:
        return "faf_sigma0"
    return "faf"


# What decides which samples a run is scored on, and in which units. Runs put side by side in
# one table, one paired bootstrap or one picture must agree on these, or sample i of one run
# is not sample i of another (e.g. two zero-shot splits of 90 samples each).
SCORING_FIELDS = (
    "flow.horizon",
    "data.zero_shot_tasks",
    "data.metric_image_size",
    "data.ltdr_max_px",
)


def check_comparable(configs: dict, fields_=SCORING_FIELDS) -> None:
    """Raise ValueError if a config of `configs` (name -> FlowGenConfig) differs from the first
    one in any of `fields_` (dotted paths such as "flow.horizon"), naming both runs and every
    differing setting."""
    items = list(configs.items())
    if not items:
        return
    first_name, first = items[0]
    getters = {path: attrgetter(path) for path in fields_}  # attrgetter follows dotted paths
    for name, cfg in items[1:]:
        differ = [
            f"{path} {get(cfg)!r} (not {get(first)!r})"
            for path, get in getters.items()
            if get(cfg) != get(first)
        ]
        if differ:
            raise ValueError(
                f"{name} cannot be compared with {first_name}: it is scored on other samples "
                f"or units ({'; '.join(differ)}); evaluate it separately"
            )
