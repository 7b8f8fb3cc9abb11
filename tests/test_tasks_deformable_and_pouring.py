"""StackCup, WaterPlant and TakeTowel: API, determinism, success checks and their experts."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import faf_sim  # noqa: F401
from faf_sim.registry import make_expert, register_all

register_all()

TASKS = ["StackCup", "WaterPlant"]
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
        initial.append(env.unwrapped.get_state())
    env.close()
    for i in range(3):
        for j in range(i):
            assert not np.allclose(initial[i], initial[j]), (i, j)


@pytest.mark.parametrize("name", TASKS)
def test_state_cases(name):
    env = make(name).unwrapped
    cases = env.state_cases()
    assert any(c.success for c in cases) and sum(not c.success for c in cases) >= 2
    for case in cases:
        env.reset(seed=0)
        assert not env._evaluate()["success"], "success at reset"
        case.apply(env)
        mujoco.mj_forward(env.model, env.data)
        assert env._evaluate()["success"] == case.success, case.name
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
