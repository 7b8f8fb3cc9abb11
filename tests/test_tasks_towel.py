"""TakeTowel: the towel is a draped flex at reset; the expert takes it without snagging.

The generic checks (env checker, determinism, state cases, ...) are in tests/test_tasks.py.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from task_helpers import run_expert

import faf_sim  # noqa: F401
from faf_sim.registry import register_all

register_all()

TASK_ID = "faf_sim/TakeTowel-v0"
# one seed in the fast suite, the other two (about 12 s each) with the slow tests
EXPERT_SEEDS = (
    1001,
    pytest.param(1002, marks=pytest.mark.slow),
    pytest.param(1003, marks=pytest.mark.slow),
)


def make(**kwargs):
    return gym.make(TASK_ID, **kwargs)


def test_towel_starts_draped_and_is_a_flex():
    env = make().unwrapped
    env.reset(seed=3)
    assert env.model.nflex == 1 and env.model.flex_vertnum[0] > 4
    result = env._evaluate()
    assert result["towel_touches_stand"] and not result["success"]
    assert result["towel_clearance_m"] < 0.1 and result["towel_lowest_m"] > 0.1
    env.close()


def test_instruction():
    _, info = make().reset(seed=0)
    assert info["instruction"] == "Take the towel from the rack"


@pytest.mark.parametrize("seed", EXPERT_SEEDS)
def test_expert_takes_the_towel(seed):
    info, _ = run_expert("TakeTowel", seed)
    assert info["success"], info
    assert not info["towel_touches_stand"] and info["stand_tilt_rad"] < np.deg2rad(10.0)
