"""The carried object's lift (`info["carried_lift_m"]`, EpisodeResult.carried_lift_m): how far a
task's carried object rose above where reset left it, from its physical state."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import pytest

import faf_sim  # noqa: F401
from faf_sim.eval.rollout import run_episode
from faf_sim.eval.success_stats import LIFTED_M
from faf_sim.registry import env_id

CARRYING = ("BinPicking", "PutFruitOnPlate", "BussingTable", "StackCup", "StackBlock")


@pytest.mark.parametrize("task", CARRYING)
def test_lift_is_zero_at_reset_and_follows_the_carried_body(task):
    env = gym.make(env_id(task), obs_mode="state")
    _, info = env.reset(seed=0)
    assert info["carried_lift_m"] == 0.0
    u = env.unwrapped
    body = u.carried_body()
    free = next(j for j in range(u.model.njnt) if u.model.jnt_bodyid[j] == body)
    u.data.qpos[u.model.jnt_qposadr[free] + 2] += 0.1  # the free joint's z
    mujoco.mj_forward(u.model, u.data)
    assert u._progress()["carried_lift_m"] == pytest.approx(0.1, abs=1e-6)
    env.close()


def test_tasks_that_carry_nothing_report_no_lift():
    env = gym.make(env_id("PushChair"), obs_mode="state")
    _, info = env.reset(seed=0)
    assert "carried_lift_m" not in info
    assert run_episode(env, "PushChair", 0, "random").carried_lift_m is None
    env.close()


def test_the_expert_lifts_what_random_actions_do_not():
    env = gym.make(env_id("StackBlock"), obs_mode="state")
    expert = run_episode(env, "StackBlock", 0, "expert")
    random = run_episode(env, "StackBlock", 0, "random")
    assert expert.success and expert.carried_lift_m >= LIFTED_M
    assert random.carried_lift_m < LIFTED_M
    env.close()
