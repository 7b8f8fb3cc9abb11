"""The pushing and articulated tasks: their experts succeed, and a reset is no success.

The generic checks (env checker, determinism, randomized starts, state cases, instructions)
run for every registered task in tests/test_tasks.py.
"""

from __future__ import annotations

import gymnasium as gym
import pytest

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
def test_reset_info_has_the_instruction_and_no_success(name):
    env = make(name)
    _, info = env.reset(seed=0)
    assert info["instruction"] == env.unwrapped.instruction() != ""
    assert info["success"] is False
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
