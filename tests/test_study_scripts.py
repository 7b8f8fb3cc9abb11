"""The study scripts (scripts/*.sh) run for hours, so a syntax slip shows only at the stage it
breaks, often after a training. These checks are static: bash parses every script, and every
script the README names exists."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted((ROOT / "scripts").glob("*.sh"))


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_every_study_script_parses(script):
    result = subprocess.run(["bash", "-n", str(script)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_every_script_the_readme_names_exists():
    named = set(re.findall(r"scripts/[\w.-]+\.(?:sh|py)", (ROOT / "README.md").read_text()))
    assert named, "the README names no scripts"
    missing = sorted(n for n in named if not (ROOT / n).is_file())
    assert not missing, f"README names scripts that are not there: {missing}"
