"""StackCup: rotate the mobile base and nest one cup inside another on a table.

Task description:
    Two identical plastic cups stand on a dining table in front of the robot, one to its right
    and one to its left. The robot grasps the right cup from above, rotates its base towards the
    left cup and lowers the first cup into it, then releases it. The cups only nest if the upper
    cup's 5 cm bottom enters the 7 cm mouth of the lower one, so a base-rotation error of a few
    degrees (a few cm at the cup) makes the task fail.

Randomizations:
    - the cup to move: bearing -38..-22 deg from the robot, 0.6-0.7 m from it (on the table);
    - the target cup: bearing +22..+38 deg, 0.6-0.7 m; both cups' yaw about their axis;
    - the robot's start: x, y +-3 cm, yaw +-5 deg;
    - the expert: speed x0.8-1.2, approach height, release height, pauses.

Success conditions:
    - the moved cup nested in the target cup: its bottom below the target cup's rim and its
      axis within 1.5 cm of the target cup's axis (horizontally), both cups upright (< 15 deg);
    - the moved cup at rest (linear speed < 2 cm/s);
    - the gripper released: no contact between the fingers and the moved cup.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from faf_sim.control.motion import Segment
from faf_sim.control.rotations import top_down_grasp_quat, yaw_quat
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.expert import SegmentExpert, grasp_and_lift
from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop

# MJCF names.
TABLE = "table"
SOURCE_PREFIX = "source_"
TARGET_PREFIX = "target_"
CUP = "cup"
SOURCE_CUP_BODY = SOURCE_PREFIX + CUP
TARGET_CUP_BODY = TARGET_PREFIX + CUP
SOURCE_CUP_FREE = SOURCE_PREFIX + "cup_free"
TARGET_CUP_FREE = TARGET_PREFIX + "cup_free"
TARGET_CUP_RIM = TARGET_PREFIX + "cup_rim"
TARGET_CUP_RGBA = (0.95, 0.55, 0.2, 1.0)  # orange; the cup to move keeps the prop's blue

# Scene layout [m]: the table turned so that its 1.2 m side faces the robot.
TABLE_POS_M = (0.76, 0.0, 0.0)
TABLE_YAW_RAD = np.pi / 2
TABLE_TOP_Z_M = 0.75
CUP_HEIGHT_M = 0.08
CUP_BOTTOM_RADIUS_M = 0.025
LAYOUT_BEARING_RAD = np.deg2rad(-20.0)  # the cups' mid-bearing: right of the arm, in view
CUP_BEARING_RAD = (np.deg2rad(10.0), np.deg2rad(18.0))  # each cup, either side of it
CUP_DISTANCE_M = (0.46, 0.52)

START_ARM_LIFT_M = (0.38, 0.42)

# Success thresholds.
NEST_AXIS_TOLERANCE_M = 0.015
UPRIGHT_TOLERANCE_RAD = np.deg2rad(15.0)
REST_SPEED_M_S = 0.02
HAND_CLEAR_M = 0.15  # grasp site this far from the moved cup: the hand is out of the way

# Expert: grasp-site height above the cup's bottom when holding it (pads on the top 2 cm).
GRASP_HEIGHT_M = 0.05


@register_task("StackCup", max_episode_steps=300)
class StackCupEnv(FafEnv):
    """Nest the right-hand cup inside the left-hand cup; see the module docstring."""

    head_pan_rad = -0.35
    head_tilt_rad = -0.62

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._source_id = self.model.body(SOURCE_CUP_BODY).id
        self._target_id = self.model.body(TARGET_CUP_BODY).id
        self._rim_id = self.model.site(TARGET_CUP_RIM).id
        self._source_dof = int(self.model.joint(SOURCE_CUP_FREE).dofadr[0])
        self._ee_geoms = frozenset(self.robot.ee_geom_ids.tolist())

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_prop(spec, TABLE, TABLE_POS_M, yaw_quat(TABLE_YAW_RAD))
        # Placeholder poses: `_initialize_episode` places both cups.
        attach_prop(spec, CUP, (0.5, -0.2, TABLE_TOP_Z_M), prefix=SOURCE_PREFIX)
        attach_prop(
            spec, CUP, (0.5, 0.2, TABLE_TOP_Z_M), prefix=TARGET_PREFIX, rgba=TARGET_CUP_RGBA
        )

    # ------------------------------------------------------------------ episode
    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self.source_side = 1.0 if rng.uniform() < 0.5 else -1.0  # +1: the cup to move on the left
        for joint, side in (
            (SOURCE_CUP_FREE, self.source_side),
            (TARGET_CUP_FREE, -self.source_side),
        ):
            angle = LAYOUT_BEARING_RAD + side * rng.uniform(*CUP_BEARING_RAD)
            distance = rng.uniform(*CUP_DISTANCE_M)
            pos = [distance * np.cos(angle), distance * np.sin(angle), TABLE_TOP_Z_M]
            self.set_free_joint_pose(joint, pos, yaw_quat(rng.uniform(-np.pi, np.pi)))
        self.set_robot_qpos(
            {
                "base_x": rng.uniform(-0.03, 0.03),
                "base_y": rng.uniform(-0.03, 0.03),
                "base_yaw": rng.uniform(-np.deg2rad(5.0), np.deg2rad(5.0)),
                "arm_lift_joint": rng.uniform(*START_ARM_LIFT_M),  # the hand starts above the cups
            }
        )

    def instruction(self) -> str:
        return "Stack cup"

    # ------------------------------------------------------------------ success
    def _fingers_touch(self, body_id: int) -> bool:
        """Any contact between an end-effector geom and a geom of body `body_id`."""
        for contact in self.data.contact[: self.data.ncon]:
            g1, g2 = int(contact.geom1), int(contact.geom2)
            b1, b2 = self.model.geom_bodyid[g1], self.model.geom_bodyid[g2]
            if (b1 == body_id and g2 in self._ee_geoms) or (b2 == body_id and g1 in self._ee_geoms):
                return True
        return False

    def carried_body(self) -> int:
        return self._source_id

    def _evaluate(self) -> dict[str, Any]:
        source_pos = self.data.xpos[self._source_id]
        target_pos = self.data.xpos[self._target_id]
        bottom_below_rim_m = float(self.data.site_xpos[self._rim_id][2] - source_pos[2])
        # Distance of the moved cup's bottom centre from the target cup's axis.
        axis = self.data.xmat[self._target_id].reshape(3, 3)[:, 2]
        rel = source_pos - target_pos
        axis_offset_m = float(np.linalg.norm(rel - np.dot(rel, axis) * axis))
        source_up = self.data.xmat[self._source_id].reshape(3, 3)[2, 2]
        tilt_source = float(np.arccos(np.clip(source_up, -1.0, 1.0)))
        tilt_target = float(np.arccos(np.clip(axis[2], -1.0, 1.0)))
        dof = self._source_dof
        speed = float(np.linalg.norm(self.data.qvel[dof : dof + 3]))
        released = not self._fingers_touch(self._source_id)
        hand_distance_m = float(np.linalg.norm(self.ee_pose()[:3] - source_pos))
        nested = (
            bottom_below_rim_m > 0.0
            and axis_offset_m < NEST_AXIS_TOLERANCE_M
            and bottom_below_rim_m < CUP_HEIGHT_M
        )
        upright = max(tilt_source, tilt_target) < UPRIGHT_TOLERANCE_RAD
        at_rest = speed < REST_SPEED_M_S
        return {
            "success": bool(
                nested and upright and at_rest and released and hand_distance_m > HAND_CLEAR_M
            ),
            "bottom_below_rim_m": bottom_below_rim_m,
            "axis_offset_m": axis_offset_m,
            "cup_tilt_rad": max(tilt_source, tilt_target),
            # which cup tilted: the carried one dropped on its side, or the other knocked over
            "moved_cup_tilt_rad": tilt_source,
            "target_cup_tilt_rad": tilt_target,
            "cup_speed_m_s": speed,
            "gripper_released": released,
            "hand_distance_m": hand_distance_m,
        }

    # ------------------------------------------------------------------ expert
    def make_expert(self, rng: np.random.Generator) -> SegmentExpert:
        speed = rng.uniform(0.8, 1.2)
        approach_m = rng.uniform(0.08, 0.12)
        release_m = rng.uniform(0.025, 0.035)  # source-cup bottom above the target's bottom
        carry_m = rng.uniform(0.10, 0.14)  # clearance of the cup bottom over the target rim

        def grasp_quat() -> np.ndarray:
            # Fingers close across the cup, the hand along the robot's bearing to it.
            cup = self.data.xpos[self._source_id]
            base = self.data.xpos[self.robot.base_body_id]
            return top_down_grasp_quat(np.arctan2(cup[1] - base[1], cup[0] - base[0]))

        def above_source() -> np.ndarray:
            cup = self.data.xpos[self._source_id]
            return np.concatenate([cup + [0, 0, GRASP_HEIGHT_M + approach_m], grasp_quat()])

        def at_source() -> np.ndarray:
            cup = self.data.xpos[self._source_id]
            return np.concatenate([cup + [0, 0, GRASP_HEIGHT_M], self.ee_pose()[3:]])

        def lifted() -> np.ndarray:
            pose = self.ee_pose().copy()
            pose[2] = TABLE_TOP_Z_M + CUP_HEIGHT_M + carry_m + GRASP_HEIGHT_M
            return pose

        def held_offset() -> np.ndarray:
            # Where the cup sits relative to the grasp site right now (world frame).
            return self.data.xpos[self._source_id] - self.ee_pose()[:3]

        def place_quat() -> np.ndarray:
            target = self.data.xpos[self._target_id]
            base = self.data.xpos[self.robot.base_body_id]
            return top_down_grasp_quat(np.arctan2(target[1] - base[1], target[0] - base[0]))

        def above_target() -> np.ndarray:
            target = self.data.xpos[self._target_id]
            site = target - held_offset()
            site[2] = self.ee_pose()[2]
            return np.concatenate([site, place_quat()])

        def into_target() -> np.ndarray:
            target = self.data.xpos[self._target_id]
            site = target - held_offset()
            site[2] = self.ee_pose()[2] - (
                self.data.xpos[self._source_id][2] - target[2] - release_m
            )
            return np.concatenate([site, self.ee_pose()[3:]])

        def retreat() -> np.ndarray:
            pose = self.ee_pose().copy()
            pose[2] += 0.08
            return pose

        s = speed
        start = self.ee_pose()
        raised = np.concatenate([start[:3], top_down_grasp_quat(0.0)])
        raised[2] = TABLE_TOP_Z_M + CUP_HEIGHT_M + rng.uniform(0.12, 0.16) + GRASP_HEIGHT_M
        segments = [
            *grasp_and_lift(raised, above_source, at_source, lifted, s, rng),
            Segment(above_target, 4.0 / s, name="turn to target"),
            Segment(None, rng.uniform(0.3, 0.6), name="pause"),
            Segment(above_target, 1.0 / s, name="align"),
            Segment(into_target, 1.5 / s, name="lower"),
            Segment(None, 0.8, gripper=0.0, name="release"),
            Segment(retreat, 1.2 / s, name="retreat"),
            Segment(start, 3.0 / s, name="return"),
            Segment(None, 1.0, name="wait"),
        ]
        return SegmentExpert(self, segments)

    # ------------------------------------------------------------------ state cases
    def state_cases(self) -> list[StateCase]:
        def put(env: StackCupEnv, height_m: float, offset_m: float) -> None:
            # The moved cup upright at `offset_m` beside / `height_m` above the target's bottom.
            env.set_robot_qpos({"base_x": -0.4})  # the hand well away from the cups
            pos = env.data.xpos[env._target_id] + np.array([offset_m, 0.0, height_m])
            env.set_free_joint_pose(SOURCE_CUP_FREE, pos, env.data.xquat[env._target_id])
            mujoco.mj_forward(env.model, env.data)

        def nested(env: StackCupEnv) -> None:
            put(env, 0.04, 0.0)
            mujoco.mj_step(env.model, env.data, nstep=500)  # drops in and settles

        def dropping(env: StackCupEnv) -> None:
            put(env, 0.04, 0.0)
            env.data.qvel[env._source_dof + 2] = -0.3  # still falling into the cup

        def on_rim(env: StackCupEnv) -> None:
            put(env, CUP_HEIGHT_M + 0.002, 0.03)
            mujoco.mj_step(env.model, env.data, nstep=500)  # comes to rest off-axis

        def hovering(env: StackCupEnv) -> None:
            put(env, CUP_HEIGHT_M + 0.02, 0.0)  # bottom 2 cm above the rim, as if held

        def beside(env: StackCupEnv) -> None:
            put(env, 0.0, 0.09)

        return [
            StateCase("nested and released", True, nested),
            StateCase("nested but still falling", False, dropping),
            StateCase("dropped on the rim, off-axis", False, on_rim),
            StateCase("hovering above the rim", False, hovering),
            StateCase("standing beside the target cup", False, beside),
        ]
