"""Run directories of every trained model: resolved config, checkpoint and loss log.

`RUN/config.json` (the resolved config: a flow `FlowGenConfig` or a `PolicyConfig`),
`RUN/checkpoint.pt` (model, EMA, optimizer, scheduler, step, RNG state; written atomically),
`RUN/loss.csv`; with `--snapshot-steps`, `RUN/snapshots/<run>_step<S>/`: the run as it was at
step S, a run directory of its own.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import torch

CONFIG_NAME = "config.json"
CHECKPOINT_NAME = "checkpoint.pt"
LOSS_LOG_NAME = "loss.csv"
SNAPSHOT_DIR = "snapshots"


def save_checkpoint(run_dir: str | Path, state: dict) -> Path:
    """Write `state` to RUN/checkpoint.pt through a temporary file (a kill never corrupts it)."""
    path = Path(run_dir) / CHECKPOINT_NAME
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    os.replace(tmp, path)
    return path


def save_snapshot(run_dir: str | Path, state: dict, copy_files: tuple[str, ...]) -> Path:
    """Keep the run as it is now, at `state["step"]` = S, as a run directory of its own:
    `RUN/snapshots/<run>_step<S>/` with this checkpoint and copies of `copy_files` (the config,
    the loss log up to S, the training-data record). eval-flow and eval score it like any run (the
    name says which run and step), so one training run gives a learning curve; its learning
    rate is wherever the schedule had it at S, not decayed."""
    run_dir = Path(run_dir)
    snap = run_dir / SNAPSHOT_DIR / f"{run_dir.resolve().name}_step{int(state['step'])}"
    snap.mkdir(parents=True, exist_ok=True)
    for name in copy_files:
        shutil.copyfile(run_dir / name, snap / name)
    save_checkpoint(snap, state)
    return snap


def load_checkpoint(run_dir: str | Path, map_location="cpu") -> dict | None:
    path = Path(run_dir) / CHECKPOINT_NAME
    if not path.exists():
        return None
    return torch.load(path, map_location=map_location, weights_only=False)
