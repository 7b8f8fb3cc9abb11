"""Model factory: the method named in a config -> its `FlowModel`."""

from __future__ import annotations

from .base import FlowModel
from .config import FlowGenConfig
from .diffusion import Track2ActDiffusion
from .faf import FlowAsFlow
from .flow_matching import FlowMatching

MODEL_CLASSES = {"faf": FlowAsFlow, "fm": FlowMatching, "diffusion": Track2ActDiffusion}


def build_model(cfg: FlowGenConfig) -> FlowModel:
    try:
        cls = MODEL_CLASSES[cfg.flow.method]
    except KeyError:
        raise ValueError(
            f"unknown method {cfg.flow.method!r}; expected one of {sorted(MODEL_CLASSES)}"
        ) from None
    return cls(cfg)
