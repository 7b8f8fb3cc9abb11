"""StackCup and WaterPlant instructions and pour timer; the base turns in the tasks that say so.

The generic checks (env checker, determinism, randomized starts, state cases, expert success)
run for every registered task in tests/test_tasks.py.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from task_helpers import run_expert

import faf_sim  # noqa: F401
from faf_sim.registry import register_all

register_all()

TASKS = ["StackCup", "WaterPlant"]
EXPERT_SEEDS = (0, 1, 2)


def make(name: str, **kwargs):
    return gym.make(f"faf_sim/{name}-v0", **kwargs)


def test_instructions():
    assert make("StackCup").unwrapped.instruction() == "Stack cup"
    assert make("WaterPlant").unwrapped.instruction() == "Pour water onto the plant"
    _, info = make("WaterPlant").reset(seed=0)
    assert info["instruction"] == "Pour water onto the plant"


def test_pour_timer_is_physical_history_cleared_at_reset():
    env = make("WaterPlant").unwrapped
    env.reset(seed=0)
    pour = next(c for c in env.state_cases() if c.success)
    pour.apply(env)
    assert env._evaluate()["pour_time_s"] >= 1.5
    assert env._evaluate()["success"], "evaluating twice must not change the timer"
    env.reset(seed=0)
    assert env._evaluate()["pour_time_s"] == 0.0
    env.close()


# Tasks whose paper description says "rotate the mobile base" (to a bin, a plate, the plant, the
# other cup or the tower): the expert turns the base, not only slides it.
ROTATING_TASKS = ["BinPicking", "BussingTable", "PutFruitOnPlate", "StackBlock", *TASKS]


@pytest.mark.parametrize("name", ROTATING_TASKS)
def test_expert_rotates_the_base(name):
    info, qpos = run_expert(name, seed=0)
    assert info["success"], info
    assert np.ptp(qpos[:, 2]) > np.deg2rad(8.0), "the base should turn from the object to its goal"
