"""Which data a run was trained on: `train_data.json` in the run directory.

A run's `config.json` says how it was trained, not on what: two runs of one config on
different demo sets would otherwise look like the same run to a results table. The record
names the data directory and, per task, the number of training samples and their episode
seeds, with a SHA-256 of everything the model is fed (each side computes its own digest:
agents/flow/train_data.py, agents/policy/dataset.py), so that a resume with other `--data` is
refused instead of silently mixing two datasets. `with_versions` adds the MuJoCo version the
data was collected with (`data_mujoco`) and the software that trained the run (`software`:
faf-sim, mujoco, mink, numpy, torch and the commit); a resume on data of another MuJoCo
version is refused, naming both.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

from faf_sim.eval.provenance import software_versions

TRAIN_DATA_NAME = "train_data.json"


def make_record(data_dir: str | Path, tasks: list[str], seeds: list[int], digest: str) -> dict:
    """The record of a training split whose samples came from episodes (`tasks[i]`,
    `seeds[i]`) and whose model inputs hash to `digest`."""
    per_task: dict = {}
    for task, seed in zip(tasks, seeds):
        per_task.setdefault(task, []).append(int(seed))
    return {
        "data_dir": str(Path(data_dir).resolve()),
        "samples": len(tasks),
        "tasks": {task: {"samples": len(s), "seeds": sorted(s)} for task, s in per_task.items()},
        "sha256": digest,
    }


def with_versions(record: dict, data_mujoco: str | None) -> dict:
    """`record` with the MuJoCo version of its data (None = the files record none) and the
    versions of the software training on it."""
    return {**record, "data_mujoco": data_mujoco, "software": software_versions()}


def data_mujoco(record: dict | None) -> str | None:
    """The MuJoCo version a run's training data was collected with; None if unknown."""
    return (record or {}).get("data_mujoco")


def _mujoco(version: str | None) -> str:
    return f"mujoco {version}" if version else "an unknown MuJoCo version"


def read_record(run_dir: str | Path) -> dict | None:
    """The run's training-data record; None for runs trained before runs kept one."""
    path = Path(run_dir) / TRAIN_DATA_NAME
    return json.loads(path.read_text()) if path.exists() else None


def check_same_data(run_dir: str | Path, record: dict) -> None:
    """Raise ValueError if the run in `run_dir` was trained on other data than `record`'s."""
    saved = read_record(run_dir)
    if saved is None:
        return
    old, new = _mujoco(data_mujoco(saved)), _mujoco(data_mujoco(record))
    versions = f" (collected with {old}, not {new})" if old != new else ""
    if saved["sha256"] != record["sha256"]:
        raise ValueError(
            f"{run_dir} was trained on {saved['data_dir']} ({saved['samples']} samples); the "
            f"training split of {record['data_dir']} ({record['samples']} samples) differs"
            f"{versions}. Resume with the same --data, or train into a new --out directory"
        )
    if "data_mujoco" not in saved:
        warnings.warn(
            f"{run_dir}'s training-data record names no MuJoCo version (recorded before "
            f"records had one); resuming it on data of {new}",
            UserWarning,
            stacklevel=2,
        )
    elif old != new:  # the same samples, but re-collected with another physics
        warnings.warn(
            f"{run_dir} was trained on data of {old}; {record['data_dir']} has the same "
            f"samples but records {new}",
            UserWarning,
            stacklevel=2,
        )


def write_record(run_dir: str | Path, record: dict, step: int) -> None:
    """Write the record unless the run has one: at step 0 for a new run; a run from before
    runs kept records gets it when it resumes, at that step."""
    path = Path(run_dir) / TRAIN_DATA_NAME
    if not path.exists():
        path.write_text(json.dumps({**record, "recorded_at_step": step}, indent=1) + "\n")


def summary(record: dict | None) -> dict | None:
    """What a results table says of the data: directory, samples per task, digest, the
    data's MuJoCo version (None = unknown)."""
    if record is None:
        return None
    per_task = {task: val["samples"] for task, val in record["tasks"].items()}
    return {
        "data_dir": record["data_dir"],
        "samples": record["samples"],
        "samples_per_task": per_task,
        "sha256": record["sha256"],
        "data_mujoco": data_mujoco(record),
    }
