"""The crash-safe HDF5 demo file of one task (DESIGN §8), written by one process.

Crash safety: the file is never modified in place. Each commit copies the current file to
`<file>.tmp`, appends the new demos and updated attributes there, fsyncs it and renames it
over the file (`os.replace` is atomic), so a process killed at any moment (SIGKILL included)
leaves the previous complete file, and at most a stale `.tmp` that the next run overwrites.
Failed seeds go to a small JSON sidecar `<file>.progress.json` (also written by atomic
rename) and into the file's attributes at the next commit, so that a resumed collection skips
every seed already tried. The copy makes a commit cost the file's size (~0.1 s per 100 MB).
One process writes a file: `writer_lock` holds an advisory lock (flock) on it for as long as a
collection runs, so that a second `faf-sim collect` into the same --out, started before the
first has finished, is refused instead of interleaving its commits with the first's (both copy
to the same `.tmp`). The lock is the kernel's, so a killed collector leaves none behind.

Layout (robomimic's, extended): `data` with attrs `env_args` (JSON), `total`, `attempts`,
`failures`, `seed_start`, `shard`, `config`, `faf_sim_version`, `software_versions` (JSON of
`faf_sim.eval.provenance.software_versions()` when the file was created: MuJoCo, mink, numpy...
and the commit; files from before have none); `data/demo_K` (K in seed order) with the
episode's datasets and attrs `instruction`, `seed`, `success_step`, `num_samples`;
`mask/{train, valid, test}` arrays of demo names as bytes. Demos of two MuJoCo versions never
share a file: appending to a file of another version is refused.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import warnings
from collections.abc import Iterator
from pathlib import Path

import h5py
import numpy as np

from faf_sim.data.config import CollectConfig
from faf_sim.eval.provenance import mujoco_version, software_versions
from faf_sim.tracking.episode import Episode

IMAGE_SUFFIX = "_rgb"
VERSIONS_ATTR = "software_versions"


def stored_versions(data: h5py.Group) -> dict | None:
    """The software versions a demo file's `data` group records; None for files from before
    files recorded them."""
    raw = data.attrs.get(VERSIONS_ATTR)
    return None if raw is None else json.loads(raw)


def file_mujoco_versions(paths) -> dict[str, str | None]:
    """`{path: MuJoCo version the demo file was collected with, None = unknown}`."""
    out = {}
    for path in paths:
        with h5py.File(path, "r") as f:
            out[str(path)] = mujoco_version(stored_versions(f["data"]))
    return out


def split_names(names: list[str], valid_fraction: float, test_fraction: float) -> dict:
    """Demo names (in seed order) -> {"train", "valid", "test"}: the last go to test."""
    n = len(names)
    n_test = max(1, round(test_fraction * n)) if n >= 2 and test_fraction > 0 else 0
    n_valid = max(1, round(valid_fraction * n)) if n >= 3 and valid_fraction > 0 else 0
    return {
        "train": names[: n - n_test - n_valid],
        "valid": names[n - n_test - n_valid : n - n_test],
        "test": names[n - n_test :],
    }


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class DemoFileBusy(RuntimeError):
    """Another process is writing the demo file (it holds its `writer_lock`)."""


@contextlib.contextmanager
def writer_lock(path: str | Path) -> Iterator[None]:
    """Hold the writer's lock of the demo file `path` (`DIR/.locks/<file>.lock`, an flock the
    kernel releases when the process ends, however it ends) while the block runs; DemoFileBusy
    at once if another process holds it."""
    path = Path(path)
    lock = path.parent / ".locks" / (path.name + ".lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    with open(lock, "a+") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            holder = f.read().strip() or "another process"
            raise DemoFileBusy(
                f"{path} is being written by {holder} (a faf-sim collect into the same --out "
                "that has not finished): wait for it, or collect into another --out"
            ) from None
        f.truncate(0)
        f.write(f"pid {os.getpid()}\n")
        f.flush()
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


class DemoFile:
    """`DIR/<Name>.hdf5`: read its progress, append demos by atomic commits (one writer at a
    time: `writer_lock`)."""

    def __init__(
        self,
        path: str | Path,
        env_args: dict,
        config: CollectConfig,
        seed_start: int = 0,
        shard: tuple[int, int] = (0, 1),
    ):
        self.path = Path(path)
        self.tmp = self.path.with_name(self.path.name + ".tmp")
        self.sidecar = self.path.with_name(self.path.name + ".progress.json")
        self.env_args = env_args
        self.config = config
        self.seed_start = int(seed_start)
        self.shard = tuple(int(x) for x in shard)
        self.demo_seeds: list[int] = []
        self.failed_seeds: set[int] = set()
        self._load()

    # ------------------------------------------------------------------ progress
    def _load(self) -> None:
        if self.path.exists():
            with h5py.File(self.path, "r") as f:
                data = f["data"]
                stored = json.loads(data.attrs["env_args"])
                self._check_compatible(stored, data)
                names = sorted(data.keys(), key=lambda k: int(k.split("_")[-1]))
                self.demo_seeds = [int(data[name].attrs["seed"]) for name in names]
                self.failed_seeds = set(json.loads(data.attrs.get("failed_seeds", "[]")))
        if self.sidecar.exists():
            try:
                record = json.loads(self.sidecar.read_text())
                self.failed_seeds |= set(record.get("failed_seeds", []))
            except (json.JSONDecodeError, OSError):
                pass  # a sidecar is only written by atomic rename; ignore a foreign one

    def _check_compatible(self, stored: dict, data: h5py.Group) -> None:
        def key(args: dict) -> dict:  # as stored: JSON turns tuples into lists
            return {k: v for k, v in json.loads(json.dumps(args)).items() if k != "faf_sim_version"}

        if key(stored) != key(self.env_args):
            raise ValueError(
                f"{self.path} was collected with other settings ({json.dumps(key(stored))}); "
                f"this run has {json.dumps(key(self.env_args))}: use another --out or remove it"
            )
        start, shard = int(data.attrs["seed_start"]), tuple(int(x) for x in data.attrs["shard"])
        if (start, shard) != (self.seed_start, self.shard):
            raise ValueError(
                f"{self.path} holds seeds from --seed-start {start} --shard {shard[0]}/{shard[1]}"
                f", not {self.seed_start} {self.shard[0]}/{self.shard[1]}"
            )
        stored_mujoco = mujoco_version(stored_versions(data))
        installed = mujoco_version(software_versions(commit=False))
        if stored_mujoco is None:
            warnings.warn(
                f"{self.path} records no MuJoCo version (collected before files recorded one); "
                f"appending demos made with mujoco {installed} to it: if it was collected with "
                "another version, the file mixes two physics",
                UserWarning,
                stacklevel=3,
            )
        elif stored_mujoco != installed:
            raise ValueError(
                f"{self.path} was collected with mujoco {stored_mujoco}; this install has mujoco "
                f"{installed}: its demos and new ones would come from two physics. Use another "
                f"--out, or install mujoco=={stored_mujoco} to append to it"
            )

    @property
    def total(self) -> int:
        return len(self.demo_seeds)

    @property
    def tried(self) -> set[int]:
        """Seeds already resolved (kept demos and failures)."""
        return set(self.demo_seeds) | self.failed_seeds

    @property
    def attempts(self) -> int:
        return len(self.tried)

    # ------------------------------------------------------------------ writing
    def record_failure(self, seed: int, why: str = "") -> None:
        """Remember a failed seed (sidecar now, file attributes at the next commit)."""
        self.failed_seeds.add(int(seed))
        tmp = self.sidecar.with_name(self.sidecar.name + ".tmp")
        tmp.write_text(json.dumps({"failed_seeds": sorted(self.failed_seeds), "last": why}))
        os.replace(tmp, self.sidecar)

    def commit(self, episodes: list[Episode]) -> None:
        """Append successful `episodes` (seeds above those stored) in one atomic step."""
        if not episodes:
            return
        if self.path.exists():
            shutil.copyfile(self.path, self.tmp)
            mode = "a"
        else:
            mode = "w"
        with h5py.File(self.tmp, mode) as f:
            data = f["data"] if "data" in f else self._create(f)
            for episode in sorted(episodes, key=lambda e: e.seed):
                if self.demo_seeds and episode.seed <= self.demo_seeds[-1]:
                    raise ValueError(f"seed {episode.seed} is not above the last stored seed")
                self._write_demo(data, f"demo_{self.total}", episode)
                self.demo_seeds.append(episode.seed)
            data.attrs["total"] = self.total
            data.attrs["attempts"] = self.attempts
            data.attrs["failures"] = len(self.failed_seeds)
            data.attrs["failed_seeds"] = json.dumps(sorted(self.failed_seeds))
            data.attrs["num_samples_total"] = int(
                sum(int(data[k].attrs["num_samples"]) for k in data.keys())
            )
            self._write_mask(f)
        _fsync(self.tmp)
        os.replace(self.tmp, self.path)
        _fsync(self.path.parent)

    def finish(self) -> None:
        """The task is complete: its failures are in the file, the sidecar can go."""
        if self.path.exists() and self.sidecar.exists():
            with h5py.File(self.path, "r") as f:
                stored = set(json.loads(f["data"].attrs.get("failed_seeds", "[]")))
            if stored >= self.failed_seeds:
                self.sidecar.unlink()

    def _create(self, f: h5py.File) -> h5py.Group:
        import faf_sim

        data = f.create_group("data")
        data.attrs["env_args"] = json.dumps(self.env_args, sort_keys=True)
        data.attrs["config"] = self.config.to_json()
        data.attrs["faf_sim_version"] = faf_sim.__version__
        data.attrs[VERSIONS_ATTR] = json.dumps(software_versions())
        data.attrs["seed_start"] = self.seed_start
        data.attrs["shard"] = np.array(self.shard, dtype=np.int64)
        return data

    def _write_demo(self, data: h5py.Group, name: str, episode: Episode) -> None:
        g = data.create_group(name)
        for key, value in episode.arrays.items():
            kwargs = {}
            if key.endswith(IMAGE_SUFFIX) and value.ndim == 4 and self.config.compression != "none":
                kwargs = {"compression": self.config.compression, "chunks": (1, *value.shape[1:])}
                if self.config.compression == "gzip":
                    kwargs["compression_opts"] = self.config.compression_level
            g.create_dataset(key, data=value, **kwargs)
        g.attrs["instruction"] = episode.instruction
        g.attrs["seed"] = int(episode.seed)
        g.attrs["success_step"] = int(episode.success_step)
        g.attrs["num_samples"] = int(episode.num_samples)

    def _write_mask(self, f: h5py.File) -> None:
        names = [f"demo_{k}" for k in range(self.total)]
        splits = split_names(names, self.config.valid_fraction, self.config.test_fraction)
        if "mask" in f:
            del f["mask"]
        mask = f.create_group("mask")
        for split, members in splits.items():
            mask.create_dataset(split, data=np.array([m.encode() for m in members], dtype="S"))
