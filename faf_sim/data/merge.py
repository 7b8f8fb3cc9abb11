"""Join the shard files of a task (`<Name>.shard<i>of<n>.hdf5`) into `<Name>.hdf5`.

Demos are renumbered in seed order, counters are summed, splits recomputed; the merged file
is written to a temporary name and renamed, so it appears complete or not at all. Shards
collected with different MuJoCo versions are refused (see faf_sim.eval.provenance).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np

from faf_sim.data.config import CollectConfig
from faf_sim.data.writer import VERSIONS_ATTR, file_mujoco_versions, split_names
from faf_sim.eval.provenance import check_one_mujoco


def merge_shards(out_dir: str | Path, task: str) -> Path:
    """Merge every shard file of `task` under `out_dir`; returns the merged file's path."""
    out = Path(out_dir)
    shards = sorted(out.glob(f"{task}.shard*of*.hdf5"))
    if not shards:
        raise FileNotFoundError(f"no shard files {task}.shard*of*.hdf5 in {out}")
    check_one_mujoco(file_mujoco_versions(shards), "merge")
    target = out / f"{task}.hdf5"
    tmp = target.with_name(target.name + ".tmp")
    sources = [h5py.File(p, "r") for p in shards]
    try:
        first = sources[0]["data"]
        demos = sorted(
            ((int(f["data"][k].attrs["seed"]), f, k) for f in sources for k in f["data"]),
            key=lambda item: item[0],
        )
        with h5py.File(tmp, "w") as dst:
            data = dst.create_group("data")
            for key in ("env_args", "config", "faf_sim_version", "seed_start"):
                data.attrs[key] = first.attrs[key]
            if all(VERSIONS_ATTR in f["data"].attrs for f in sources):  # else: unknown
                data.attrs[VERSIONS_ATTR] = first.attrs[VERSIONS_ATTR]
            data.attrs["shard"] = np.array([0, 1])
            data.attrs["merged_from"] = json.dumps([p.name for p in shards])
            failed = sorted(
                s for f in sources for s in json.loads(f["data"].attrs.get("failed_seeds", "[]"))
            )
            for k, (_, src, name) in enumerate(demos):
                src.copy(src["data"][name], data, name=f"demo_{k}")
            data.attrs["total"] = len(demos)
            data.attrs["failed_seeds"] = json.dumps(failed)
            data.attrs["failures"] = len(failed)
            data.attrs["attempts"] = len(demos) + len(failed)
            config = CollectConfig.from_dict(json.loads(first.attrs["config"]))
            names = [f"demo_{k}" for k in range(len(demos))]
            mask = dst.create_group("mask")
            for split, members in split_names(
                names, config.valid_fraction, config.test_fraction
            ).items():
                mask.create_dataset(split, data=np.array([m.encode() for m in members], dtype="S"))
    finally:
        for f in sources:
            f.close()
    os.replace(tmp, target)
    return target
