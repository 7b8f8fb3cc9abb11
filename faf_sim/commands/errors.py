"""A user's mistakes: `UserError`, which `faf-sim` prints as one line and exits 2 for, and the
checks that find them (argparse `type=` helpers, and checks of files and run directories).

A command checks its numbers where they are parsed (`type=positive_int`, ...: argparse then
prints `faf-sim <command>: error: argument --x: ...` and exits 2) and its files where it opens
them (`require_hdf5`, `require_run_dir`, `read_json`, ... raise `UserError`, which
`faf_sim.cli.main` prints as `faf-sim <command>: error: ...` and returns 2 for), all before it
writes anything. Only `UserError` is caught: a bug of faf-sim still shows its traceback.
Torch-free and cheap to import: h5py, the registry and torch are imported only when needed.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


class UserError(Exception):
    """A mistake in what the user asked for (an argument, a file, a run directory), not a bug
    of faf-sim. The message says what was wrong, with which value, and what to do instead."""


# --------------------------------------------------------------------- argparse type= helpers
# They raise argparse.ArgumentTypeError: argparse names the option and exits 2.


def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None


def _float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def positive_int(text: str) -> int:
    """An integer >= 1 (a count, a size)."""
    value = _int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not >= 1")
    return value


def image_side(text: str) -> int:
    """A model's image side: an integer in 16..512 px (train-flow's and train-policy's
    --image-size)."""
    value = _int(text)
    if not 16 <= value <= 512:
        raise argparse.ArgumentTypeError(f"{value} px is not in 16..512")
    return value


def non_negative_int(text: str) -> int:
    """An integer >= 0 (an index, a number of extra steps)."""
    value = _int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} is not >= 0")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0 (a learning rate)."""
    value = _float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text} is not > 0")
    return value


def non_negative_float(text: str) -> float:
    """A finite number >= 0 (a gain, a noise std; 0 for an ablation)."""
    value = _float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text} is not >= 0")
    return value


def shard(text: str) -> tuple[int, int]:
    """Parse "i/n" into (i, n), with n >= 1 and 0 <= i < n."""
    try:
        index, count = (int(part) for part in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"shard {text!r} is not of the form i/n (e.g. 0/4)"
        ) from None
    if count < 1 or not 0 <= index < count:
        raise argparse.ArgumentTypeError(
            f"shard {text!r} needs n >= 1 and 0 <= i < n (shards 0/{max(count, 1)} .. "
            f"{max(count, 1) - 1}/{max(count, 1)})"
        )
    return index, count


def positive_int_list(text: str) -> tuple[int, ...]:
    """Parse "a,b,c" into (a, b, c), each an integer >= 1 (e.g. snapshot steps)."""
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise argparse.ArgumentTypeError(f"{text!r} names no value; expected e.g. 100,200")
    values = []
    for item in items:
        try:
            values.append(positive_int(item))
        except argparse.ArgumentTypeError as err:
            raise argparse.ArgumentTypeError(f"{text!r}: {err}") from None
    return tuple(values)


def task_list(text: str) -> list[str]:
    """The names of "all" (the benchmark tasks) or of "Name,Name" (registered tasks)."""
    from faf_sim.registry import resolve_task_names, tasks

    try:
        names = resolve_task_names(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    if not names:
        known = ", ".join(tasks()) or "none"
        raise argparse.ArgumentTypeError(
            f"{text!r} names no task (registered: {known}); name tasks as Name,Name"
        )
    return names


def existing_file(text: str) -> Path:
    """A path that is an existing regular file."""
    path = Path(text)
    if not path.exists():
        raise argparse.ArgumentTypeError(f"no such file: {text}")
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{text} is a directory, not a file")
    return path


def existing_dir(text: str) -> Path:
    """A path that is an existing directory."""
    path = Path(text)
    if not path.exists():
        raise argparse.ArgumentTypeError(f"no such directory: {text}")
    if not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a file, not a directory")
    return path


def data_spec(text: str) -> str:
    """A demo directory (checked to exist) or `synthetic:R[:D]` (R px, D demos per task)."""
    if text.startswith("synthetic:"):
        parts = text.split(":")[1:]
        try:
            sizes = [int(part) for part in parts]
        except ValueError:
            sizes = []
        if not 1 <= len(sizes) <= 2 or min(sizes) < 1:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not synthetic:R[:D] with R (image px) and D (demos) >= 1"
            )
        return text
    existing_dir(text)
    return text


# --------------------------------------------------------------------- checks where files open
# They raise UserError, naming the option (when given) and the path.


def _named(option: str | None, path) -> str:
    return f"{option} {path}" if option else str(path)


def require_file(path, option: str | None = None) -> Path:
    """`path` if it is an existing regular file."""
    path = Path(path)
    if not path.exists():
        raise UserError(f"{_named(option, path)}: no such file")
    if not path.is_file():
        raise UserError(f"{_named(option, path)}: is a directory, not a file")
    return path


def require_hdf5(path, option: str | None = None) -> Path:
    """`path` if it is a file that h5py can open (not missing, not another kind, not
    truncated)."""
    import h5py

    path = require_file(path, option)
    if not h5py.is_hdf5(path):
        raise UserError(f"{_named(option, path)}: is not an HDF5 file")
    try:
        with h5py.File(path, "r"):
            pass
    except OSError as err:
        raise UserError(f"{_named(option, path)}: cannot be read as HDF5 ({err})") from None
    return path


def require_demo_file(path, option: str | None = None, need_mask: bool = False) -> Path:
    """`path` if it is an HDF5 file in the layout of `faf-sim collect` (a `data` group of
    demos; `need_mask`: and the `mask` group of its train/valid/test splits)."""
    import h5py

    path = require_hdf5(path, option)
    with h5py.File(path, "r") as f:
        missing = [g for g in ("data", "mask")[: 2 if need_mask else 1] if g not in f]
    if missing:
        raise UserError(
            f"{_named(option, path)}: has no {' or '.join(repr(g) for g in missing)} group, so "
            "it is not a demo file of `faf-sim collect`"
        )
    return path


def require_demo_dir(path, option: str = "--data", need_mask: bool = True) -> list[Path]:
    """The `<Task>.hdf5` files of a demo directory, each checked by `require_demo_file`.
    Refused: no such directory, no .hdf5 files, no demos at all, and shard files
    (`<Task>.shard<i>of<n>.hdf5`), which a reader would take for tasks of their own."""
    import h5py

    directory = Path(path)
    if not directory.is_dir():
        what = "is a file, not a directory" if directory.exists() else "no such directory"
        raise UserError(f"{option} {directory}: {what}")
    files = sorted(directory.glob("*.hdf5"))
    if not files:
        raise UserError(
            f"{option} {directory}: holds no <Task>.hdf5 files; collect demos into it first "
            f"(faf-sim collect --out {directory})"
        )
    shards = [p.name for p in files if ".shard" in p.stem]
    if shards:
        raise UserError(
            f"{option} {directory}: holds shard files ({', '.join(shards[:3])}"
            f"{', ...' if len(shards) > 3 else ''}), which would be read as tasks of their own; "
            f"merge them (faf-sim collect --merge --out {directory}) and move them out"
        )
    demos = 0
    for file in files:
        require_demo_file(file, option, need_mask)
        with h5py.File(file, "r") as f:
            demos += len(f["data"])
    if not demos:
        raise UserError(f"{option} {directory}: its {len(files)} .hdf5 files hold no demos")
    return files


def require_run_dir(path, option: str = "--runs") -> Path:
    """`path` if it is a training run: a directory with a readable config.json and a
    non-empty checkpoint.pt (the names of agents/common/checkpoint.py)."""
    run = Path(path)
    if not run.is_dir():
        what = "is a file, not a run directory" if run.exists() else "no such run directory"
        raise UserError(f"{option} {run}: {what}")
    missing = [name for name in ("config.json", "checkpoint.pt") if not (run / name).is_file()]
    if missing:
        raise UserError(
            f"{option} {run}: has no {' and no '.join(missing)}, so it is not a trained run "
            f"(train one with faf-sim train-flow --out {run})"
        )
    read_json(run / "config.json", option)
    if (run / "checkpoint.pt").stat().st_size == 0:
        raise UserError(f"{option} {run}: its checkpoint.pt is empty")
    return run


def require_checkpoint(run, option: str = "--runs") -> None:
    """UserError unless the checkpoint.pt of the run directory `run` (checked by
    `require_run_dir`) can be read by torch.load: a corrupt, truncated or foreign file is
    refused, naming its path, before any model is built. Imports torch. The tensors are only
    mapped (mmap), not read, so the check costs little beside the load that follows it."""
    import pickle
    import re
    import zipfile

    import torch

    path = Path(run) / "checkpoint.pt"
    again = "train the run again into a new --out directory, or name another run"
    if not zipfile.is_zipfile(path):  # torch.save writes a zip archive; truncation breaks it
        raise UserError(
            f"{option} {run}: its checkpoint.pt is not a torch checkpoint (corrupt, truncated "
            f"or another file: torch.save writes a zip archive); {again}"
        )
    try:
        state = torch.load(path, map_location="cpu", weights_only=False, mmap=True)
    except (pickle.UnpicklingError, RuntimeError, OSError, EOFError) as err:
        # torch's first sentence, on one line, without its C++ source location
        text = re.sub(r"^\[enforce fail at [^\]]*\]\s*\.?\s*", "", str(err).strip())
        reason = text.splitlines()[0].split(". ")[0] if text else type(err).__name__
        raise UserError(
            f"{option} {run}: its checkpoint.pt cannot be read ({reason}); {again}"
        ) from None
    if not isinstance(state, dict) or "ema" not in state:
        raise UserError(
            f"{option} {run}: its checkpoint.pt holds no trained model (no 'ema' weights); {again}"
        )


def read_json(path, option: str | None = None):
    """The parsed JSON of `path`: UserError if it is missing, a directory, or not JSON."""
    path = require_file(path, option)
    try:
        return json.loads(path.read_text())
    except UnicodeDecodeError:
        raise UserError(f"{_named(option, path)}: is not a JSON file (not text)") from None
    except json.JSONDecodeError as err:
        raise UserError(f"{_named(option, path)}: is not valid JSON ({err})") from None


def output_file(path, option: str | None = None) -> Path:
    """`path` if a file may be written there: not a directory, and no file where one of its
    parent directories would go."""
    path = Path(path)
    if path.is_dir():
        raise UserError(f"{_named(option, path)}: is a directory; name a file to write")
    _parents_are_dirs(path, option)
    return path


def output_dir(path, option: str = "--out") -> Path:
    """`path` if it is a directory or can be made one (nothing else is in its place)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UserError(f"{option} {path}: is a file, not a directory; name a directory")
    _parents_are_dirs(path, option)
    return path


def _parents_are_dirs(path: Path, option: str | None) -> None:
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise UserError(f"{_named(option, path)}: {parent} is a file, not a directory")
            return


def check_device(name: str, option: str = "--device") -> None:
    """A torch device that exists here (imports torch: call it from a run function)."""
    import torch

    try:
        device = torch.device(name)
    except RuntimeError:
        raise UserError(f"{option} {name!r} is not a torch device (cpu, cuda, cuda:0)") from None
    if device.type == "cuda":
        if not torch.cuda.is_available():
            raise UserError(f"{option} {name}: CUDA is not available here; use --device cpu")
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise UserError(
                f"{option} {name}: this machine has {torch.cuda.device_count()} CUDA device(s)"
            )
    elif device.type == "mps" and not torch.backends.mps.is_available():
        raise UserError(f"{option} {name}: MPS is not available here; use --device cpu")
