"""CloseBox: close the hinged lid of a cardboard box on the floor, from a random opening angle.

Task description: an open cardboard box stands on the floor in front of the robot, its lid
hinged at the far top edge and standing open at a random angle. The robot drives up, brings
its closed hand over the lid's top edge and down behind the lid (on its outer side) at a
height set by the opening angle, sweeps the lid down along the hinge's arc until it lies on
the box, and lifts the hand away.

Randomizations: the lid's opening angle (0.5-1.45 rad, 29-83 deg), the box's place (x +-5 cm,
y +-15 cm) and yaw (+-15 deg), the robot's start (its base 0.5-1.0 m back from the box,
20-40 cm to the box's left so that the box is in view, yaw +-10 deg).

Success conditions: `cardboard_box_lid_hinge` below 0.08 rad (the lid's free edge within
~2.4 cm of shut), the lid at rest, and no robot geom touching the box.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
from faf_sim.tasks._articulated import (
    FINGERTIP_OFFSET_M,
    StagedExpert,
    Wait,
    body_geoms,
    path_segments,
    place_grasp_site_at,
    place_robot,
    robot_touches,
    settled_drive_s,
)

from faf_sim.control.motion import Segment
from faf_sim.control.rotations import (
    front_grasp_quat,
    mat_from_quat,
    top_down_grasp_quat,
    yaw_quat,
)
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop

BOX = "cardboard_box"
BOX_LID_HINGE = "cardboard_box_lid_hinge"
BOX_LID_BODY = "cardboard_box_lid"

BOX_X_M = 1.0  # nominal place of the box's centre on the floor
BOX_X_RANGE_M = 0.05
BOX_Y_RANGE_M = 0.15
BOX_YAW_RANGE_RAD = np.deg2rad(15.0)
BOX_HALF_DEPTH_M = 0.15
ROBOT_RIGHT_OF_BOX_M = 0.3  # robot start to the box's left (+y), +-10 cm
OPEN_RANGE_RAD = (0.5, 1.45)

LID_LENGTH_M = 0.3  # hinge to the free edge
LID_THICKNESS_M = 0.005
TOOL_PITCH_RAD = np.pi / 2  # the hand points straight down: the box is low

CLOSED_RAD = 0.08
AT_REST_RAD_S = 0.01


@register_task("CloseBox", max_episode_steps=300)
class CloseBoxEnv(FafEnv):
    """Close the cardboard box on the floor (see the module docstring for the full spec)."""

    head_pan_rad = -0.35
    head_tilt_rad = -0.7

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_prop(spec, BOX, pos=[BOX_X_M, 0, 0])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        m = self.model
        self._box_id = m.body(BOX).id
        self._box_geoms = body_geoms(m, self._box_id)
        self._hinge_qpos = m.jnt_qposadr[m.joint(BOX_LID_HINGE).id]
        self._hinge_dof = m.jnt_dofadr[m.joint(BOX_LID_HINGE).id]
        self.box_yaw_rad = rng.uniform(-BOX_YAW_RANGE_RAD, BOX_YAW_RANGE_RAD)
        x_m = BOX_X_M + rng.uniform(-BOX_X_RANGE_M, BOX_X_RANGE_M)
        m.body_pos[self._box_id] = [x_m, rng.uniform(-BOX_Y_RANGE_M, BOX_Y_RANGE_M), 0.0]
        m.body_quat[self._box_id] = yaw_quat(self.box_yaw_rad)
        self.open_rad = rng.uniform(*OPEN_RANGE_RAD)
        self.data.qpos[self._hinge_qpos] = self.open_rad
        front_x_m = x_m - BOX_HALF_DEPTH_M - LID_LENGTH_M * np.cos(OPEN_RANGE_RAD[0])
        # The box stands to the robot's front-right, where the arm (on the left of the base)
        # does not hide it from the head camera.
        place_robot(self, rng, front_x_m, m.body_pos[self._box_id][1] + ROBOT_RIGHT_OF_BOX_M)

    def instruction(self) -> str:
        return "Close the cardboard box"

    def _evaluate(self) -> dict[str, Any]:
        angle = float(self.data.qpos[self._hinge_qpos])
        speed = abs(float(self.data.qvel[self._hinge_dof]))
        touching = robot_touches(self, self._box_geoms)
        closed = angle < CLOSED_RAD
        return {
            "success": bool(closed and speed < AT_REST_RAD_S and not touching),
            "hinge_angle_rad": angle,
            "hinge_speed_rad_s": speed,
            "lid_closed": bool(closed),
            "robot_touches_box": bool(touching),
        }

    # ------------------------------------------------------------------ expert
    def _lid_point(self, angle_rad: float, along_m: float, out_m: float) -> np.ndarray:
        """World point `along_m` from the hinge on the lid's plane at `angle_rad`, `out_m`
        off its outer face."""
        hinge = self.data.xpos[self.model.body(BOX_LID_BODY).id]
        R = mat_from_quat(self.model.body_quat[self._box_id])
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        direction = np.array([-c, 0.0, s])
        normal = np.array([s, 0.0, c])
        return hinge + R @ (along_m * direction + (LID_THICKNESS_M + out_m) * normal)

    def _tool_quat(self, pitch_rad: float) -> np.ndarray:
        """Hand orientation facing away from the robot over the box, `pitch_rad` down."""
        return front_grasp_quat(self.box_yaw_rad, pitch_rad)

    def make_expert(self, rng: np.random.Generator) -> StagedExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)  # duration scale of this demonstration
        along = rng.uniform(0.18, 0.23)  # where on the lid the fingertips push
        push = rng.uniform(0.002, 0.005)  # how far the path finally runs into the lid
        behind_m = rng.uniform(0.04, 0.05)  # fingertips off the lid's outer face at the start
        start_rad = self.open_rad + rng.uniform(0.0, 0.05)
        end_rad = -0.02

        def tip_pose(point: np.ndarray, pitch_rad: float) -> np.ndarray:
            quat = self._tool_quat(pitch_rad)
            approach = mat_from_quat(quat)[:, 2]
            return np.concatenate([point - FINGERTIP_OFFSET_M * approach, quat])

        def sweep(s: float) -> np.ndarray:
            angle = start_rad + s * (end_rad - start_rad)
            out = behind_m * (1.0 - s) ** 2 - push * min(1.0, 4.0 * s)
            return tip_pose(self._lid_point(angle, along, out), TOOL_PITCH_RAD)

        ee = self.ee_pose()
        behind = self._lid_point(start_rad, along, behind_m)
        top = self._lid_point(self.open_rad, LID_LENGTH_M, behind_m)
        clear_z_m = top[2] + rng.uniform(0.06, 0.1)
        start_pitch = TOOL_PITCH_RAD
        above = np.array([behind[0] + rng.uniform(-0.01, 0.01),
                          behind[1] + rng.uniform(-0.02, 0.02), clear_z_m])
        raised = np.array([ee[0], ee[1], clear_z_m])
        drive_s = settled_drive_s(self, above)
        # Off the closed lid: up its normal and back towards the hinge, then away.
        rested = self._lid_point(0.0, along - 0.05, 0.03)
        expert = StagedExpert(self, [])
        expert._stages = [
            Segment(tip_pose(raised, start_pitch), 2.5 * slow, gripper=1.0, name="raise the hand"),
            Segment(tip_pose(above, start_pitch), drive_s * slow, name="reach over the lid"),
            Wait(expert.ee_reached(0.015), 4.0, name="wait for the base"),
            Segment(None, rng.uniform(0.2, 0.6), name="pause"),
            Segment(tip_pose(behind, start_pitch), 1.5 * slow, name="lower behind the lid"),
            Wait(expert.ee_reached(0.015), 2.0, name="settle behind the lid"),
            *path_segments(sweep, 5.0 * slow, self.control_dt, "sweep the lid shut"),
            Segment(tip_pose(rested, TOOL_PITCH_RAD), 1.0 * slow, name="ease off"),
            Segment(tip_pose(rested + [0, 0, 0.12], TOOL_PITCH_RAD), 1.2 * slow, name="lift away"),
            Segment(None, 1.0, name="hold"),
        ]
        return expert

    # ------------------------------------------------------------------ test states
    def state_cases(self) -> list[StateCase]:
        def set_angle(angle_rad: float) -> Callable[[FafEnv], None]:
            def apply(env: FafEnv) -> None:
                env.data.qpos[env._hinge_qpos] = angle_rad
                env.data.qvel[env._hinge_dof] = 0.0

            return apply

        def pressed_shut(env: FafEnv) -> None:
            # Closed, but the fingertips still rest on the lid.
            set_angle(0.0)(env)
            tip = env._lid_point(0.0, 0.15, -0.004)
            place_grasp_site_at(env, tip + [0, 0, FINGERTIP_OFFSET_M], top_down_grasp_quat(0.0))

        return [
            StateCase("lid shut, hand away", True, set_angle(0.01)),
            StateCase("lid 1 deg short of closed", False, set_angle(CLOSED_RAD + 0.02)),
            StateCase("lid half open", False, set_angle(0.7)),
            StateCase("lid shut but the hand still presses it", False, pressed_shut),
        ]


