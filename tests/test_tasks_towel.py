"""TakeTowel: API, determinism, success check, its state cases and its expert."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import faf_sim  # noqa: F401
from faf_sim.registry import make_expert, register_all

register_all()

TASK_ID = "faf_sim/TakeTowel-v0"
EXPERT_SEEDS = (1001, 1002, 1003)


def make(**kwargs):
    return gym.make(TASK_ID, **kwargs)


def test_check_env():
    env = make()
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def rollout_states(seed: int, steps: int = 20) -> np.ndarray:
    env = make()
    env.reset(seed=seed)
    env.action_space.seed(seed)
    states = [env.unwrapped.get_state()]
    for _ in range(steps):
        env.step(env.action_space.sample())
        states.append(env.unwrapped.get_state())
    env.close()
    return np.array(states)


def test_same_seed_same_states():
    assert np.array_equal(rollout_states(7), rollout_states(7))


def test_seeds_randomize_the_initial_state():
    env = make()
    initial = []
    for seed in range(3):
        env.reset(seed=seed)
        initial.append(env.unwrapped.get_state())
    env.close()
    for i in range(3):
        for j in range(i):
            assert not np.allclose(initial[i], initial[j]), (i, j)


def test_towel_starts_draped_and_is_a_flex():
    env = make().unwrapped
    env.reset(seed=3)
    assert env.model.nflex == 1 and env.model.flex_vertnum[0] > 4
    result = env._evaluate()
    assert result["towel_touches_stand"] and not result["success"]
    assert result["towel_clearance_m"] < 0.1 and result["towel_lowest_m"] > 0.1
    env.close()


@pytest.mark.parametrize("seed", [0, 1])
def test_state_cases(seed):
    env = make().unwrapped
    cases = env.state_cases()
    assert any(c.success for c in cases) and sum(not c.success for c in cases) >= 2
    for case in cases:
        env.reset(seed=seed)
        assert not env._evaluate()["success"], "success at reset"
        case.apply(env)
        mujoco.mj_forward(env.model, env.data)
        result = env._evaluate()
        assert result["success"] == case.success, (case.name, result)
    env.close()


def test_instruction():
    _, info = make().reset(seed=0)
    assert info["instruction"] == "Take the towel from the rack"


def run_expert(seed: int) -> dict:
    env = make()
    obs, info = env.reset(seed=seed)
    expert = make_expert(env, seed)
    for _ in range(env.spec.max_episode_steps):
        obs, _, terminated, truncated, info = env.step(expert.act(obs))
        if terminated or truncated:
            break
    env.close()
    return info


@pytest.mark.parametrize("seed", EXPERT_SEEDS)
def test_expert_takes_the_towel(seed):
    info = run_expert(seed)
    assert info["success"], info
    assert not info["towel_touches_stand"] and info["stand_tilt_rad"] < np.deg2rad(10.0)
