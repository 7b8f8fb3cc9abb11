"""Where a result came from: the git commit of the code that produced it."""

from __future__ import annotations

import subprocess
from pathlib import Path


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
