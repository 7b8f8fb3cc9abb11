"""An episode's end state (`EpisodeResult.end_state`, `env.success_terms()`): the success
check's terms after the last step, from physical state, so that a failed episode's report says
where it stopped short (a cup released beside the other, not on its axis)."""

from __future__ import annotations

import json

import gymnasium as gym

import faf_sim  # noqa: F401
from faf_sim.eval.rollout import run_episode
from faf_sim.registry import env_id
from faf_sim.tasks.stack_cup import NEST_AXIS_TOLERANCE_M


def test_success_terms_are_plain_values_and_reading_them_changes_nothing():
    env = gym.make(env_id("StackCup"), obs_mode="state")
    _, info = env.reset(seed=0)
    u = env.unwrapped
    state = u.get_state()
    terms = u.success_terms()
    assert terms["success"] is False
    assert terms["axis_offset_m"] == info["axis_offset_m"] > NEST_AXIS_TOLERANCE_M
    assert all(type(v) in (bool, float) for v in terms.values())
    assert "instruction" not in terms
    assert (u.get_state() == state).all()
    json.dumps(terms)  # goes into the eval JSON as it is
    env.close()


def test_the_end_state_tells_a_nested_cup_from_a_cup_left_where_it_stood():
    env = gym.make(env_id("StackCup"), obs_mode="state")
    expert = run_episode(env, "StackCup", 0, "expert")
    random = run_episode(env, "StackCup", 0, "random")
    assert expert.success and expert.end_state["success"]
    assert expert.end_state["axis_offset_m"] < NEST_AXIS_TOLERANCE_M
    assert not random.success and not random.end_state["success"]
    assert random.end_state["axis_offset_m"] > NEST_AXIS_TOLERANCE_M
    assert expert.to_dict()["end_state"] == expert.end_state
    env.close()
