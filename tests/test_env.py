"""The base env through ReachTarget: Gymnasium API, determinism, bad input, cameras."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import faf_sim  # noqa: F401
from faf_sim.robot import constants as C

ENV_ID = "faf_sim/ReachTarget-v0"


@pytest.mark.parametrize("obs_mode", ["state", "rgbd"])
def test_check_env(obs_mode):
    env = gym.make(ENV_ID, obs_mode=obs_mode, image_size=64)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_observation_keys_and_shapes():
    env = gym.make(ENV_ID, obs_mode="rgbd")
    obs, info = env.reset(seed=0)
    assert obs["qpos"].shape == (11,) and obs["qvel"].shape == (11,)
    assert obs["ee_pose"].shape == (7,) and obs["gripper"].shape == (1,)
    for camera in (C.FIXED_CAMERA, C.HAND_CAMERA):
        assert (
            obs[f"{camera}_rgb"].shape == (128, 128, 3) and obs[f"{camera}_rgb"].dtype == np.uint8
        )
        assert obs[f"{camera}_depth"].shape == (128, 128)
        assert obs[f"{camera}_rgb"].std() > 5  # not a blank image
    assert "instruction" in info and "success" in info
    u = env.unwrapped
    assert obs["qpos"][3] == pytest.approx(u.data.joint("arm_lift_joint").qpos[0])
    assert np.allclose(obs["ee_pose"][:3], u.data.site("grasp_site").xpos)
    env.close()


def rollout(seed: int, steps: int = 100):
    env = gym.make(ENV_ID, obs_mode="rgb", image_size=32)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    observations, states = [obs], [env.unwrapped.get_state()]
    for _ in range(steps):
        obs, *_ = env.step(env.action_space.sample())
        observations.append(obs)
        states.append(env.unwrapped.get_state())
    env.close()
    return observations, np.array(states)


def test_same_seed_same_episode_bit_for_bit():
    obs_a, states_a = rollout(3)
    obs_b, states_b = rollout(3)
    assert np.array_equal(states_a, states_b)
    for a, b in zip(obs_a, obs_b):
        for key in a:
            assert np.array_equal(a[key], b[key]), key


def test_different_seeds_give_different_initial_states():
    env = gym.make(ENV_ID)
    initial = []
    for seed in range(5):
        env.reset(seed=seed)
        initial.append(np.concatenate([env.unwrapped.get_state(), env.unwrapped.target_pose]))
    env.close()
    for i in range(5):
        for j in range(i):
            assert not np.allclose(initial[i], initial[j])


@pytest.mark.parametrize(
    "action, message",
    [
        (np.zeros(7), r"shape \(7,\), expected \(8,\)"),
        (np.zeros((2, 8)), r"shape \(2, 8\)"),
        (np.array([0.5, 0, 0.8, np.nan, 0, 0, 0, 0]), "qw=nan"),
        (np.array([0.5, 0, 0.8, 1, 0, 0, 0, np.inf]), "gripper=inf"),
        (np.array([0.5, 0, 0.8, 0, 0, 0, 0, 0]), "zero norm"),
        ("forward", "numeric"),
    ],
)
def test_bad_action_raises_and_leaves_env_usable(action, message):
    env = gym.make(ENV_ID).unwrapped
    obs, _ = env.reset(seed=0)
    state = env.get_state()
    with pytest.raises(ValueError, match=message):
        env.step(action)
    assert np.array_equal(env.get_state(), state)
    obs, *_ = env.step(np.concatenate([obs["ee_pose"], [0.0]]))
    assert np.all(np.isfinite(obs["qpos"]))


def test_out_of_bounds_action_is_clipped_and_reported():
    env = gym.make(ENV_ID).unwrapped
    obs, _ = env.reset(seed=0)
    inside = np.concatenate([obs["ee_pose"], [0.0]])
    _, _, _, _, info = env.step(inside)
    assert info["action_clipped"] is False
    outside = inside.copy()
    outside[2] = 5.0  # above the workspace
    outside[7] = 2.0  # gripper beyond closed
    _, _, _, _, info = env.step(outside)
    assert info["action_clipped"] is True
    assert "ik_pos_residual_m" in info and "ee_pos_error_m" in info


def test_joint_control_mode_moves_at_velocity_limits():
    env = gym.make(ENV_ID, control_mode="joint").unwrapped
    obs, _ = env.reset(seed=0)
    target = obs["qpos"].copy()
    target[3] = 0.6  # arm lift, 0.35 m away at 0.2 m/s: ~1.75 s
    for _ in range(5):
        obs, *_ = env.step(target)
    assert 0.25 + 0.06 < obs["qpos"][3] < 0.25 + 0.11  # ~0.1 m in 0.5 s
    for _ in range(30):
        obs, *_ = env.step(target)
    assert obs["qpos"][3] == pytest.approx(0.6, abs=0.005)


def test_head_fixed_camera_stays_while_head_camera_moves():
    env = gym.make(ENV_ID).unwrapped
    obs, _ = env.reset(seed=0)
    fixed0 = env.camera_pose(C.FIXED_CAMERA)
    head0 = env.camera_pose(C.HEAD_CAMERA)
    assert np.allclose(fixed0, head0, atol=1e-6)  # placed at the head camera at reset
    target = obs["ee_pose"].copy()
    target[0] += 1.0  # far: the base must drive
    for _ in range(30):
        env.step(np.concatenate([target, [0.0]]))
    assert np.allclose(env.camera_pose(C.FIXED_CAMERA), fixed0)
    assert not np.allclose(env.camera_pose(C.HEAD_CAMERA), head0, atol=1e-3)


def test_grasp_site_projects_onto_gripper_pixels():
    env = gym.make(ENV_ID, image_size=128).unwrapped
    renderer_size = 128
    hits = 0
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        for _ in range(25):  # close the hand: the pads meet at the grasp site
            obs, *_ = env.step(np.concatenate([obs["ee_pose"], [1.0]]))
        seg = env.obs_renderer().segmentation(env.data, C.FIXED_CAMERA)
        uv, depth = env.project_to_fixed_camera(env.data.site(C.GRASP_SITE).xpos, renderer_size)
        assert depth > 0
        # The projected pixel or one next to it must show a gripper geom.
        col, row = int(uv[0]), int(uv[1])
        window = seg[max(row - 1, 0) : row + 2, max(col - 1, 0) : col + 2]
        hits += bool(np.isin(window, env.robot.ee_geom_ids).any())
    assert hits == 5


def test_projection_matches_rendered_geom_centres():
    env = gym.make(ENV_ID, image_size=128).unwrapped
    env.reset(seed=0)
    seg = env.obs_renderer().segmentation(env.data, C.FIXED_CAMERA)
    table_top = env.model.geom("table_top").id
    rows, cols = np.nonzero(seg == table_top)
    # The centroid of the table-top pixels vs the projection of its visible top face is not
    # exact; instead, project the rendered depth back and compare: depth of the table top.
    depth = env.obs_renderer().depth(env.data, C.FIXED_CAMERA)
    K = env.camera_intrinsics()
    T = env.camera_pose()
    from faf_sim.cameras.projection import project, unproject

    uv = np.stack([cols + 0.5, rows + 0.5], axis=1)
    points = unproject(uv, depth[rows, cols], K, T)
    top_z = env.data.geom_xpos[table_top][2] + env.model.geom_size[table_top][2]
    assert np.median(np.abs(points[:, 2] - top_z)) < 0.003
    uv_back, _ = project(points, K, T)
    assert np.abs(uv_back - uv).max() < 1e-6


def test_render_rgb_array():
    env = gym.make(ENV_ID, render_mode="rgb_array", render_size=96)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (96, 96, 3) and frame.dtype == np.uint8 and frame.std() > 5
    env.close()
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    assert env.render() is None  # no render_mode: nothing rendered


def test_bad_constructor_arguments_raise():
    for kwargs in ({"obs_mode": "pointcloud"}, {"control_mode": "torque"}, {"cameras": ("eye",)}):
        with pytest.raises(ValueError, match="not in"):
            gym.make(ENV_ID, **kwargs)


def test_head_cameras_do_not_see_the_head():
    env = gym.make(ENV_ID).unwrapped
    obs, _ = env.reset(seed=0)
    head_geoms = np.flatnonzero(env.model.geom_group == C.HEAD_GEOM_GROUP)
    assert {env.model.geom(g).name for g in head_geoms} >= {"head_body", "head_rgbd_housing"}
    target = obs["ee_pose"].copy()
    target[0] += 0.6  # drive the base (and head) forward, past the world-fixed camera
    for _ in range(30):
        env.step(np.concatenate([target, [0.0]]))
    renderer = env.obs_renderer()
    for camera in C.SELF_OCCLUDING_CAMERAS:
        seg = renderer.segmentation(env.data, camera)
        assert not np.isin(seg, head_geoms).any(), camera
    # Seen from elsewhere the head is there: render from a free camera looking at it.
    import mujoco

    free = mujoco.MjvCamera()
    free.lookat[:] = env.data.body("head_tilt_link").xpos
    free.distance, free.azimuth, free.elevation = 1.0, 180.0, -10.0
    assert np.isin(renderer.segmentation(env.data, free), head_geoms).any()


def test_diverged_physics_raises_instead_of_a_silent_reset(tmp_path, monkeypatch):
    from faf_sim.envs.base_env import PhysicsDivergedError

    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to ./MUJOCO_LOG.TXT
    env = gym.make(ENV_ID).unwrapped
    env.reset(seed=0)
    hold = env.ee_pose().astype(np.float32)
    action = np.concatenate([hold, [0.0]]).astype(np.float32)
    env.step(action)  # a healthy step does not raise
    env.data.qvel[0] = np.nan  # e.g. a blown-up contact
    with pytest.raises(PhysicsDivergedError, match="velocity at DOF 0"):
        env.step(action)
    with pytest.raises(PhysicsDivergedError):  # still unusable until reset
        env.step(action)
    assert (tmp_path / "MUJOCO_LOG.TXT").exists()
    env.reset(seed=0)
    env.step(action)
    env.close()


def _gaze_offsets(gaze: bool, task: str = "BinPicking", seed: int = 555000) -> np.ndarray:
    """(T, 2) angles [rad] of the env's gaze point from head_rgbd_sensor's optical axis along
    an expert episode (BinPicking: the base turns from the table to the bin)."""
    from faf_sim.registry import make_expert

    env = gym.make(f"faf_sim/{task}-v0", gaze=gaze).unwrapped
    obs, _ = env.reset(seed=seed)
    expert = make_expert(env, seed)
    offsets = []
    while not expert.done:
        obs, *_ = env.step(expert.act(obs))
        offsets.append(env.gaze_controller.offsets(env.data, env.gaze_point()))
        head = env.robot.qpos(env.data)[[C.JOINTS.index(n) for n in C.HEAD_JOINTS]]
        for name, angle in zip(C.HEAD_JOINTS, head):
            low, high = C.JOINT_RANGES[name]
            assert low - 1e-3 <= angle <= high + 1e-3
    env.close()
    return np.array(offsets)


def test_gaze_keeps_its_point_in_the_head_cameras_view():
    """With gaze control the point (halfway between the hand and where head_fixed looked at
    reset) stays within ~10 deg of the head camera's axis once the head has turned to it;
    with the head held, it leaves the view (half the field of view is ~22 deg)."""
    on, off = _gaze_offsets(True), _gaze_offsets(False)
    assert np.abs(on[10:]).max() < np.deg2rad(10.0)
    assert np.abs(off).max() > np.deg2rad(30.0)
