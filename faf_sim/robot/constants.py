"""Every MJCF name, limit and pose of the robot that code uses, in one place.

Joint names, ranges and velocity limits follow Toyota's hsrb4s.urdf (DESIGN §3). The base is
three planar joints in the world frame (x, y, yaw); the URDF has no joint for it.
"""

from __future__ import annotations

import math

# The 11 degrees of freedom in the order of DESIGN §3; `qpos`/`qvel` observations use it.
BASE_JOINTS = ("base_x", "base_y", "base_yaw")
ARM_JOINTS = (
    "arm_lift_joint",
    "arm_flex_joint",
    "arm_roll_joint",
    "wrist_flex_joint",
    "wrist_roll_joint",
)
HEAD_JOINTS = ("head_pan_joint", "head_tilt_joint")
GRIPPER_JOINT = "hand_motor_joint"
JOINTS = BASE_JOINTS + ARM_JOINTS + HEAD_JOINTS + (GRIPPER_JOINT,)

# Joints that whole-body IK solves for (base + the five arm joints).
IK_JOINTS = BASE_JOINTS + ARM_JOINTS

# Passive joints that follow others through equality constraints (URDF mimic joints).
TORSO_JOINT = "torso_lift_joint"  # = 0.5 * arm_lift_joint
FINGER_MIMIC_JOINTS = ("hand_l_distal_joint", "hand_r_proximal_joint", "hand_r_distal_joint")

# Position limits [m or rad]; None where the joint is unlimited.
JOINT_RANGES: dict[str, tuple[float, float] | None] = {
    "base_x": None,
    "base_y": None,
    "base_yaw": None,
    "arm_lift_joint": (0.0, 0.69),
    "arm_flex_joint": (-2.62, 0.0),
    "arm_roll_joint": (-2.09, 3.84),
    "wrist_flex_joint": (-1.92, 1.22),
    "wrist_roll_joint": (-1.92, 3.67),
    "head_pan_joint": (-3.84, 1.75),
    "head_tilt_joint": (-1.57, 0.52),
    "hand_motor_joint": (-0.798, 1.24),
}

# Velocity limits [m/s or rad/s]. The base values are HSR's nominal planar speeds.
VELOCITY_LIMITS: dict[str, float] = {
    "base_x": 0.3,
    "base_y": 0.3,
    "base_yaw": 1.0,
    "arm_lift_joint": 0.2,
    "arm_flex_joint": 1.2,
    "arm_roll_joint": 2.0,
    "wrist_flex_joint": 1.5,
    "wrist_roll_joint": 1.5,
    "head_pan_joint": 1.0,
    "head_tilt_joint": 1.0,
    "hand_motor_joint": 1.0,
}

# Actuators carry the names of the joints they drive.
ACTUATORS = JOINTS

# Sites, bodies, cameras.
GRASP_SITE = "grasp_site"
BASE_BODY = "base_link"
PALM_BODY = "hand_palm_link"
HEAD_CAMERA = "head_rgbd_sensor"
HAND_CAMERA = "hand_camera"
FIXED_CAMERA = "head_fixed"  # world-fixed copy of head_rgbd_sensor, placed at reset
CAMERAS = (FIXED_CAMERA, HEAD_CAMERA, HAND_CAMERA)

# Geom group of the head and torso top (hsr.xml class "head"): the cameras in or behind the
# head (head_rgbd_sensor, and head_fixed once the base drives) do not render it.
HEAD_GEOM_GROUP = 4
SELF_OCCLUDING_CAMERAS = (FIXED_CAMERA, HEAD_CAMERA)

# Bodies whose geoms form the end-effector (masks, EE labels of tracked points).
EE_BODIES = (
    "hand_palm_link",
    "hand_l_proximal_link",
    "hand_l_distal_link",
    "hand_r_proximal_link",
    "hand_r_distal_link",
)

# Gripper command in [0, 1] (1 = closed) maps linearly onto hand_motor_joint [rad]: open is a
# 12.5 cm gap between the pads, closed is the joint's lower limit, so that a grasped object is
# squeezed with the actuator's force limit.
GRIPPER_OPEN_RAD = 1.0
GRIPPER_CLOSED_RAD = -0.798

# "home": arm up, hand pointing forward (HSR's neutral pose); the `home` keyframe of hsr.xml.
HOME_QPOS: dict[str, float] = {
    "base_x": 0.0,
    "base_y": 0.0,
    "base_yaw": 0.0,
    "arm_lift_joint": 0.0,
    "arm_flex_joint": 0.0,
    "arm_roll_joint": 0.0,
    "wrist_flex_joint": -1.57,
    "wrist_roll_joint": 0.0,
    "head_pan_joint": 0.0,
    "head_tilt_joint": 0.0,
    "hand_motor_joint": GRIPPER_OPEN_RAD,
}

# "ready": hand in front of the base above table height, pointing forward: where tasks start.
READY_QPOS: dict[str, float] = {
    **HOME_QPOS,
    "arm_lift_joint": 0.25,
    "arm_flex_joint": -0.9,
    "wrist_flex_joint": -0.67,
    "head_tilt_joint": -0.6,
}

TWO_PI = 2.0 * math.pi


def gripper_command_to_rad(command: float) -> float:
    """Gripper command in [0, 1] (1 = closed) -> hand_motor_joint target [rad]."""
    return GRIPPER_OPEN_RAD + (GRIPPER_CLOSED_RAD - GRIPPER_OPEN_RAD) * command


def gripper_rad_to_command(angle_rad: float) -> float:
    """hand_motor_joint angle [rad] -> the command scale [0, 1] (1 = closed)."""
    return (angle_rad - GRIPPER_OPEN_RAD) / (GRIPPER_CLOSED_RAD - GRIPPER_OPEN_RAD)
