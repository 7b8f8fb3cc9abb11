"""The robot model: compiles cleanly, is stable, and follows the URDF (DESIGN §3)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from urdf_kinematics import UrdfChain

from faf_sim.robot import constants as C
from faf_sim.scene.assets import asset_path

# Toyota's HSR-B description (BSD licence, notice inside), kept beside the model it derives.
URDF = asset_path("hsr", "reference", "hsrb4s.urdf")
ROBOT_FILES = ("hsr.xml", "scene.xml")

# DESIGN §3, table of the 11 DoF: (range, velocity limit).
DESIGN_TABLE = {
    "arm_lift_joint": ((0.0, 0.69), 0.2),
    "arm_flex_joint": ((-2.62, 0.0), 1.2),
    "arm_roll_joint": ((-2.09, 3.84), 2.0),
    "wrist_flex_joint": ((-1.92, 1.22), 1.5),
    "wrist_roll_joint": ((-1.92, 3.67), 1.5),
    "head_pan_joint": ((-3.84, 1.75), 1.0),
    "head_tilt_joint": ((-1.57, 0.52), 1.0),
    "hand_motor_joint": ((-0.798, 1.24), 1.0),
}


def load(name: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(asset_path("hsr", name)))


@pytest.mark.parametrize("name", ROBOT_FILES)
def test_compiles_and_random_control_is_stable(name):
    model = load(name)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    rng = np.random.default_rng(0)
    home_ctrl = model.key("home").ctrl.copy()
    for _ in range(500):  # 1 s
        # Random joint targets around home, redrawn every physics step.
        data.ctrl[:] = home_ctrl + rng.normal(scale=0.2, size=model.nu)
        mujoco.mj_step(model, data)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert max(w.number for w in data.warning) == 0, [w.number for w in data.warning]
    assert np.abs(data.qvel).max() < 20.0
    penetration = [-data.contact.dist[i] for i in range(data.ncon)]
    assert max(penetration, default=0.0) < 0.005


def test_joint_order_names_ranges_and_velocity_limits():
    model = load("hsr.xml")
    urdf = UrdfChain(str(URDF))
    assert C.JOINTS[:3] == ("base_x", "base_y", "base_yaw")
    assert len(C.JOINTS) == 11
    for name, (bounds, velocity) in DESIGN_TABLE.items():
        joint = model.joint(name)
        assert tuple(np.round(joint.range, 4)) == bounds, name
        assert C.JOINT_RANGES[name] == bounds
        assert C.VELOCITY_LIMITS[name] == velocity
        ref = urdf.joint(name)
        assert (ref["lower"], ref["upper"], ref["velocity"]) == (*bounds, velocity), name
        assert model.actuator(name).trnid[0] == joint.id
    for name in C.BASE_JOINTS:
        assert model.joint(name).limited == 0


def test_home_keyframe_matches_constants():
    model = load("hsr.xml")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for name, value in C.HOME_QPOS.items():
        assert data.qpos[model.joint(name).qposadr[0]] == pytest.approx(value), name


def _urdf_q(model, data) -> dict[str, float]:
    return {
        name: float(data.qpos[model.joint(name).qposadr[0]])
        for name in C.ARM_JOINTS + C.HEAD_JOINTS
    }


@pytest.mark.parametrize("seed", range(5))
def test_grasp_site_and_cameras_match_urdf_forward_kinematics(seed):
    model = load("hsr.xml")
    data = mujoco.MjData(model)
    urdf = UrdfChain(str(URDF))
    rng = np.random.default_rng(seed)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    if seed:  # seed 0 is the home pose itself; others are random arm and head poses
        for name in C.ARM_JOINTS + C.HEAD_JOINTS:
            lo, hi = model.joint(name).range
            data.qpos[model.joint(name).qposadr[0]] = rng.uniform(lo, hi)
        data.qpos[model.joint("torso_lift_joint").qposadr[0]] = (
            0.5 * data.qpos[model.joint("arm_lift_joint").qposadr[0]]
        )
    mujoco.mj_forward(model, data)  # kinematics and camera poses
    q = _urdf_q(model, data)
    q["torso_lift_joint"] = 0.5 * q["arm_lift_joint"]
    # The grasp site is 7.75 cm along the palm's approach axis (between the finger pads).
    T_palm = urdf.T_root_link("hand_palm_link", q)
    grasp_ref = T_palm[:3, :3] @ np.array([0.0, 0.0, 0.0775]) + T_palm[:3, 3]
    assert np.linalg.norm(data.site("grasp_site").xpos - grasp_ref) < 0.01
    assert np.allclose(data.body("hand_palm_link").xmat.reshape(3, 3), T_palm[:3, :3], atol=1e-3)
    # Cameras: MuJoCo looks along -z; the URDF optical frames along +z.
    for camera, link in (
        ("head_rgbd_sensor", "head_rgbd_sensor_link"),
        ("hand_camera", "hand_camera_frame"),
    ):
        T = urdf.T_root_link(link, q)
        assert np.linalg.norm(data.cam(camera).xpos - T[:3, 3]) < 0.01, camera
        forward = -data.cam(camera).xmat.reshape(3, 3)[:, 2]
        assert np.dot(forward, T[:3, 2]) > 0.999, camera


def test_fingertips_match_urdf_when_closed():
    model = load("hsr.xml")
    data = mujoco.MjData(model)
    urdf = UrdfChain(str(URDF))
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for name, value in (("hand_motor_joint", 0.0), ("hand_r_proximal_joint", 0.0)):
        data.qpos[model.joint(name).qposadr[0]] = value
    for name in ("hand_l_distal_joint", "hand_r_distal_joint"):
        data.qpos[model.joint(name).qposadr[0]] = -0.087
    mujoco.mj_kinematics(model, data)
    q = _urdf_q(model, data)
    q.update({"hand_l_distal_joint": -0.087, "hand_r_distal_joint": -0.087})
    for side in ("l", "r"):
        ref = urdf.T_root_link(f"hand_{side}_finger_tip_frame", q)[:3, 3]
        assert np.linalg.norm(data.site(f"hand_{side}_finger_tip_frame").xpos - ref) < 0.01, side


def test_masses_follow_urdf():
    model = load("hsr.xml")
    assert model.body("base_link").mass[0] == pytest.approx(51.0, abs=1.5)  # 50 kg + column
    for body, mass in (("arm_flex_link", 1.34), ("wrist_roll_link", 0.77), ("arm_lift_link", 1.28)):
        assert model.body(body).mass[0] == pytest.approx(mass, abs=0.05), body
