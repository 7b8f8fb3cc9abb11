"""The privileged pick diagnostic (agents/policy/privileged.py): the carried object's position,
replayed from a demo's recorded physics states in training and read from the env in the
closed loop, appended to the policy state of a run trained with `--privileged-object`."""

from __future__ import annotations

import json
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

import faf_sim  # noqa: F401
from faf_sim.agents.policy import actions as A
from faf_sim.agents.policy.config import from_dict, load_config, preset
from faf_sim.agents.policy.dataset import DataError, load_policy_demos
from faf_sim.agents.policy.privileged import (
    PRIVILEGED_DIM,
    DemoObjectReader,
    DemoReplayError,
    env_object_state,
    object_state,
)
from faf_sim.agents.policy.training import train_policy
from faf_sim.registry import env_id

ENV = {"gaze": True, "ik_feedback": "split"}  # collect's defaults


def expert_states(task: str, seed: int, steps: int):
    """(states (steps + 1, nstate), carried body positions (steps + 1, 3)) of the expert's
    first `steps` steps from reset(seed), as a collection records them."""
    env = gym.make(env_id(task), obs_mode="state", **ENV)
    obs, _ = env.reset(seed=seed)
    u = env.unwrapped
    expert = u.make_expert(np.random.default_rng(seed))
    body = u.carried_body()
    states, positions = [u.get_state()], [u.data.xipos[body].copy()]
    for _ in range(steps):
        obs, *_ = env.step(expert.act(obs))
        states.append(u.get_state())
        positions.append(u.data.xipos[body].copy())
    env.close()
    return np.stack(states), np.stack(positions)


def test_object_state_is_the_position_in_the_episode_frame_and_a_flag():
    frame = A.EpisodeFrame(0.4, -0.2, 0.7)
    world = np.array([[1.0, 0.5, 0.8], [0.1, 0.2, 0.3]])
    state = object_state(frame, world)
    assert state.shape == (2, PRIVILEGED_DIM) and np.all(state[:, 3] == 1.0)
    assert np.allclose(frame.position_out(state[:, :3]), world)
    assert not np.allclose(state[:, :3], world)  # the frame is applied
    assert np.array_equal(object_state(frame, None), np.zeros(PRIVILEGED_DIM))


def test_a_demos_states_replay_to_the_carried_objects_positions():
    states, positions = expert_states("StackBlock", 3, 40)
    reader = DemoObjectReader("StackBlock", ENV)
    assert np.allclose(reader.positions(3, states), positions, atol=1e-9)
    with pytest.raises(DemoReplayError, match="seed 4"):  # another seed, another scene
        reader.positions(4, states)
    reader.close()
    other = DemoObjectReader("CloseDrawer", ENV)
    assert other.positions(3, states) is None  # carries nothing
    other.close()


def test_the_closed_loop_reads_the_same_position_from_the_env():
    env = gym.make(env_id("StackBlock"), obs_mode="state", **ENV)
    obs, _ = env.reset(seed=3)
    frame = A.EpisodeFrame.from_qpos(obs["qpos"])
    u = env.unwrapped
    state = env_object_state(env, frame)
    assert np.allclose(frame.position_out(state[:3]), u.data.xipos[u.carried_body()])
    env.close()
    env = gym.make(env_id("CloseDrawer"), obs_mode="state", **ENV)
    obs, _ = env.reset(seed=3)
    assert np.array_equal(env_object_state(env, frame), np.zeros(PRIVILEGED_DIM))
    env.close()


@pytest.fixture(scope="module")
def stack_block_demo(tmp_path_factory):
    from faf_sim.cli import main

    out = tmp_path_factory.mktemp("privileged_data")
    assert main(["collect", "--tasks", "StackBlock", "--episodes", "1", "--seed-start", "3",
                 "--out", str(out), "--image-size", "32", "--quiet"]) == 0  # fmt: skip
    return out


def test_privileged_runs_train_on_the_replayed_positions_and_keep_the_option(
    stack_block_demo, tmp_path
):
    cfg = preset("tiny", "flow")
    cfg = replace(cfg, train=replace(cfg.train, steps=2, batch_size=4))
    plain = load_policy_demos(stack_block_demo, cfg)
    privileged = replace(cfg, privileged_object=True)
    demos = load_policy_demos(stack_block_demo, privileged)
    assert plain.state.shape[1] == A.STATE_DIM == cfg.state_dim
    assert demos.state.shape[1] == A.STATE_DIM + PRIVILEGED_DIM == privileged.state_dim
    assert np.array_equal(demos.state[:, : A.STATE_DIM], plain.state)
    extra = demos.state[:, A.STATE_DIM :]
    assert np.all(extra[:, 3] == 1.0)
    lift = extra[:, 2] - extra[0, 2]
    assert lift.max() > 0.05  # the expert's demo lifts the block, and the state shows it

    train_policy(privileged, stack_block_demo, tmp_path / "run", progress=False)
    assert load_config(tmp_path / "run" / "config.json").privileged_object
    values = json.loads((tmp_path / "run" / "config.json").read_text())
    del values["privileged_object"]  # a run from before the option: no privileged state
    assert not from_dict(values).privileged_object


def test_the_actor_of_a_privileged_run_appends_the_envs_reading(stack_block_demo, tmp_path):
    import torch

    from faf_sim.agents.policy.actor import LearnedPolicy

    cfg = preset("tiny", "flow")
    cfg = replace(cfg, privileged_object=True, train=replace(cfg.train, steps=1, batch_size=4))
    train_policy(cfg, stack_block_demo, tmp_path / "run", progress=False)
    with pytest.warns(UserWarning, match="a diagnostic, not a method"):
        policy = LearnedPolicy("oracle", tmp_path / "run")
    env = gym.make(env_id("StackBlock"), **policy.env_kwargs())
    obs, info = env.reset(seed=5, options=policy.reset_options())
    actor = policy.episode(env, 5, obs, info)
    state = actor.observation_batch(obs)["state"]
    assert state.shape == (1, A.STATE_DIM + PRIVILEGED_DIM)
    expected = env_object_state(env, actor.frame)
    assert torch.allclose(state[0, A.STATE_DIM :], torch.from_numpy(expected).float())
    assert actor.act(obs).shape == (8,)
    env.close()


def test_a_demo_that_does_not_replay_is_refused(stack_block_demo, tmp_path):
    import shutil

    import h5py

    data = tmp_path / "data"
    shutil.copytree(stack_block_demo, data)
    with h5py.File(data / "StackBlock.hdf5", "r+") as f:
        f["data/demo_0"].attrs["seed"] = 99  # not the scene its states start in
    cfg = replace(preset("tiny", "flow"), privileged_object=True)
    with pytest.raises(DataError, match="seed 99"):
        load_policy_demos(data, cfg)
