"""CloseLaptop: close an open laptop's hinged screen, from a random opening angle.

Task description: a laptop stands open on a dining table in front of the robot. The robot
drives up to the table, reaches over the screen's top edge, sweeps the closed gripper down
behind the screen along the hinge's arc until the screen lies on the keyboard, and lifts away.

Randomizations: the screen's opening angle (0.9-1.9 rad, i.e. leaning towards the robot or
past vertical), the laptop's place on the table (x +-4 cm, y +-12 cm) and yaw (+-15 deg), the
robot's start (its base 0.5-1.0 m back from the table's edge, y +-10 cm, yaw +-10 deg).

Success conditions: `laptop_hinge` below 0.08 rad (the screen's top edge within ~1.7 cm of
the keyboard), the hinge at rest, and no robot geom touching the laptop (the screen stays shut
by itself, not because the hand holds it down).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
from faf_sim.tasks._articulated import (
    FINGERTIP_OFFSET_M,
    TABLE_NEAR_EDGE_X_M,
    TABLE_TOP_Z_M,
    StagedExpert,
    Wait,
    attach_table,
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

LAPTOP = "laptop"
LAPTOP_HINGE = "laptop_hinge"
LAPTOP_SCREEN_BODY = "laptop_screen"

LAPTOP_CENTER_X_M = TABLE_NEAR_EDGE_X_M + 0.22  # nominal, on the table
LAPTOP_X_RANGE_M = 0.04
LAPTOP_Y_RANGE_M = 0.12
LAPTOP_YAW_RANGE_RAD = np.deg2rad(15.0)
OPEN_RANGE_RAD = (0.9, 1.9)

SCREEN_LENGTH_M = 0.22  # hinge to top edge
SCREEN_THICKNESS_M = 0.007

# Hand pitch below horizontal while sweeping [rad]: pointing straight down, the grasp site
# reaches only ~0.93 m, under a vertical screen's top edge; tilted 27 deg it reaches 1.07 m.
TOOL_PITCH_RAD = 1.1

CLOSED_RAD = 0.08
AT_REST_RAD_S = 0.01


@register_task("CloseLaptop", max_episode_steps=300)
class CloseLaptopEnv(FafEnv):
    """Close the laptop on the table (see the module docstring for the full spec)."""

    head_tilt_rad = -0.42

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_table(spec)
        attach_prop(spec, LAPTOP, pos=[LAPTOP_CENTER_X_M, 0, TABLE_TOP_Z_M])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        m = self.model
        self._laptop_id = m.body(LAPTOP).id
        self._laptop_geoms = body_geoms(m, self._laptop_id)
        self._hinge_qpos = m.jnt_qposadr[m.joint(LAPTOP_HINGE).id]
        self._hinge_dof = m.jnt_dofadr[m.joint(LAPTOP_HINGE).id]
        self.laptop_yaw_rad = rng.uniform(-LAPTOP_YAW_RANGE_RAD, LAPTOP_YAW_RANGE_RAD)
        m.body_pos[self._laptop_id] = [
            LAPTOP_CENTER_X_M + rng.uniform(-LAPTOP_X_RANGE_M, LAPTOP_X_RANGE_M),
            rng.uniform(-LAPTOP_Y_RANGE_M, LAPTOP_Y_RANGE_M),
            TABLE_TOP_Z_M,
        ]
        m.body_quat[self._laptop_id] = yaw_quat(self.laptop_yaw_rad)
        self.open_rad = rng.uniform(*OPEN_RANGE_RAD)
        self.data.qpos[self._hinge_qpos] = self.open_rad
        place_robot(self, rng, TABLE_NEAR_EDGE_X_M, m.body_pos[self._laptop_id][1])

    def instruction(self) -> str:
        return "Close the laptop"

    def _evaluate(self) -> dict[str, Any]:
        angle = float(self.data.qpos[self._hinge_qpos])
        speed = abs(float(self.data.qvel[self._hinge_dof]))
        touching = robot_touches(self, self._laptop_geoms)
        closed = angle < CLOSED_RAD
        return {
            "success": bool(closed and speed < AT_REST_RAD_S and not touching),
            "hinge_angle_rad": angle,
            "hinge_speed_rad_s": speed,
            "screen_closed": bool(closed),
            "robot_touches_laptop": bool(touching),
        }

    # ------------------------------------------------------------------ expert
    def _screen_point(self, angle_rad: float, along_m: float, out_m: float) -> np.ndarray:
        """World point `along_m` from the hinge on the screen's plane at `angle_rad`, `out_m`
        off its back face (the side away from the keyboard)."""
        hinge = self.data.xpos[self.model.body(LAPTOP_SCREEN_BODY).id]
        R = mat_from_quat(self.model.body_quat[self._laptop_id])
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        direction = np.array([-c, 0.0, s])
        normal = np.array([s, 0.0, c])
        return hinge + R @ (along_m * direction + (SCREEN_THICKNESS_M + out_m) * normal)

    def _tool_quat(self, pitch_rad: float) -> np.ndarray:
        """Hand orientation pointing away from the robot over the laptop, `pitch_rad` down."""
        return front_grasp_quat(self.laptop_yaw_rad, pitch_rad)

    def make_expert(self, rng: np.random.Generator) -> StagedExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)  # duration scale of this demonstration
        along = rng.uniform(0.17, 0.19)  # where on the screen the fingertips push
        push = rng.uniform(0.002, 0.005)  # how far the path finally runs into the screen
        behind_m = rng.uniform(0.03, 0.04)  # fingertips behind the screen's back at the start
        start_rad = self.open_rad + rng.uniform(0.0, 0.05)
        end_rad = -0.02

        def tip_pose(point: np.ndarray, pitch_rad: float) -> np.ndarray:
            quat = self._tool_quat(pitch_rad)
            approach = mat_from_quat(quat)[:, 2]
            return np.concatenate([point - FINGERTIP_OFFSET_M * approach, quat])

        def sweep(s: float) -> np.ndarray:
            angle = start_rad + s * (end_rad - start_rad)
            out = behind_m * (1.0 - s) ** 2 - push * min(1.0, 4.0 * s)
            return tip_pose(self._screen_point(angle, along, out), TOOL_PITCH_RAD)

        ee = self.ee_pose()
        behind = self._screen_point(start_rad, along, behind_m)
        top = self._screen_point(self.open_rad, SCREEN_LENGTH_M, behind_m)
        clear_z_m = top[2] + rng.uniform(0.02, 0.04)
        start_pitch = TOOL_PITCH_RAD
        above = np.array([behind[0] + rng.uniform(-0.01, 0.01),
                          behind[1] + rng.uniform(-0.02, 0.02), clear_z_m])
        raised = np.array([ee[0], ee[1], clear_z_m])
        drive_s = settled_drive_s(self, above)
        # Off the closed screen: up its normal and back towards the hinge, then away.
        rested = self._screen_point(0.0, along - 0.05, 0.03)
        expert = StagedExpert(self, [])
        expert._stages = [
            Segment(tip_pose(raised, start_pitch), 2.5 * slow, gripper=1.0, name="raise the hand"),
            Segment(tip_pose(above, start_pitch), drive_s * slow, name="reach over the screen"),
            Wait(expert.ee_reached(0.015), 4.0, name="wait for the base"),
            Segment(None, rng.uniform(0.2, 0.6), name="pause"),
            Segment(tip_pose(behind, start_pitch), 1.5 * slow, name="lower behind the screen"),
            Wait(expert.ee_reached(0.015), 2.0, name="settle behind the screen"),
            *path_segments(sweep, 5.0 * slow, self.control_dt, "sweep the screen shut"),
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
            # Closed, but the fingertips still rest on the screen's back.
            set_angle(0.0)(env)
            tip = env._screen_point(0.0, 0.15, -0.004)
            place_grasp_site_at(env, tip + [0, 0, FINGERTIP_OFFSET_M], top_down_grasp_quat(0.0))

        return [
            StateCase("screen shut, hand away", True, set_angle(0.01)),
            StateCase("screen 1 deg short of closed", False, set_angle(CLOSED_RAD + 0.02)),
            StateCase("screen half open", False, set_angle(0.6)),
            StateCase("screen shut but the hand still presses it", False, pressed_shut),
        ]


