"""Software versions in every dataset, run and report, and the refusal to mix MuJoCo versions
(issue 22)."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from importlib import metadata

import h5py
import numpy as np
import pytest
import torch

from faf_sim.agents.common.data_record import (
    TRAIN_DATA_NAME,
    check_same_data,
    read_record,
    with_versions,
)
from faf_sim.agents.flow.config import preset, with_method
from faf_sim.agents.flow.dataset import load_demos
from faf_sim.agents.flow.evaluate import data_mujoco, evaluate_runs
from faf_sim.agents.flow.synthetic_data import write_task_file
from faf_sim.agents.flow.train_data import demos_digest
from faf_sim.agents.flow.training import train_flow
from faf_sim.data import writer
from faf_sim.data.config import CollectConfig
from faf_sim.data.merge import merge_shards
from faf_sim.data.writer import VERSIONS_ATTR, DemoFile, file_mujoco_versions, stored_versions
from faf_sim.eval.provenance import check_one_mujoco, software_versions
from faf_sim.tracking.episode import Episode

torch.set_num_threads(1)
R = 32  # synthetic image size [px]
INSTALLED = metadata.version("mujoco")
OTHER = "9.9.9"  # a MuJoCo version that is not this install's


def _set_mujoco(path, version: str | None) -> None:
    """Mark a demo file as collected with MuJoCo `version` (None: a file from before)."""
    with h5py.File(path, "a") as f:
        if version is None:
            f["data"].attrs.pop(VERSIONS_ATTR, None)
        else:
            f["data"].attrs[VERSIONS_ATTR] = json.dumps({**software_versions(), "mujoco": version})


def _task_file(path, task="BinPicking", demos=6, version=INSTALLED, seed_start=0):
    write_task_file(path, task, demos, R, seed_start=seed_start)
    _set_mujoco(path, version)
    return path


def test_software_versions_are_the_installed_ones_and_need_no_torch():
    versions = software_versions()
    for name in ("mujoco", "mink", "daqp", "qpsolvers", "numpy", "torch"):
        assert versions[name] == metadata.version(name), name
    assert versions["faf_sim"] and versions["python"] and "commit" in versions
    assert "commit" not in software_versions(commit=False)
    code = (
        "import sys; from faf_sim.eval.provenance import software_versions; "
        "v = software_versions(); assert 'torch' not in sys.modules, 'torch imported'; "
        "print(v['mujoco'])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == INSTALLED


def test_one_mujoco_refuses_two_versions_naming_both_and_warns_on_unknown():
    assert check_one_mujoco({"a": "4.0.1", "b": "4.0.1"}, "train on") == "4.0.1"
    with pytest.raises(ValueError, match=r"mujoco 4\.0\.1: a; mujoco 4\.1\.0: b"):
        check_one_mujoco({"a": "4.0.1", "b": "4.1.0"}, "train on")
    with pytest.warns(UserWarning, match="MuJoCo version unknown for old"):
        assert check_one_mujoco({"old": None, "a": "4.0.1"}, "merge") == "4.0.1"
    with pytest.warns(UserWarning, match="unknown"):
        assert check_one_mujoco({"old": None}, "merge") is None


# ---------------------------------------------------------------------- collect and merge
def _episode(seed: int) -> Episode:
    return Episode(seed, True, 2, 3, "do it", {"actions": np.zeros((3, 8), np.float32)})


def _demo_file(path, shard=(0, 1)) -> DemoFile:
    return DemoFile(path, {"task": "BinPicking"}, CollectConfig(), shard=shard)


def test_demo_file_records_versions_and_refuses_appends_of_another_mujoco(tmp_path, monkeypatch):
    path = tmp_path / "BinPicking.hdf5"
    _demo_file(path).commit([_episode(0)])
    with h5py.File(path, "r") as f:
        stored = stored_versions(f["data"])
    assert stored.keys() == software_versions().keys() and stored["mujoco"] == INSTALLED
    assert file_mujoco_versions([path]) == {str(path): INSTALLED}
    _demo_file(path).commit([_episode(1)])  # the same MuJoCo appends
    other = {**software_versions(), "mujoco": OTHER}
    monkeypatch.setattr(writer, "software_versions", lambda commit=True: other)
    with pytest.raises(ValueError, match=rf"collected with mujoco {INSTALLED}; .* mujoco {OTHER}"):
        _demo_file(path)
    _set_mujoco(path, None)  # a file from before files recorded versions
    with pytest.warns(UserWarning, match="records no MuJoCo version"):
        _demo_file(path).commit([_episode(2)])
    assert file_mujoco_versions([path]) == {str(path): None}  # still unknown, not relabelled


def test_merge_refuses_shards_of_two_mujoco_versions(tmp_path):
    for i in range(2):
        _demo_file(tmp_path / f"BinPicking.shard{i}of2.hdf5", (i, 2)).commit([_episode(i)])
    merged = merge_shards(tmp_path, "BinPicking")
    assert file_mujoco_versions([merged]) == {str(merged): INSTALLED}
    _set_mujoco(tmp_path / "BinPicking.shard1of2.hdf5", OTHER)
    with pytest.raises(ValueError, match=rf"merge .*mujoco {INSTALLED}: .*mujoco {OTHER}"):
        merge_shards(tmp_path, "BinPicking")
    _set_mujoco(tmp_path / "BinPicking.shard1of2.hdf5", None)
    with pytest.warns(UserWarning, match="unknown for .*shard1of2"):
        merged = merge_shards(tmp_path, "BinPicking")
    assert file_mujoco_versions([merged]) == {str(merged): None}


# ---------------------------------------------------------------------- train-flow, eval-flow
def _cfg(steps=2):
    cfg = with_method(preset("tiny"), "faf")
    return replace(
        cfg,
        train=replace(cfg.train, steps=steps, ckpt_every=1000, log_every=1),
        data=replace(cfg.data, zero_shot_tasks=("StackCup",)),
    )


def test_versions_attr_leaves_the_training_digest_alone(tmp_path):
    path = _task_file(tmp_path / "BinPicking.hdf5", version=None)
    before = demos_digest(load_demos(tmp_path, "train", 8, R))
    _set_mujoco(path, INSTALLED)
    assert demos_digest(load_demos(tmp_path, "train", 8, R)) == before


def test_train_flow_records_versions_and_refuses_mixed_or_other_mujoco_data(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    _task_file(data / "BinPicking.hdf5")
    _task_file(data / "StackCup.hdf5", "StackCup", 3)
    cfg = _cfg()
    train_flow(cfg, data, tmp_path / "run", stop_after=1, progress=False)
    record = read_record(tmp_path / "run")
    assert record["data_mujoco"] == INSTALLED
    assert record["software"]["torch"] == metadata.version("torch")
    assert record["software"]["mujoco"] == INSTALLED and "commit" in record["software"]
    _set_mujoco(data / "StackCup.hdf5", OTHER)  # two versions in one directory
    with pytest.raises(ValueError, match=rf"train on .*mujoco {INSTALLED}: .*mujoco {OTHER}"):
        train_flow(cfg, data, tmp_path / "new", progress=False)
    assert not (tmp_path / "new").exists()
    # resume on other data of another MuJoCo version: the refusal names both
    other = tmp_path / "other"
    other.mkdir()
    _task_file(other / "BinPicking.hdf5", demos=7, version=OTHER)
    with pytest.raises(ValueError, match=rf"collected with mujoco {INSTALLED}, not mujoco {OTHER}"):
        train_flow(cfg, other, tmp_path / "run", progress=False)


def test_resume_warns_when_the_record_or_the_data_names_no_version(tmp_path):
    record = {"data_dir": "d", "samples": 1, "tasks": {}, "sha256": "abc"}
    (tmp_path / TRAIN_DATA_NAME).write_text(json.dumps(record))  # a run from before
    with pytest.warns(UserWarning, match="names no MuJoCo version"):
        check_same_data(tmp_path, with_versions(record, INSTALLED))
    (tmp_path / TRAIN_DATA_NAME).write_text(json.dumps(with_versions(record, INSTALLED)))
    with pytest.warns(UserWarning, match=rf"data of mujoco {INSTALLED}; .*records mujoco {OTHER}"):
        check_same_data(tmp_path, with_versions(record, OTHER))  # same samples, other physics


def _run_dir(path, version: str | None):
    path.mkdir()
    record = {"data_dir": "d", "samples": 1, "tasks": {}, "sha256": "abc"}
    (path / TRAIN_DATA_NAME).write_text(json.dumps(with_versions(record, version)))
    return path


def test_eval_flow_refuses_runs_or_test_sets_of_another_mujoco(tmp_path):
    data, test = tmp_path / "data", tmp_path / "test"
    data.mkdir()
    test.mkdir()
    _task_file(data / "BinPicking.hdf5")
    _task_file(test / "BinPicking.hdf5", seed_start=1000, version=OTHER)
    run_a, run_b = _run_dir(tmp_path / "a", INSTALLED), _run_dir(tmp_path / "b", OTHER)
    assert data_mujoco([run_a], data) == INSTALLED
    with pytest.raises(ValueError, match=rf"mujoco {INSTALLED}: .*a \(its training data\).*"):
        data_mujoco([run_a, run_b], data)
    with pytest.raises(ValueError, match=rf"score together .*mujoco {OTHER}: .*test"):
        evaluate_runs([run_a], data, test_dir=test)  # refused before any model is loaded
    with pytest.warns(UserWarning, match="unknown for .*c"):
        assert data_mujoco([_run_dir(tmp_path / "c", None)], data) == INSTALLED
