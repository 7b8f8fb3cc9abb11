"""Run directories: resolved config, checkpoint and loss log.

`RUN/config.json` (the resolved `FlowGenConfig`), `RUN/checkpoint.pt` (model, EMA, optimizer,
scheduler, step, RNG state; written atomically), `RUN/loss.csv`.
"""

from __future__ import annotations

import os
from pathlib import Path

import torch

from .base import FlowModel
from .config import FlowGenConfig, load_config
from .models import build_model

CONFIG_NAME = "config.json"
CHECKPOINT_NAME = "checkpoint.pt"
LOSS_LOG_NAME = "loss.csv"


def save_checkpoint(run_dir: str | Path, state: dict) -> Path:
    """Write `state` to RUN/checkpoint.pt through a temporary file (a kill never corrupts it)."""
    path = Path(run_dir) / CHECKPOINT_NAME
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    os.replace(tmp, path)
    return path


def load_checkpoint(run_dir: str | Path, map_location="cpu") -> dict | None:
    path = Path(run_dir) / CHECKPOINT_NAME
    if not path.exists():
        return None
    return torch.load(path, map_location=map_location, weights_only=False)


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
