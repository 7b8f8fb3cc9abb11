"""Whole-body IK through the env: accuracy, joint limits, base motion for far targets."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from faf_sim.control.ik import build_ik_model, quat_angle
from faf_sim.envs.base_env import FafEnv
from faf_sim.robot import constants as C


def reachable_targets(n: int, seed: int) -> list[np.ndarray]:
    """Grasp-site poses of random arm configurations (base at the origin) in front of the robot."""
    model = build_ik_model()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(seed)
    site = model.site(C.GRASP_SITE).id
    targets = []
    while len(targets) < n:
        q = np.array(
            [
                0.0,
                0.0,
                0.0,
                rng.uniform(0.05, 0.6),  # arm lift
                rng.uniform(-2.2, -0.4),  # arm flex
                rng.uniform(-1.0, 1.0),  # arm roll
                rng.uniform(-1.5, 0.8),  # wrist flex
                rng.uniform(-1.5, 1.5),  # wrist roll
            ]
        )
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        pos = data.site_xpos[site].copy()
        if pos[0] < 0.35 or not 0.15 < pos[2] < 1.0 or abs(pos[1]) > 0.45:
            continue
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, data.site_xmat[site])
        targets.append(np.concatenate([pos, quat]))
    return targets


@pytest.fixture(scope="module")
def env():
    # The bare robot on an empty floor: no table for the arm to run into.
    env = FafEnv()
    yield env
    env.close()


def test_random_reachable_targets_are_reached(env):
    failures = []
    for i, target in enumerate(reachable_targets(50, seed=7)):
        env.reset(seed=i)
        in_range = True
        for _ in range(30):
            _, _, _, _, info = env.step(np.concatenate([target, [0.0]]).astype(np.float32))
            q = env.robot.qpos(env.data)
            for j, name in enumerate(C.JOINTS):
                bounds = C.JOINT_RANGES[name]
                if bounds is not None and not (bounds[0] - 1e-3 <= q[j] <= bounds[1] + 1e-3):
                    in_range = False
        ee = env.ee_pose()
        pos_err = np.linalg.norm(ee[:3] - target[:3])
        rot_err = quat_angle(ee[3:], target[3:])
        if pos_err > 0.005 or rot_err > np.deg2rad(3.0) or not in_range:
            failures.append((i, round(pos_err, 4), round(np.rad2deg(rot_err), 2), in_range))
    assert not failures, (
        f"targets not reached (index, pos err m, rot err deg, in range): {failures}"
    )


def test_far_target_is_reached_by_moving_the_base(env):
    env.reset(seed=0)
    start_base = env.robot.qpos(env.data)[:2].copy()
    target = env.ee_pose().copy()
    target[0] += 1.5
    for _ in range(100):
        _, _, _, _, info = env.step(np.concatenate([target, [0.0]]).astype(np.float32))
    base = env.robot.qpos(env.data)[:2]
    assert np.linalg.norm(env.ee_pose()[:3] - target[:3]) < 0.005
    assert base[0] - start_base[0] > 1.0  # the arm alone reaches ~0.5 m


def test_far_target_is_approached_within_velocity_limits(env):
    env.reset(seed=0)
    target = env.ee_pose().copy()
    target[:2] += [1.5, -1.0]
    previous = env.robot.qpos(env.data)
    for _ in range(20):
        env.step(np.concatenate([target, [0.0]]).astype(np.float32))
        q = env.robot.qpos(env.data)
        speed = np.abs(q - previous) / env.control_dt
        limits = np.array([C.VELOCITY_LIMITS[n] for n in C.JOINTS])
        assert np.all(speed <= limits * 1.1 + 1e-3), dict(zip(C.JOINTS, speed.round(3)))
        previous = q


def test_arm_moves_before_the_base(env):
    """A target within the arm's reach is met mostly by the arm: the base stays near."""
    moves = []
    for i, target in enumerate(reachable_targets(10, seed=11)):
        env.reset(seed=i)
        start = env.robot.qpos(env.data)[:2].copy()
        for _ in range(30):
            env.step(np.concatenate([target, [0.0]]).astype(np.float32))
        moves.append(np.linalg.norm(env.robot.qpos(env.data)[:2] - start))
    assert np.median(moves) < 0.05, moves


def _press_into_table(ik_feedback: str, depth_m: float = 0.035, steps: int = 120):
    """ReachTarget seed 6: the top-down target, lowered until the closed fingertips would be
    `depth_m` into the table top, commanded at once from reset and held for `steps` steps.
    Returns (base yaw change [rad], base travel [m], lowest fingertip above the table [m],
    hand's xy distance from the target [m], the free-space base travel to the same pose)."""
    import gymnasium as gym

    import faf_sim  # noqa: F401  (registers the tasks)

    env = gym.make("faf_sim/ReachTarget-v0", ik_feedback=ik_feedback).unwrapped
    env.reset(seed=6)
    tips = [env.model.site(f"hand_{side}_finger_tip_frame").id for side in ("l", "r")]
    table_z = 0.72  # tasks/reach_target.py TABLE_TOP_Z_M
    site_above_tips_m = 0.0155  # grasp site above the closed fingertips, top-down
    target = env.target_pose.copy()
    target[2] = table_z + site_above_tips_m - depth_m
    q0 = env.robot.qpos(env.data)
    for _ in range(steps):
        env.step(np.concatenate([target, [1.0]]))
    q = env.robot.qpos(env.data)
    lowest_tip = min(env.data.site_xpos[i][2] for i in tips)
    hand_xy = np.linalg.norm(env.ee_pose()[:2] - target[:2])
    env.close()
    return abs(q[2] - q0[2]), np.linalg.norm(q[:2] - q0[:2]), lowest_tip - table_z, hand_xy


def test_a_target_into_the_table_keeps_the_hand_at_the_contact_with_bounded_base_motion():
    """The default IK feedback (base from the commanded joints, arm from the measured ones):
    the hand presses on the table top where it meets it, and the base moves about as much as
    it needs for the pose in free space (~0.2 m, a few degrees), not more each step."""
    yaw, travel, tip_above_m, hand_xy = _press_into_table("split")
    assert 0.0 <= tip_above_m < 0.01  # at the contact: not lifted off, not through the table
    assert yaw < np.deg2rad(10.0) and travel < 0.3
    assert hand_xy < 0.06  # friction holds it where it met the table, near the target


def test_ik_from_measured_joints_drifts_the_base_under_contact():
    """Why the default is not the old feedback from every measured joint: the blocked hand's
    residual never closes and is integrated into base motion (yaw and travel keep growing)."""
    yaw, travel, _, _ = _press_into_table("measured")
    assert yaw > np.deg2rad(20.0) or travel > 0.4
