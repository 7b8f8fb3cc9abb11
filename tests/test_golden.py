"""Golden trajectories: each task's first expert steps of a fixed seed hash to the committed
value in tests/golden/expert_steps.json, so that any change of physics (another MuJoCo, mink or
daqp, a change of the scene or the controller) fails here by the task's name."""

from __future__ import annotations

import json

import pytest
from run_helpers import load_script

from faf_sim.eval.provenance import package_version

goldens_script = load_script("update_goldens")
GOLDENS = json.loads(goldens_script.GOLDEN_PATH.read_text())
UPDATE = "python scripts/update_goldens.py"


def test_goldens_cover_every_task():
    missing = sorted(set(goldens_script.golden_tasks()) - set(GOLDENS["tasks"]))
    assert not missing, f"no goldens for {missing}: run `{UPDATE}` and commit the file"


@pytest.mark.parametrize("name", goldens_script.golden_tasks())
def test_first_expert_steps_match_the_goldens(name):
    golden = GOLDENS["tasks"].get(name)
    if golden is None:
        pytest.fail(f"{name}: no goldens; run `{UPDATE}`")
    got = goldens_script.expert_steps_digest(name, GOLDENS["seed"], golden["steps"])
    assert got == golden, (
        f"{name}: the first {golden['steps']} expert steps of seed {GOLDENS['seed']} differ "
        f"from the goldens made with mujoco {GOLDENS['mujoco']} at {GOLDENS['commit']} (this "
        f"install: mujoco {package_version('mujoco')}, mink {package_version('mink')}, daqp "
        f"{package_version('daqp')}); if the change of physics is intended, run `{UPDATE}`"
    )
