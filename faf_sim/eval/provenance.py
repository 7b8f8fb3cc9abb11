"""Where a result came from: the git commit and the versions of the software that made it.

Torch-free and cheap: versions are read from the installed packages' metadata
(`importlib.metadata`), so nothing here imports mujoco, mink or torch.
"""

from __future__ import annotations

import platform
import subprocess
import warnings
from importlib import metadata
from pathlib import Path

# The distributions whose versions change numbers: the physics (mujoco), the whole-body IK
# (mink and its QP solver daqp, through qpsolvers), numpy, and on the learning side torch.
PACKAGES = ("mujoco", "mink", "daqp", "qpsolvers", "numpy", "torch")
# Data made with two MuJoCo versions is not one dataset: the same seed can give another
# trajectory (issue 22: 4.1.0's TakeTowel expert succeeds on seeds that fail under 4.0.1).
PHYSICS = "mujoco"
_SHOWN = 3  # sources named per version in a mixing message


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(
            ["git", *args],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            timeout=5,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def git_commit(mark_dirty: bool = False) -> str | None:
    """HEAD of the checkout faf_sim runs from, None outside a git checkout. With `mark_dirty`,
    '-dirty' is appended when tracked files have uncommitted changes."""
    head = _git("rev-parse", "HEAD")
    if not head:
        return None
    if mark_dirty and _git("status", "--porcelain", "--untracked-files=no"):
        return head + "-dirty"
    return head


def package_version(name: str) -> str | None:
    """The installed version of distribution `name`; None where it is not installed."""
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def software_versions(commit: bool = True) -> dict:
    """`{"faf_sim", "mujoco", "mink", "daqp", "qpsolvers", "numpy", ["torch"], "python",
    ["commit"]}`: what made a dataset, run or report. torch only where it is installed (a
    torch-free install records none); `commit` adds git_commit(mark_dirty=True)."""
    import faf_sim

    out = {"faf_sim": faf_sim.__version__}
    for name in PACKAGES:
        version = package_version(name)
        if version is not None or name != "torch":
            out[name] = version
    out["python"] = platform.python_version()
    if commit:
        out["commit"] = git_commit(mark_dirty=True)
    return out


def mujoco_version(versions: dict | None) -> str | None:
    """The MuJoCo version in a `software_versions()` record; None for a record from before
    records had one (or none at all)."""
    return (versions or {}).get(PHYSICS)


def _named(labels: list[str]) -> str:
    shown = ", ".join(labels[:_SHOWN])
    return shown + (f" and {len(labels) - _SHOWN} more" if len(labels) > _SHOWN else "")


def check_one_mujoco(sources: dict[str, str | None], action: str) -> str | None:
    """The one MuJoCo version of `sources` (`{label: version or None = unknown}`), None if
    no source knows its version. Raises ValueError naming both versions when two sources were
    made with different MuJoCo versions; warns when some sources record no version. `action`
    says what would mix them, e.g. "train on" or "score together"."""
    by_version: dict[str, list[str]] = {}
    unknown = []
    for label, version in sources.items():
        if version is None:
            unknown.append(label)
        else:
            by_version.setdefault(version, []).append(label)
    if len(by_version) > 1:
        parts = "; ".join(f"mujoco {v}: {_named(labels)}" for v, labels in by_version.items())
        raise ValueError(
            f"refusing to {action} data made with different MuJoCo versions ({parts}). The "
            "physics differs between versions: the same seed can give another trajectory. "
            "Re-collect (or re-train) everything with one version: pip install -e '.[dev]' "
            "-c constraints.txt installs the one the committed results were made with"
        )
    known = next(iter(by_version), None)
    if unknown:
        warnings.warn(
            f"MuJoCo version unknown for {_named(unknown)} (made before faf-sim recorded "
            "versions); cannot check that it matches "
            + (f"mujoco {known} of {_named(by_version[known])}" if known else "the others"),
            UserWarning,
            stacklevel=2,
        )
    return known
