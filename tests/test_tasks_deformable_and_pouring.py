"""StackCup and WaterPlant: their instructions, the pour timer and their experts.

The generic checks (env checker, determinism, randomized starts, state cases) run for every
registered task in tests/test_tasks.py.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import faf_sim  # noqa: F401
from faf_sim.registry import make_expert, register_all

register_all()

TASKS = ["StackCup", "WaterPlant"]
EXPERT_SEEDS = (0, 1, 2)


def make(name: str, **kwargs):
    return gym.make(f"faf_sim/{name}-v0", **kwargs)


@pytest.mark.parametrize("name", TASKS)
def test_reset_is_no_success(name):
    env = make(name).unwrapped
    env.reset(seed=0)
    assert not env._evaluate()["success"], "success at reset"
    env.close()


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


def run_expert(name: str, seed: int) -> tuple[dict, np.ndarray]:
    """The final info of an expert episode and the base yaw at every step [rad]."""
    env = make(name)
    obs, info = env.reset(seed=seed)
    expert = make_expert(env, seed)
    yaws = [obs["qpos"][2]]
    for _ in range(env.spec.max_episode_steps):
        obs, _, terminated, truncated, info = env.step(expert.act(obs))
        yaws.append(obs["qpos"][2])
        if info["success"] or terminated or truncated:
            break
    env.close()
    return info, np.array(yaws)


@pytest.mark.parametrize("seed", EXPERT_SEEDS)
@pytest.mark.parametrize("name", TASKS)
def test_expert_succeeds_and_rotates_the_base(name, seed):
    info, yaws = run_expert(name, seed)
    assert info["success"], info
    assert np.ptp(yaws) > np.deg2rad(5.0), "the base should turn from the object to its goal"
