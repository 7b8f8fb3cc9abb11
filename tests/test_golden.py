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


@pytest.mark.parametrize("physics", goldens_script.PHYSICS)
def test_goldens_cover_every_task(physics):
    setting = GOLDENS["physics"].get(physics, {"tasks": {}})
    assert setting.get("env_kwargs", {}) == goldens_script.PHYSICS[physics]
    missing = sorted(set(goldens_script.golden_tasks()) - set(setting["tasks"]))
    assert not missing, f"no {physics} goldens for {missing}: run `{UPDATE}` and commit the file"


@pytest.mark.parametrize("physics", goldens_script.PHYSICS)
@pytest.mark.parametrize("name", goldens_script.golden_tasks())
def test_first_expert_steps_match_the_goldens(name, physics):
    golden = GOLDENS["physics"].get(physics, {"tasks": {}})["tasks"].get(name)
    if golden is None:
        pytest.fail(f"{name}: no {physics} goldens; run `{UPDATE}`")
    kwargs = goldens_script.PHYSICS[physics]
    got = goldens_script.expert_steps_digest(name, GOLDENS["seed"], golden["steps"], kwargs)
    assert got == golden, (
        f"{name}: the first {golden['steps']} expert steps of seed {GOLDENS['seed']} ({physics} "
        f"physics, env {kwargs}) differ "
        f"from the goldens made with mujoco {GOLDENS['mujoco']} at {GOLDENS['commit']} (this "
        f"install: mujoco {package_version('mujoco')}, mink {package_version('mink')}, daqp "
        f"{package_version('daqp')}); if the change of physics is intended, run `{UPDATE}`"
    )
