"""Helpers for tests that handle trained run directories and the scripts that read them."""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import sys
from pathlib import Path


def copy_run_with(run: Path, out: Path, section: str, **changes) -> Path:
    """A copy of the run directory `run` at `out` whose config.json has `changes` in `section`
    (e.g. "data", zero_shot_tasks=[...]); the weights are those of `run`."""
    shutil.copytree(run, out)
    cfg = json.loads((out / "config.json").read_text())
    cfg[section].update(changes)
    (out / "config.json").write_text(json.dumps(cfg))
    return out


def load_script(name: str):
    """The module of `scripts/<name>.py` (the scripts are not a package). scripts/ goes on
    sys.path, as for `python scripts/<name>.py`, so that a script imports its siblings."""
    path = Path(__file__).resolve().parents[1] / "scripts" / f"{name}.py"
    if str(path.parent) not in sys.path:
        sys.path.insert(0, str(path.parent))
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def set_ddp_env(rank: int, world: int, port: int) -> None:
    """The environment torchrun gives rank `rank` of `world` (one machine, `port`), for the
    DDP tests' spawned workers."""
    os.environ.update(
        {
            "WORLD_SIZE": str(world),
            "RANK": str(rank),
            "LOCAL_RANK": str(rank),
            "MASTER_ADDR": "127.0.0.1",
            "MASTER_PORT": str(port),
        }
    )
