"""WaterPlant: grasp a watering can, rotate the base toward a potted plant and water it.

Task description:
    A watering can and a potted plant stand on the floor in front of the robot, the can to the
    right, the plant to the left. The robot grasps the can by its top handle, rotates its
    base toward the plant, holds the can's spout over the pot and tilts the can to pour for a
    while, then sets it upright again.

Randomizations:
    - the can: bearing -28..-18 deg, 0.58-0.65 m from the robot, spout yaw 60..120 deg;
    - the plant: bearing +12..+22 deg, 0.56-0.64 m from the robot, its yaw;
    - the robot's start: x, y +-3 cm, yaw +-5 deg;
    - the expert: speed x0.8-1.2, pour angle 45-55 deg, pour height, pour time, pauses.

Success conditions:
    The pouring condition holds continuously for POUR_TIME_S (1.5 s) of simulated time:
    - the spout tip above the soil disk (horizontally within 7 cm of the pot's axis, 0-30 cm
      above the soil);
    - the can tilted past POUR_ANGLE_RAD (35 deg from upright) with the spout side down;
    - the can touching nothing but the robot (held, not resting on the plant or the table).
    The pouring time is physical history: `_pour_start_time_s` is the simulated time at which
    the condition last became true (None while it does not hold), cleared at reset. It is read
    from `data.time`, so `_evaluate` may be called any number of times per step.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from faf_sim.control.motion import Segment
from faf_sim.control.rotations import (
    mat_from_quat,
    quat_from_mat,
    top_down_grasp_quat,
    yaw_quat,
)
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.expert import SegmentExpert, grasp_and_lift
from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop

# MJCF names.
CAN = "watering_can"
PLANT = "potted_plant"
CAN_FREE = "watering_can_free"
PLANT_FREE = "potted_plant_free"
SPOUT_TIP_SITE = "watering_can_spout_tip"
CAN_GRASP_SITE = "watering_can_grasp"
SOIL_SITE = "potted_plant_soil"

# Scene layout [m], both props on the floor (z = 0).
CAN_BEARING_RAD = (np.deg2rad(-28.0), np.deg2rad(-18.0))
CAN_DISTANCE_M = (0.58, 0.65)
CAN_YAW_RAD = (np.deg2rad(60.0), np.deg2rad(120.0))  # the spout to the left, towards the plant
PLANT_BEARING_RAD = (np.deg2rad(12.0), np.deg2rad(22.0))
PLANT_DISTANCE_M = (0.56, 0.64)
CAN_HANDLE_HEIGHT_M = 0.23
# The arm starts folded up, the hand turned to the left, so that it hides neither prop.
START_ARM_QPOS = {
    "arm_lift_joint": 0.0,
    "arm_flex_joint": 0.0,
    "arm_roll_joint": 1.57,
    "wrist_flex_joint": -1.57,
}

# Success thresholds.
SOIL_RADIUS_M = 0.07  # a little inside the 8 cm soil disk
POUR_HEIGHT_MAX_M = 0.30  # spout tip at most this high above the soil
POUR_ANGLE_RAD = np.deg2rad(35.0)
POUR_TIME_S = 1.5


@register_task("WaterPlant", max_episode_steps=400)
class WaterPlantEnv(FafEnv):
    """Pour water from the watering can onto the potted plant; see the module docstring."""

    head_pan_rad = 0.0
    head_tilt_rad = -0.95

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._can_id = self.model.body(CAN).id
        self._plant_id = self.model.body(PLANT).id
        self._tip_id = self.model.site(SPOUT_TIP_SITE).id
        self._handle_id = self.model.site(CAN_GRASP_SITE).id
        self._soil_id = self.model.site(SOIL_SITE).id
        self._robot_geoms = frozenset(self.robot.robot_geom_ids.tolist())
        self._pour_start_time_s: float | None = None

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        # Placeholder poses: `_initialize_episode` places both.
        attach_prop(spec, CAN, (0.5, -0.2, 0.0))
        attach_prop(spec, PLANT, (0.6, 0.2, 0.0))

    # ------------------------------------------------------------------ episode
    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self._pour_start_time_s = None
        for joint, bearing, distance, yaw in (
            (CAN_FREE, CAN_BEARING_RAD, CAN_DISTANCE_M, CAN_YAW_RAD),
            (PLANT_FREE, PLANT_BEARING_RAD, PLANT_DISTANCE_M, (-np.pi, np.pi)),
        ):
            angle = rng.uniform(*bearing)
            r = rng.uniform(*distance)
            self.set_free_joint_pose(
                joint, [r * np.cos(angle), r * np.sin(angle), 0.0], yaw_quat(rng.uniform(*yaw))
            )
        self.set_robot_qpos(
            {
                "base_x": rng.uniform(-0.03, 0.03),
                "base_y": rng.uniform(-0.03, 0.03),
                "base_yaw": rng.uniform(-np.deg2rad(5.0), np.deg2rad(5.0)),
                **START_ARM_QPOS,
            }
        )

    def instruction(self) -> str:
        return "Pour water onto the plant"

    # ------------------------------------------------------------------ success
    def _can_touches_non_robot(self) -> bool:
        """Whether the can rests on or touches anything but the robot (plant, table, floor)."""
        for contact in self.data.contact[: self.data.ncon]:
            g1, g2 = int(contact.geom1), int(contact.geom2)
            b1, b2 = self.model.geom_bodyid[g1], self.model.geom_bodyid[g2]
            if b1 == self._can_id and g2 not in self._robot_geoms:
                return True
            if b2 == self._can_id and g1 not in self._robot_geoms:
                return True
        return False

    def _evaluate(self) -> dict[str, Any]:
        tip = self.data.site_xpos[self._tip_id]
        soil = self.data.site_xpos[self._soil_id]
        tip_offset_m = float(np.linalg.norm(tip[:2] - soil[:2]))
        tip_height_m = float(tip[2] - soil[2])
        R_can = self.data.xmat[self._can_id].reshape(3, 3)
        tilt_rad = float(np.arccos(np.clip(R_can[2, 2], -1.0, 1.0)))
        spout_down = bool(R_can[2, 0] < 0.0)  # the can's +x (spout side) points downwards
        free_of_props = not self._can_touches_non_robot()
        pouring = (
            tip_offset_m < SOIL_RADIUS_M
            and 0.0 < tip_height_m < POUR_HEIGHT_MAX_M
            and tilt_rad > POUR_ANGLE_RAD
            and spout_down
            and free_of_props
        )
        now = float(self.data.time)
        if not pouring:
            self._pour_start_time_s = None
        elif self._pour_start_time_s is None:
            self._pour_start_time_s = now
        pour_time_s = 0.0 if self._pour_start_time_s is None else now - self._pour_start_time_s
        return {
            "success": bool(pour_time_s >= POUR_TIME_S - 1e-9),
            "pouring": bool(pouring),
            "pour_time_s": pour_time_s,
            "spout_offset_m": tip_offset_m,
            "spout_height_m": tip_height_m,
            "can_tilt_rad": tilt_rad,
            "can_free_of_props": free_of_props,
        }

    # ------------------------------------------------------------------ expert
    def make_expert(self, rng: np.random.Generator) -> SegmentExpert:
        speed = rng.uniform(0.8, 1.2)
        pour_angle = np.deg2rad(rng.uniform(45.0, 55.0))
        pour_height_m = rng.uniform(0.05, 0.09)  # spout tip above the soil while pouring
        approach_m = rng.uniform(0.08, 0.12)
        heading_offset = np.deg2rad(rng.uniform(-10.0, 10.0))  # of the spout from the bearing
        carry_m = rng.uniform(0.14, 0.18)  # can bottom above the floor while carrying
        s = speed

        def can_yaw() -> float:
            R = self.data.xmat[self._can_id].reshape(3, 3)
            return float(np.arctan2(R[1, 0], R[0, 0]))

        def grasp_quat() -> np.ndarray:
            # Fingers close on the flat faces of the bail handle (along the can's x, the
            # spout's direction): the hand's x along the can's y or -y, whichever is nearer
            # the robot's heading.
            base_yaw = self.robot.qpos(self.data)[2]
            yaw = can_yaw() - np.pi / 2
            if np.cos(yaw - base_yaw) < 0.0:
                yaw += np.pi
            return top_down_grasp_quat(yaw)

        def above_handle() -> np.ndarray:
            handle = self.data.site_xpos[self._handle_id]
            return np.concatenate([handle + [0, 0, approach_m], grasp_quat()])

        def at_handle() -> np.ndarray:
            handle = self.data.site_xpos[self._handle_id]  # the pads centre on the handle
            return np.concatenate([handle, self.ee_pose()[3:]])

        grip = {}

        def lifted() -> np.ndarray:
            # Remember the hand-to-can transform of this grasp: the pour plans with it.
            T_world_hand = _pose_to_T(self.ee_pose())
            T_world_can = np.eye(4)
            T_world_can[:3, :3] = self.data.xmat[self._can_id].reshape(3, 3)
            T_world_can[:3, 3] = self.data.xpos[self._can_id]
            grip["T_hand_can"] = np.linalg.inv(T_world_hand) @ T_world_can
            pose = self.ee_pose().copy()
            pose[2] += carry_m
            return pose

        def can_pose_for(tilt_rad: float) -> np.ndarray:
            # The can's pose with its spout tilted down by tilt_rad over the soil centre, the
            # spout heading to the left across the robot's line of sight to the plant: the
            # can stays to the right of the pot, as far from the robot as the pot is.
            soil = self.data.site_xpos[self._soil_id]
            base = self.data.xpos[self.robot.base_body_id]
            bearing = float(np.arctan2(soil[1] - base[1], soil[0] - base[0]))
            heading = bearing + np.pi / 2 + heading_offset
            R = mat_from_quat(yaw_quat(heading)) @ _rot_y(tilt_rad)
            tip_local = self.model.site_pos[self._tip_id]
            T = np.eye(4)
            T[:3, :3] = R
            T[:3, 3] = soil + [0, 0, pour_height_m] - R @ tip_local
            return T

        def hand_pose_for(tilt_rad: float, extra_up_m: float = 0.0) -> np.ndarray:
            T_world_hand = can_pose_for(tilt_rad) @ np.linalg.inv(grip["T_hand_can"])
            pose = _T_to_pose(T_world_hand)
            pose[2] += extra_up_m
            return pose

        def over_plant() -> np.ndarray:
            return hand_pose_for(0.0, extra_up_m=0.04)

        def tilted() -> np.ndarray:
            return hand_pose_for(pour_angle)

        def upright() -> np.ndarray:
            return hand_pose_for(0.0, extra_up_m=0.04)

        start = self.ee_pose()
        raised = np.concatenate([start[:3], top_down_grasp_quat(0.0)])
        raised[2] = CAN_HANDLE_HEIGHT_M + approach_m + 0.1
        segments = [
            *grasp_and_lift(raised, above_handle, at_handle, lifted, s, rng),
            Segment(over_plant, 4.0 / s, name="turn to plant"),
            Segment(None, rng.uniform(0.2, 0.5), name="pause"),
            Segment(tilted, 2.0 / s, name="tilt"),
            Segment(None, POUR_TIME_S + rng.uniform(0.5, 1.0), name="pour"),
            Segment(upright, 2.0 / s, name="upright"),
            Segment(None, 1.0, name="hold"),
        ]
        return SegmentExpert(self, segments)

    # ------------------------------------------------------------------ state cases
    def state_cases(self) -> list[StateCase]:
        def hold(env: WaterPlantEnv, tilt_rad: float, shift_m: float, pour_s: float) -> None:
            # Put the can in the air over the plant (as if held), pouring for `pour_s` already.
            env.set_robot_qpos({"base_x": -0.4})  # the hand well away from the can
            heading = np.pi / 2
            R = mat_from_quat(yaw_quat(heading)) @ _rot_y(tilt_rad)
            soil = env.data.site_xpos[env._soil_id] + [shift_m, 0.0, 0.12]
            pos = soil - R @ env.model.site_pos[env._tip_id]
            env.set_free_joint_pose(CAN_FREE, pos, quat_from_mat(R))
            mujoco.mj_forward(env.model, env.data)
            env._pour_start_time_s = None
            env._evaluate()  # starts the pour timer if the condition holds
            if env._pour_start_time_s is not None:
                env._pour_start_time_s -= pour_s

        def resting_on_plant(env: WaterPlantEnv) -> None:
            hold(env, np.deg2rad(50.0), 0.0, 0.0)
            mujoco.mj_step(env.model, env.data, nstep=250)  # falls onto the pot
            for _ in range(20):
                mujoco.mj_step(env.model, env.data, nstep=50)
                env._evaluate()

        return [
            StateCase(
                "tilted over the soil for 2 s",
                True,
                lambda env: hold(env, np.deg2rad(50.0), 0.0, 2.0),
            ),
            StateCase(
                "tilted over the soil for only 1 s",
                False,
                lambda env: hold(env, np.deg2rad(50.0), 0.0, 1.0),
            ),
            StateCase(
                "over the soil but tilted only 25 deg for 2 s",
                False,
                lambda env: hold(env, np.deg2rad(25.0), 0.0, 2.0),
            ),
            StateCase(
                "tilted 50 deg for 2 s but the spout 12 cm off the pot",
                False,
                lambda env: hold(env, np.deg2rad(50.0), 0.12, 2.0),
            ),
            StateCase("dropped onto the plant", False, resting_on_plant),
        ]


def _rot_y(angle_rad: float) -> np.ndarray:
    """Rotation about the local y axis: positive tips the +x side (the spout) down."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _pose_to_T(pose: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = mat_from_quat(pose[3:])
    T[:3, 3] = pose[:3]
    return T


def _T_to_pose(T: np.ndarray) -> np.ndarray:
    return np.concatenate([T[:3, 3], quat_from_mat(T[:3, :3])])
