"""Helpers for tests that handle trained run directories."""

from __future__ import annotations

import json
import shutil
from pathlib import Path


def copy_run_with(run: Path, out: Path, section: str, **changes) -> Path:
    """A copy of the run directory `run` at `out` whose config.json has `changes` in `section`
    (e.g. "data", zero_shot_tasks=[...]); the weights are those of `run`."""
    shutil.copytree(run, out)
    cfg = json.loads((out / "config.json").read_text())
    cfg[section].update(changes)
    (out / "config.json").write_text(json.dumps(cfg))
    return out
