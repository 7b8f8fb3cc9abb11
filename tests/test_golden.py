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


def test_qpos_check_tells_rounding_from_a_change_of_physics():
    # two CPUs' trajectories differ by ~1e-15 at the check step (scripts/update_goldens.py)
    q = [0.1, -2.5, 3.0]
    assert goldens_script.qpos_mismatch([0.1 + 1e-15, -2.5, 3.0 - 4e-15], q) is None
    assert "qpos[1]" in goldens_script.qpos_mismatch([0.1, -2.5 + 1e-6, 3.0], q)
    assert "values" in goldens_script.qpos_mismatch(q[:2], q)


def _golden(name: str, physics: str) -> dict:
    golden = GOLDENS["physics"].get(physics, {"tasks": {}})["tasks"].get(name)
    if golden is None:
        pytest.fail(f"{name}: no {physics} goldens; run `{UPDATE}`")
    return golden


def _differ(name: str, physics: str, what: str) -> str:
    return (
        f"{name}: {what} of seed {GOLDENS['seed']} ({physics} physics, env "
        f"{goldens_script.PHYSICS[physics]}) differ from the goldens made with mujoco "
        f"{GOLDENS['mujoco']} at {GOLDENS['commit']} (this install: mujoco "
        f"{package_version('mujoco')}, mink {package_version('mink')}, daqp "
        f"{package_version('daqp')}); if the change of physics is intended, run `{UPDATE}`"
    )


@pytest.fixture(scope="module")
def digests():
    """Each (task, physics)'s expert steps, run once for both checks."""
    cache = {}

    def get(name, physics):
        if (name, physics) not in cache:
            golden = _golden(name, physics)
            cache[name, physics] = goldens_script.expert_steps_digest(
                name, GOLDENS["seed"], golden["steps"], goldens_script.PHYSICS[physics]
            )
        return cache[name, physics]

    return get


@pytest.mark.parametrize("physics", goldens_script.PHYSICS)
@pytest.mark.parametrize("name", goldens_script.golden_tasks())
def test_first_expert_steps_match_the_goldens(name, physics, digests):
    """On any machine: the same number of steps, and qpos at the check step to QPOS_ATOL."""
    golden = _golden(name, physics)
    got = digests(name, physics)
    assert got["steps"] == golden["steps"], _differ(name, physics, "the expert's steps")
    why = goldens_script.qpos_mismatch(got["qpos"], golden["qpos"])
    step = goldens_script.CHECK_STEP
    assert why is None, _differ(name, physics, f"qpos after {step} steps ({why})")


@pytest.mark.parametrize("physics", goldens_script.PHYSICS)
@pytest.mark.parametrize("name", goldens_script.golden_tasks())
def test_expert_steps_are_bit_for_bit_on_this_cpu(name, physics, digests):
    """On a kind of CPU the goldens have a digest of: every step's qpos, bit for bit."""
    known = _golden(name, physics)["sha256"]
    cpu = goldens_script.cpu_kind()
    if cpu not in known:
        pytest.skip(
            f"no bit-for-bit goldens for this CPU ({cpu}; they have {', '.join(known)}): "
            f"`{UPDATE} --add-cpu` adds them"
        )
    got = digests(name, physics)
    # one digest per machine of this kind seen so far (two machines of one model can differ)
    assert got["sha256"] in goldens_script.accepted_digests(known, cpu), _differ(
        name, physics, f"the first {got['steps']} expert steps, bit for bit on {cpu},"
    )


def test_a_cpu_kind_may_hold_one_digest_per_machine():
    digests = {"x86_64 A": "aa", "x86_64 B": ["bb", "cc"]}
    assert goldens_script.accepted_digests(digests, "x86_64 A") == ["aa"]
    assert goldens_script.accepted_digests(digests, "x86_64 B") == ["bb", "cc"]
    assert goldens_script.accepted_digests(digests, "x86_64 C") == []
