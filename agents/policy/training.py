"""Training a policy run: its demos, normalizer statistics, data record and augmentation,
through the one training loop of agents/common/train.py."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import torch

from faf_sim.data.writer import file_mujoco_versions
from faf_sim.eval.provenance import check_one_mujoco

from ..common.data_record import with_versions
from ..common.divergence import DEFAULT_FACTOR
from ..common.train import train
from ..flow.dataset import task_files
from .augment import make_augment
from .config import PolicyConfig
from .dataset import (
    DataError,
    PolicyDataset,
    data_record,
    load_policy_demos,
    normalizer_actions,
    vocabulary,
)
from .model import ChunkPolicy


def resolve_config(cfg: PolicyConfig, demos) -> PolicyConfig:
    """`cfg` with what the data decides: the tasks trained on and DP-Lang's vocabulary."""
    tasks = cfg.tasks or tuple(dict.fromkeys(demos.task))
    words = cfg.vocabulary or (vocabulary(demos.instruction) if cfg.cond == "lang" else ())
    return replace(
        cfg,
        tasks=tuple(tasks),
        vocabulary=tuple(words),
        data_image_size=demos.image_px,
        data_gaze=demos.env["gaze"],
        data_ik_feedback=demos.env["ik_feedback"],
        data_prop_contacts=demos.env["prop_contacts"],
    )


def build_policy(cfg: PolicyConfig, demos) -> ChunkPolicy:
    """A new policy whose normalizers are fitted on `demos`."""
    model = ChunkPolicy(cfg)
    model.set_statistics(
        torch.from_numpy(normalizer_actions(demos, cfg)), torch.from_numpy(demos.state)
    )
    return model


def prepare(cfg: PolicyConfig, data_dir: str | Path, split: str | None = None, extra_dirs=()):
    """(the resolved config, the demos, the training-data record) of a run on `data_dir` (and
    every demo of `extra_dirs`, load_policy_demos): what training needs before it starts. Task
    files of different MuJoCo versions are refused; DataError for demo files that cannot train
    this policy."""
    used = []
    for directory in [data_dir, *extra_dirs]:
        files = task_files(directory)
        used += [files[t] for t in cfg.tasks if t in files] if cfg.tasks else list(files.values())
    try:
        mujoco = check_one_mujoco(file_mujoco_versions(used), "train on")
    except ValueError as err:
        raise DataError(str(err)) from None
    demos = load_policy_demos(data_dir, cfg, split, extra_dirs)
    record = data_record(data_dir, demos, extra_dirs)
    return resolve_config(cfg, demos), demos, with_versions(record, mujoco)


def train_policy(
    cfg: PolicyConfig,
    data_dir: str | Path,
    out_dir: str | Path,
    device: str | None = None,
    stop_after: int | None = None,
    progress: bool = True,
    snapshot_steps=(),
    split: str | None = None,
    prepared: tuple | None = None,
    extra_dirs=(),
    divergence_factor: float = DEFAULT_FACTOR,
) -> dict:
    """Train (or resume) the policy run in `out_dir` on the demos of `data_dir` (`split`: a
    `mask/` split, None = every demo); returns `{"step", "loss"}` (agents/common/train.train).
    `extra_dirs`: demo directories whose every demo joins (prepare). `prepared`: what
    `prepare(cfg, data_dir, split, extra_dirs)` returned, if the caller has it already (the
    data is then not read again)."""
    cfg, demos, record = prepared or prepare(cfg, data_dir, split, extra_dirs)
    return train(
        cfg,
        PolicyDataset(demos, cfg),
        lambda: build_policy(cfg, demos),
        out_dir,
        record=record,
        augment=make_augment(cfg),
        device=device,
        stop_after=stop_after,
        progress=progress,
        snapshot_steps=snapshot_steps,
        divergence_factor=divergence_factor,
    )
