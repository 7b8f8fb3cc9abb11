"""Recovery demos (faf_sim/data/recovery.py): the branch rule, the expert that takes over, the
file they make, and training on them beside the demos (`train-policy --extra-data`)."""

from __future__ import annotations

from dataclasses import replace

import h5py
import numpy as np
import pytest

from faf_sim.agents.flow.synthetic_data import write_task_file
from faf_sim.agents.policy.actions import EpisodeFrame, robot_state
from faf_sim.agents.policy.config import preset
from faf_sim.agents.policy.dataset import load_policy_demos
from faf_sim.agents.policy.training import train_policy
from faf_sim.data import recovery as R
from faf_sim.eval.rollout import PolicyRequest
from faf_sim.tracking.episode import RecordConfig

R_PX = 32


def tiny(steps: int = 1):
    cfg = preset("tiny", "flow")
    return replace(cfg, train=replace(cfg.train, steps=steps, batch_size=4))


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("demos")
    write_task_file(out / "StackCup.hdf5", "StackCup", 3, R_PX, policy_obs=True)
    return out


def test_branch_is_the_close_on_even_seeds_and_a_step_before_it_on_odd_ones():
    assert [R.branch_step(s, 40) for s in (0, 2, 4)] == [40, 40, 40]
    odd = [R.branch_step(s, 40) for s in range(1, 60, 2)]
    assert all(0 <= b < 40 for b in odd) and len(set(odd)) > 5
    assert odd == [R.branch_step(s, 40) for s in range(1, 60, 2)]  # drawn from the seed
    assert R.branch_step(3, 0) == 0


def copy_as_recovery(src, dst, flow_px, episode_qpos) -> None:
    """dst: src's demos, each with a cond/ group holding `flow_px` and `episode_qpos`."""
    with h5py.File(src, "r") as f, h5py.File(dst, "w") as g:
        f.copy("data", g)
        for name in g["data"]:
            demo = g["data"][name]
            demo["cond/flow"] = flow_px
            demo["cond/point_is_ee"] = np.zeros(flow_px.shape[1], dtype=bool)
            demo["cond/goal_rgb"] = np.zeros_like(demo["goal_rgb"][()])
            demo["cond/episode_qpos"] = episode_qpos


def test_recovery_demos_train_with_their_episodes_conditioning_and_frame(demo_dir, tmp_path):
    """An --extra-data demo with a cond/ group: its samples take cond's flow, G and the episode
    frame of cond's reset qpos, not the demo's own frame 0; the plain demos are as before."""
    cfg = replace(tiny(), tasks=("StackCup",))
    plain = load_policy_demos(demo_dir, cfg)
    (tmp_path / "rec").mkdir()
    with h5py.File(demo_dir / "StackCup.hdf5", "r") as f:
        g = f["data/demo_0"]
        H, N = plain.flow.shape[1:3]
        qpos0 = g["obs/qpos"][0].copy()
    flow_px = np.full((H, N, 2), R_PX / 4, dtype=np.float32)
    shifted = qpos0.copy()
    shifted[:2] += [0.3, -0.2]  # the episode's base at reset elsewhere: another frame
    copy_as_recovery(demo_dir / "StackCup.hdf5", tmp_path / "rec/StackCup.hdf5", flow_px, shifted)
    both = load_policy_demos(demo_dir, cfg, extra_dirs=[tmp_path / "rec"])
    n = len(plain)
    assert len(both) == 2 * n and np.array_equal(both.flow[:n], plain.flow)
    assert np.allclose(both.flow[n:], -0.5)  # R/4 px normalized: 2 (R/4) / R - 1
    assert not both.point_is_ee[n:].any() and not both.goal[n:].any()
    with h5py.File(demo_dir / "StackCup.hdf5", "r") as f:
        g = f["data/demo_0"]
        expected = robot_state(
            EpisodeFrame.from_qpos(shifted), g["obs/qpos"][()], g["obs/ee_pose"][()],
            g["obs/gripper"][()],
        )  # fmt: skip
    start = int(both.frame_start[n])
    assert np.allclose(both.state[start : start + len(expected)], expected, atol=1e-6)
    assert not np.allclose(both.state[start], plain.state[0], atol=1e-3)
    # train-policy's record names the extra directory; the run trains
    summary = train_policy(
        cfg, demo_dir, tmp_path / "run", progress=False, extra_dirs=[tmp_path / "rec"]
    )
    assert summary["step"] == 1
    import json

    record = json.loads((tmp_path / "run/train_data.json").read_text())
    assert record["extra_data_dirs"] == [str((tmp_path / "rec").resolve())]
    assert record["samples"] == 2 * n and record["steps"] == 2 * plain.num_samples


def test_the_clear_rise_leaves_a_task_without_a_carried_object_to_its_expert():
    import gymnasium as gym

    import faf_sim  # noqa: F401
    from faf_sim.registry import env_id, make_expert

    env = gym.make(env_id("ReachTarget")).unwrapped
    env.reset(seed=5)
    state = env.get_state()
    wrapped = R.ClearThenExpert(env, 5)
    assert wrapped.rise is None
    first = [wrapped.act() for _ in range(3)]
    env.set_state(state)
    expert = make_expert(env, 5)
    assert np.array_equal(first[0], expert.act())
    env.close()


def test_the_clear_rise_lifts_a_hand_low_beside_the_object_before_the_expert():
    """StackBlock with the hand put beside the block at its height: the takeover first raises
    the hand straight up (xy held) to CLEAR_HEIGHT_M above the block, then plays the expert."""
    import gymnasium as gym

    import faf_sim  # noqa: F401
    from faf_sim.registry import env_id

    env = gym.make(env_id("StackBlock")).unwrapped
    env.reset(seed=0)
    block = env.data.xipos[env.carried_body()].copy()
    takeover = R.ClearThenExpert(env, 0)
    pose = env.ee_pose()
    if np.hypot(*(pose[:2] - block[:2])) < R.CLEAR_RADIUS_M:
        assert takeover.rise is not None
    else:  # at reset the hand is over the table edge, away from the block: no rise
        assert takeover.rise is None
    # a hand low beside the block: fake it by moving the block under the hand
    env.data.xipos[env.carried_body()] = [pose[0] + 0.05, pose[1], pose[2]]
    takeover = R.ClearThenExpert(env, 0)
    assert takeover.rise is not None and takeover.expert is None
    action = takeover.act()
    assert np.allclose(action[:2], pose[:2], atol=1e-6) and action[2] >= pose[2]
    while not takeover.rise.done:
        action = takeover.act()
    assert np.isclose(action[2], pose[2] + R.CLEAR_HEIGHT_M, atol=1e-6)
    takeover.act()
    assert takeover.expert is not None  # the task's expert, made once the rise is done
    env.close()


def test_collect_recovery_branches_records_the_experts_finish_and_resumes(demo_dir, tmp_path):
    """A tiny run's recovery episodes on ReachTarget: each demo starts where the policy left
    the robot after its branch step (its first close command or max_prefix on even seeds, a
    step before it on odd ones), ends in the task's success, and keeps the reset's reference
    flow, G and qpos; a second call finds every seed tried and adds nothing."""
    import gymnasium as gym

    import faf_sim  # noqa: F401
    from faf_sim.registry import env_id

    run = tmp_path / "run"
    train_policy(tiny(), demo_dir, run, progress=False)
    request = PolicyRequest("oracle", str(run), threads=1)
    config = R.RecoveryConfig(RecordConfig(image_size=R_PX), max_prefix=4)
    out = tmp_path / "rec"
    summary = R.collect_recovery(request, ["ReachTarget"], [3, 4], out, 1, config, progress=False)
    assert summary["ReachTarget"]["demos"] == 2, summary
    from faf_sim.eval.rollout import load_policy

    source = load_policy(request)
    env = gym.make(env_id("ReachTarget"), **source.env_kwargs())  # the policy's
    with h5py.File(out / "ReachTarget.hdf5", "r") as f:
        for name in ("demo_0", "demo_1"):
            g = f["data"][name]
            seed = int(g.attrs["seed"])
            branch = int(g["cond/branch_step"][()])
            close = R._play_policy(env, source, seed, None, 4)[0]  # its close, or 4
            assert branch == R.branch_step(seed, close) and (seed % 2 or branch == close)
            _, info = env.reset(seed=seed, options={"goal": True})
            assert np.array_equal(g["cond/flow"][()], info["goal_flow"])
            assert np.array_equal(g["cond/goal_rgb"][()], info["goal_rgb"])
            reset_qpos = env.unwrapped.robot.qpos(env.unwrapped.data)
            assert np.array_equal(g["cond/episode_qpos"][()], reset_qpos)
            assert (branch == 0) == np.allclose(g["obs/qpos"][0], reset_qpos, atol=1e-9)
            assert int(g.attrs["success_step"]) == int(g.attrs["num_samples"]) > 0
        assert "recovery" in f["data"].attrs["env_args"]
    env.close()
    again = R.collect_recovery(request, ["ReachTarget"], [3, 4], out, 1, config, progress=False)
    assert again["ReachTarget"] == {"demos": 2, "failures": {}}
