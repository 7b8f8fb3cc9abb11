"""Model factory: the method named in a config -> its `FlowModel`; a trained run's model."""

from __future__ import annotations

from pathlib import Path

from ..common.checkpoint import CHECKPOINT_NAME, CONFIG_NAME, load_checkpoint
from .base import FlowModel
from .config import FlowGenConfig, load_config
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


def load_run(run_dir: str | Path, device="cpu", use_ema: bool = True):
    """The trained model of a run (EMA weights by default), in eval mode, and its config."""
    run_dir = Path(run_dir)
    cfg: FlowGenConfig = load_config(run_dir / CONFIG_NAME)
    state = load_checkpoint(run_dir)
    if state is None:
        raise FileNotFoundError(f"{run_dir} has no {CHECKPOINT_NAME}")
    model: FlowModel = build_model(cfg)
    model.load_state_dict(state["ema" if use_ema else "model"])
    return model.to(device).eval(), cfg
