"""The pushing and articulated tasks: API, determinism, success checks and their experts."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import faf_sim  # noqa: F401
from faf_sim.registry import make_expert, register_all

register_all()

TASKS = [
    "CloseLaptop",
    "CloseDrawer",
    "OpenDrawer",
    "CloseBox",
    "PushBinIntoShelf",
    "PushChair",
]
SLOW_TASKS: set[str] = set()
EXPERT_SEEDS = (0, 1, 2)


def make(name: str, **kwargs):
    return gym.make(f"faf_sim/{name}-v0", **kwargs)


@pytest.mark.parametrize("name", TASKS)
def test_check_env(name):
    env = make(name)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def rollout_states(name: str, seed: int, steps: int = 20) -> np.ndarray:
    env = make(name)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    states = [env.unwrapped.get_state()]
    for _ in range(steps):
        env.step(env.action_space.sample())
        states.append(env.unwrapped.get_state())
    env.close()
    return np.array(states)


@pytest.mark.parametrize("name", TASKS)
def test_same_seed_same_states(name):
    assert np.array_equal(rollout_states(name, 7), rollout_states(name, 7))


@pytest.mark.parametrize("name", TASKS)
def test_seeds_randomize_the_initial_state(name):
    env = make(name)
    initial = []
    for seed in range(3):
        env.reset(seed=seed)
        u = env.unwrapped
        initial.append(np.concatenate([u.get_state(), u.model.body_pos.ravel()]))
    env.close()
    for i in range(3):
        for j in range(i):
            assert not np.allclose(initial[i], initial[j])


@pytest.mark.parametrize("name", TASKS)
def test_instruction_in_reset_info(name):
    env = make(name)
    _, info = env.reset(seed=0)
    assert info["instruction"] == env.unwrapped.instruction() != ""
    assert info["success"] is False
    env.close()


@pytest.mark.parametrize("name", TASKS)
def test_state_cases(name):
    env = make(name)
    cases = env.unwrapped.state_cases()
    assert sum(c.success for c in cases) >= 1 and sum(not c.success for c in cases) >= 2
    for case in cases:
        env.reset(seed=0)
        case.apply(env.unwrapped)
        mujoco.mj_forward(env.unwrapped.model, env.unwrapped.data)
        result = env.unwrapped._evaluate()
        assert result["success"] is case.success, (case.name, result)
    env.close()


def run_expert(name: str, seed: int) -> dict:
    env = make(name)
    obs, info = env.reset(seed=seed)
    expert = make_expert(env, seed)
    for _ in range(env.spec.max_episode_steps):
        obs, _, terminated, truncated, info = env.step(expert.act(obs))
        if terminated or truncated:
            break
    env.close()
    return info


def expert_params():
    for name in TASKS:
        marks = [pytest.mark.slow] if name in SLOW_TASKS else []
        yield pytest.param(name, marks=marks, id=name)


@pytest.mark.parametrize("name", expert_params())
def test_expert_succeeds(name):
    for seed in EXPERT_SEEDS:
        info = run_expert(name, seed)
        assert info["success"], (seed, info)
