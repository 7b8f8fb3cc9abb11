"""Crash safety: a collection SIGKILLed mid-run resumes to exactly N demos; runs are
deterministic; a finished collection is left alone."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

N_DEMOS = 3
ARGS = ["--tasks", "ReachTarget", "--episodes", str(N_DEMOS), "--image-size", "48", "--quiet"]


def _collect_cmd(out) -> list[str]:
    return [sys.executable, "-m", "faf_sim.cli", "collect", "--out", str(out), *ARGS]


def _demos(path) -> int:
    try:
        with h5py.File(path, "r") as f:
            return int(f["data"].attrs["total"])
    except (OSError, KeyError):
        return 0


def _contents(path) -> dict:
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(
            lambda name, d: out.__setitem__(name, d[()]) if isinstance(d, h5py.Dataset) else None
        )  # noqa: E501
        for name in f["data"]:
            out[f"{name}@seed"] = int(f["data"][name].attrs["seed"])
    return out


def test_sigkill_resume_and_determinism(tmp_path):
    killed, fresh = tmp_path / "killed", tmp_path / "fresh"
    path = killed / "ReachTarget.hdf5"
    proc = subprocess.Popen(_collect_cmd(killed), stdout=subprocess.DEVNULL)
    deadline = time.time() + 120
    while _demos(path) < 1 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    time.sleep(0.3)  # into the next episode (or a commit)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = _demos(path)
    assert 1 <= done <= N_DEMOS  # readable, with the demos finished before the kill
    with h5py.File(path, "r") as f:
        for k in range(done):
            assert f[f"data/demo_{k}/obs/head_fixed_rgb"].shape[0] > 1
    subprocess.run(_collect_cmd(killed), check=True, stdout=subprocess.DEVNULL)
    assert _demos(path) == N_DEMOS
    with h5py.File(path, "r") as f:
        seeds = [int(f["data"][f"demo_{k}"].attrs["seed"]) for k in range(N_DEMOS)]
        assert len(f["data"]) == N_DEMOS and seeds == sorted(set(seeds))
    # Re-running a finished collection changes nothing.
    mtime = path.stat().st_mtime_ns
    subprocess.run(_collect_cmd(killed), check=True, stdout=subprocess.DEVNULL)
    assert path.stat().st_mtime_ns == mtime
    # An uninterrupted collection with the same seeds gives the same dataset.
    subprocess.run(_collect_cmd(fresh), check=True, stdout=subprocess.DEVNULL)
    a, b = _contents(path), _contents(fresh / "ReachTarget.hdf5")
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def test_a_second_collect_into_a_file_being_written_is_refused(tmp_path, capsys):
    """While one collection holds a task file's writer lock, another `faf-sim collect` of it
    stops with exit 2 before any episode, naming the file; nothing is written. (A SIGKILLed
    collector's lock goes with it: the resume above takes it again.)"""
    from faf_sim.cli import main
    from faf_sim.data.writer import writer_lock

    path = tmp_path / "ReachTarget.hdf5"
    with writer_lock(path):
        assert main(["collect", "--out", str(tmp_path), *ARGS]) == 2
        err = capsys.readouterr().err
        assert f"{path} is being written by pid {os.getpid()}" in err and "another --out" in err
    assert not path.exists() and not path.with_name(path.name + ".tmp").exists()
    with writer_lock(path):  # released: free again
        pass
