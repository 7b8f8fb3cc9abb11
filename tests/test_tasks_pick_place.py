"""Pick-and-place tasks (BinPicking, BussingTable, PutFruitOnPlate, StackBlock): API,
determinism, randomization, success checks against hand-made states, and the experts."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import faf_sim  # noqa: F401
from faf_sim.registry import make_expert

TASKS = ["BinPicking", "BussingTable", "PutFruitOnPlate", "StackBlock"]
TASKS = [t for t in TASKS if f"faf_sim/{t}-v0" in gym.registry]
EXPERT_SEEDS = (0, 1, 2)


def make(task: str, **kwargs):
    return gym.make(f"faf_sim/{task}-v0", **kwargs)


@pytest.mark.parametrize("task", TASKS)
def test_check_env(task):
    env = make(task)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def random_rollout(task: str, seed: int, steps: int = 20) -> np.ndarray:
    env = make(task)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    states = [env.unwrapped.get_state()]
    for _ in range(steps):
        env.step(env.action_space.sample())
        states.append(env.unwrapped.get_state())
    env.close()
    return np.array(states)


@pytest.mark.parametrize("task", TASKS)
def test_same_seed_same_states_bit_for_bit(task):
    assert np.array_equal(random_rollout(task, 7), random_rollout(task, 7))


@pytest.mark.parametrize("task", TASKS)
def test_different_seeds_give_different_initial_states(task):
    env = make(task)
    initial = []
    for seed in range(3):
        env.reset(seed=seed)
        u = env.unwrapped
        initial.append(np.concatenate([u.get_state(), u.model.body_pos.ravel()]))
    env.close()
    for i in range(3):
        for j in range(i):
            assert not np.allclose(initial[i], initial[j])


@pytest.mark.parametrize("task", TASKS)
def test_instruction_names_the_target(task):
    env = make(task)
    _, info = env.reset(seed=0)
    assert info["instruction"] == env.unwrapped.instruction() and info["instruction"]
    env.close()


@pytest.mark.parametrize("task", TASKS)
def test_state_cases(task):
    env = make(task)
    env.reset(seed=0)
    cases = env.unwrapped.state_cases()
    assert sum(c.success for c in cases) >= 1 and sum(not c.success for c in cases) >= 2
    for case in cases:
        env.reset(seed=0)
        u = env.unwrapped
        assert not u._evaluate()["success"], "the reset state must not already succeed"
        case.apply(u)
        mujoco.mj_forward(u.model, u.data)
        result = u._evaluate()
        assert result["success"] == case.success, (case.name, result)
    env.close()


@pytest.mark.parametrize("task", TASKS)
def test_expert_succeeds(task):
    env = make(task)
    limit = env.spec.max_episode_steps
    for seed in EXPERT_SEEDS:
        obs, info = env.reset(seed=seed)
        expert = make_expert(env, seed)
        for _ in range(limit):
            obs, _, terminated, truncated, info = env.step(expert.act(obs))
            if terminated or truncated:
                break
        assert info["success"], (task, seed, info)
    env.close()
