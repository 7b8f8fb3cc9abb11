"""Training a flow-generation run: its demos, data record and augmentation, through the one
training loop of agents/common/train.py."""

from __future__ import annotations

from pathlib import Path

import torch

from faf_sim.data.writer import file_mujoco_versions
from faf_sim.eval.provenance import check_one_mujoco

from ..common.augment import shift_seed
from ..common.data_record import with_versions
from ..common.divergence import DEFAULT_FACTOR
from ..common.train import train
from .augment import random_shift
from .config import FlowGenConfig
from .dataset import FlowDataset, FlowDemos, collate, load_demos, task_files
from .models import build_model
from .train_data import data_record


def shift_augment(cfg: FlowGenConfig):
    """The random shift of I, G and the flow (agents/flow/augment.py), seeded by the step;
    None when `cfg.train.shift_px` is 0."""
    tc = cfg.train
    if not tc.shift_px:
        return None

    def augment(batch: dict, step: int, rank: int) -> dict:
        offsets_rng = torch.Generator().manual_seed(shift_seed(tc.seed, step, rank))
        return random_shift(batch, tc.shift_px, offsets_rng)

    return augment


def training_data(cfg: FlowGenConfig, data_dir: str | Path) -> tuple[FlowDemos, dict]:
    """The training split of `data_dir` for `cfg` and its training-data record (with the
    data's MuJoCo version), as `train_flow` trains on and records them: a command can check
    the record against a run it resumes (agents/common/data_record.check_same_data) before
    training, then pass both on. Task files of different MuJoCo versions raise ValueError
    (faf_sim.eval.provenance.check_one_mujoco)."""
    mujoco = check_one_mujoco(file_mujoco_versions(task_files(data_dir).values()), "train on")
    demos = load_demos(
        data_dir, "train", cfg.flow.horizon, cfg.model.image_size, cfg.data.zero_shot_tasks
    )
    return demos, with_versions(data_record(data_dir, demos), mujoco)


def train_flow(
    cfg: FlowGenConfig,
    data_dir: str | Path,
    out_dir: str | Path,
    device: str | None = None,
    stop_after: int | None = None,
    progress: bool = True,
    snapshot_steps=(),
    data: tuple[FlowDemos, dict] | None = None,
    divergence_factor: float = DEFAULT_FACTOR,
) -> dict:
    """Train (or resume) the flow run in `out_dir` on the training split of `data_dir`;
    returns `{"step", "loss"}` at the end (see agents/common/train.train). Task files of
    different MuJoCo versions are refused (faf_sim.eval.provenance.check_one_mujoco).
    `data`: `training_data(cfg, data_dir)` if the caller has it already (else loaded here).
    `divergence_factor`: when a diverged loss stops the run (agents/common/divergence.py)."""
    demos, record = data if data is not None else training_data(cfg, data_dir)
    return train(
        cfg,
        FlowDataset(demos),
        lambda: build_model(cfg),
        out_dir,
        record=record,
        collate=collate,
        augment=shift_augment(cfg),
        device=device,
        stop_after=stop_after,
        progress=progress,
        snapshot_steps=snapshot_steps,
        divergence_factor=divergence_factor,
    )
