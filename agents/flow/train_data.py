"""The training-data record of a flow run (agents/common/data_record.py): its digest covers the
tasks, seeds and arrays of the training split at the model's image size."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ..common.data_record import make_record
from .dataset import FlowDemos


def demos_digest(demos: FlowDemos) -> str:
    """SHA-256 (hex) of a split's tasks, seeds and arrays: equal iff the samples are equal."""
    h = hashlib.sha256()
    h.update("\n".join(f"{t}:{s}" for t, s in zip(demos.task, demos.seed.tolist())).encode())
    for arr in (demos.image, demos.goal, demos.tracks_px, demos.visible, demos.point_is_ee):
        h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def data_record(data_dir: str | Path, demos: FlowDemos) -> dict:
    """The training-data record of `demos` (the training split loaded from `data_dir`), with
    the side of its images [px] (a policy that conditions on this run's flows must see the
    same size of I and G)."""
    record = make_record(data_dir, demos.task, demos.seed.tolist(), demos_digest(demos))
    return {**record, "image_px": sorted({int(px) for px in demos.image_px.tolist()})}
