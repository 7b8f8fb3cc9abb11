"""Optimisation settings shared by every trained model, and the dataclass-from-dict helper.

Every run's config (flow or policy) is a frozen dataclass with a `train: TrainConfig` field,
saved as JSON next to its checkpoints and read back through `build_dataclass`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields

PRECISIONS = ("fp32", "bf16", "bf16-encoders")
BF16_PRECISIONS = ("bf16", "bf16-encoders")  # the ones under bfloat16 autocast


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
    # the arithmetic of the forward pass: "fp32", or "bf16": torch.autocast to bfloat16 (the
    # weights, their gradients, the optimizer and EMA stay float32, so no loss scaling) with the
    # convolutions' weights in channels-last order, the layout oneDNN's bfloat16 kernels take.
    # On a CPU with AVX512-BF16 a cpu-preset policy step takes about 0.67 of fp32's time
    # (results/precision/); on one without, bfloat16 is emulated and slower. On a GPU it is
    # the usual mixed precision. Both 20,000-step bf16 policy runs broke late (from step
    # ~10,000-11,500, results/closed_loop/long_bf16/). "bf16-encoders": the same, but the DiT
    # trunk runs in float32 (DiT.float32_under_autocast); its bfloat16 was what broke them, and
    # the step takes ~0.75 of fp32's time instead of 0.67. Inference (eval, eval-flow) runs
    # float32 whatever the training ran.
    precision: str = "fp32"

    def __post_init__(self):
        if self.precision not in PRECISIONS:
            raise ValueError(
                f"precision {self.precision!r}: expected one of {', '.join(PRECISIONS)}"
            )


# ResNet-18 halves its input five times: at 16 px its layer4 opens with a stride-2 3x3
# convolution over a 1x1 map, whose bfloat16 weight gradient on the CPU (oneDNN, torch 2.14.1)
# is NaN or differs from call to call (28 of 30 seeded trials); from 32 px (a 2x2 map) on it is
# the same call after call.
BF16_MIN_IMAGE_PX = 32


def check_precision(train: TrainConfig, image_size: int) -> None:
    """ValueError for bfloat16 training of a model whose images are smaller than
    BF16_MIN_IMAGE_PX."""
    if train.precision in BF16_PRECISIONS and image_size < BF16_MIN_IMAGE_PX:
        raise ValueError(
            f"precision {train.precision} needs images of at least {BF16_MIN_IMAGE_PX} px, "
            f"not {image_size}: "
            "on the CPU the bfloat16 gradient of ResNet-18's layer4 over a 1x1 map is NaN or "
            "changes from run to run; train this size in fp32"
        )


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
