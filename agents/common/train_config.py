"""Optimisation settings shared by every trained model, and the dataclass-from-dict helper.

Every run's config (flow or policy) is a frozen dataclass with a `train: TrainConfig` field,
saved as JSON next to its checkpoints and read back through `build_dataclass`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields


@dataclass(frozen=True)
class TrainConfig:
    """Optimisation (paper Table 5 in the `paper` presets)."""

    # optimizer steps. Flow cpu preset at batch 32 on this 2-core host: faf, fm and the
    # ablations 1800 steps in 38-45 min as two 1-thread jobs sharing the cores; diffusion (its
    # trunk sees N tokens, not H) in 35 min alone with 2 threads. At 600 steps every flow
    # method was undertrained (fm 112.9 px EE ADE in-domain against 45.2 at 1800).
    steps: int = 1800
    batch_size: int = 32  # global batch (split across DDP ranks)
    lr: float = 3e-4  # peak learning rate of AdamW
    weight_decay: float = 0.01
    warmup_steps: int = 180  # linear warmup (10% of the steps, as 9k of the paper's 100k), then
    # cosine decay to 0
    ema_decay: float = 0.999  # EMA of the weights (ramped up as min(decay, (1+s)/(10+s)))
    grad_clip: float = 1.0  # max global gradient norm; 0 disables
    # random translation of the model's input images, up to this many model pixels (flows:
    # I, G and the flow together, agents/flow/augment.py; policies: each observation image);
    # 0 = none
    shift_px: int = 0
    seed: int = 0
    num_workers: int = 0  # DataLoader workers
    log_every: int = 10  # rows of loss.csv [steps]
    ckpt_every: int = 200  # checkpoint period [steps]


def build_dataclass(cls, values: dict):
    """`cls(**values)` with nested dataclasses built recursively and lists made tuples where
    the default is a tuple (JSON has no tuples); unknown fields are an error."""
    known = {f.name: f for f in fields(cls)}
    unknown = set(values) - set(known)
    if unknown:
        raise ValueError(f"unknown {cls.__name__} fields {sorted(unknown)}")
    defaults = cls()
    kwargs = {}
    for name, value in values.items():
        default = getattr(defaults, name)
        if dataclasses.is_dataclass(default):
            value = build_dataclass(type(default), value)
        elif isinstance(default, tuple):
            value = tuple(value)
        kwargs[name] = value
    return cls(**kwargs)
