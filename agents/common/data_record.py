"""Which data a run was trained on: `train_data.json` in the run directory.

A run's `config.json` says how it was trained, not on what: two runs of one config on
different demo sets would otherwise look like the same run to a results table. The record
names the data directory and, per task, the number of training samples and their episode
seeds, with a SHA-256 of everything the model is fed (each side computes its own digest:
agents/flow/train_data.py, agents/policy/dataset.py), so that a resume with other `--data` is
refused instead of silently mixing two datasets.
"""

from __future__ import annotations

import json
from pathlib import Path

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


def read_record(run_dir: str | Path) -> dict | None:
    """The run's training-data record; None for runs trained before runs kept one."""
    path = Path(run_dir) / TRAIN_DATA_NAME
    return json.loads(path.read_text()) if path.exists() else None


def check_same_data(run_dir: str | Path, record: dict) -> None:
    """Raise ValueError if the run in `run_dir` was trained on other data than `record`'s."""
    saved = read_record(run_dir)
    if saved is not None and saved["sha256"] != record["sha256"]:
        raise ValueError(
            f"{run_dir} was trained on {saved['data_dir']} ({saved['samples']} samples); the "
            f"training split of {record['data_dir']} ({record['samples']} samples) differs. "
            "Resume with the same --data, or train into a new --out directory"
        )


def write_record(run_dir: str | Path, record: dict, step: int) -> None:
    """Write the record unless the run has one: at step 0 for a new run; a run from before
    runs kept records gets it when it resumes, at that step."""
    path = Path(run_dir) / TRAIN_DATA_NAME
    if not path.exists():
        path.write_text(json.dumps({**record, "recorded_at_step": step}, indent=1) + "\n")


def summary(record: dict | None) -> dict | None:
    """What a results table says of the data: directory, samples per task, digest."""
    if record is None:
        return None
    per_task = {task: val["samples"] for task, val in record["tasks"].items()}
    return {
        "data_dir": record["data_dir"],
        "samples": record["samples"],
        "samples_per_task": per_task,
        "sha256": record["sha256"],
    }
