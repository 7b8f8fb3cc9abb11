"""CloseDrawer: push an open tabletop drawer shut.

Task description: a small chest of drawers stands on a dining table with its top drawer pulled
open towards the robot. The robot drives up to the table, brings its closed hand, pointing
forward, against the drawer's front beside the handle, pushes the drawer in along its slide
and backs the hand off.

Randomizations: how far the top drawer is open (8-20 cm of its 20 cm travel), the chest's
place on the table (x +-4 cm, y +-12 cm) and yaw (+-15 deg), the side of the handle the hand
pushes on and the robot's start (its base 0.5-1.0 m back from the table or the drawer,
y +-10 cm, yaw +-10 deg).

Success conditions: `tabletop_drawer_slide` below 1 cm (closed), the drawer at rest and no
robot geom touching the chest (the hand has let go of it).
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
    hand_quat,
    place_grasp_site_at,
    place_robot,
    robot_touches,
    settled_drive_s,
)

from faf_sim.control.motion import Segment
from faf_sim.control.rotations import mat_from_quat, yaw_quat
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop

DRAWER = "tabletop_drawer"
DRAWER_SLIDE = "tabletop_drawer_slide"

CHEST_CENTER_X_M = TABLE_NEAR_EDGE_X_M + 0.2  # nominal; the chest's front is 4 cm in
CHEST_X_RANGE_M = 0.04
CHEST_Y_RANGE_M = 0.12
CHEST_YAW_RANGE_RAD = np.deg2rad(15.0)
OPEN_RANGE_M = (0.08, 0.2)

# Top drawer front, in the chest frame at slide 0: its face [m] and the pushing height.
FRONT_FACE_X_M = -0.162
FRONT_Z_M = 0.1475
PUSH_Y_RANGE_M = (0.07, 0.12)  # beside the 8 cm handle, either side

CLOSED_M = 0.01
AT_REST_M_S = 0.01


@register_task("CloseDrawer", max_episode_steps=300)
class CloseDrawerEnv(FafEnv):
    """Close the top drawer of the tabletop chest (see the module docstring)."""

    head_tilt_rad = -0.35

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_table(spec)
        attach_prop(spec, DRAWER, pos=[CHEST_CENTER_X_M, 0, TABLE_TOP_Z_M])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        m = self.model
        self._chest_id = m.body(DRAWER).id
        self._chest_geoms = body_geoms(m, self._chest_id)
        self._slide_qpos = m.jnt_qposadr[m.joint(DRAWER_SLIDE).id]
        self._slide_dof = m.jnt_dofadr[m.joint(DRAWER_SLIDE).id]
        self.chest_yaw_rad = rng.uniform(-CHEST_YAW_RANGE_RAD, CHEST_YAW_RANGE_RAD)
        m.body_pos[self._chest_id] = [
            CHEST_CENTER_X_M + rng.uniform(-CHEST_X_RANGE_M, CHEST_X_RANGE_M),
            rng.uniform(-CHEST_Y_RANGE_M, CHEST_Y_RANGE_M),
            TABLE_TOP_Z_M,
        ]
        m.body_quat[self._chest_id] = yaw_quat(self.chest_yaw_rad)
        self.open_m = rng.uniform(*OPEN_RANGE_M)
        self.data.qpos[self._slide_qpos] = self.open_m
        front_x_m = self._front_point(self.open_m, CHEST_Y_RANGE_M, 0.03)[0]
        place_robot(self, rng, min(TABLE_NEAR_EDGE_X_M, front_x_m), m.body_pos[self._chest_id][1])

    def instruction(self) -> str:
        return "Close top drawer"

    def _evaluate(self) -> dict[str, Any]:
        opening = float(self.data.qpos[self._slide_qpos])
        speed = abs(float(self.data.qvel[self._slide_dof]))
        touching = robot_touches(self, self._chest_geoms)
        return {
            "success": bool(opening < CLOSED_M and speed < AT_REST_M_S and not touching),
            "drawer_opening_m": opening,
            "drawer_speed_m_s": speed,
            "robot_touches_drawer": bool(touching),
        }

    # ------------------------------------------------------------------ expert
    def _front_point(self, opening_m: float, y_m: float, out_m: float) -> np.ndarray:
        """World point on the drawer front at `opening_m`, `y_m` along it, `out_m` in front."""
        R = mat_from_quat(self.model.body_quat[self._chest_id])
        local = np.array([FRONT_FACE_X_M - opening_m - out_m, y_m, FRONT_Z_M])
        return self.model.body_pos[self._chest_id] + R @ local

    def make_expert(self, rng: np.random.Generator) -> StagedExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)
        side = rng.choice([-1.0, 1.0])
        y = side * rng.uniform(*PUSH_Y_RANGE_M)
        quat = hand_quat(self.chest_yaw_rad + rng.uniform(-0.1, 0.1), rng.uniform(0.0, 0.2))
        approach = mat_from_quat(quat)[:, 2]

        def tip_pose(point: np.ndarray) -> np.ndarray:
            return np.concatenate([point - FINGERTIP_OFFSET_M * approach, quat])

        standoff = self._front_point(self.open_m, y, rng.uniform(0.08, 0.12))
        standoff[2] += rng.uniform(-0.01, 0.02)
        contact = self._front_point(self.open_m, y, 0.01)
        pushed = self._front_point(-rng.uniform(0.015, 0.025), y, 0.0)
        backed = self._front_point(0.0, y, rng.uniform(0.08, 0.12))
        push_s = max(2.0, (self.open_m + 0.02) / 0.07)
        expert = StagedExpert(self, [])
        expert._stages = [
            Segment(tip_pose(standoff), settled_drive_s(self, standoff) * slow, gripper=1.0,
                    name="reach the drawer"),
            Wait(expert.ee_reached(0.015), 4.0, name="wait for the base"),
            Segment(tip_pose(contact), 1.0 * slow, name="touch the front"),
            Segment(tip_pose(pushed), push_s * slow, name="push the drawer shut"),
            Segment(None, rng.uniform(0.2, 0.5), name="pause"),
            Segment(tip_pose(backed), 1.5 * slow, name="back off"),
            Segment(None, 1.0, name="hold"),
        ]
        return expert

    # ------------------------------------------------------------------ test states
    def state_cases(self) -> list[StateCase]:
        def set_opening(opening_m: float) -> Callable[[FafEnv], None]:
            def apply(env: FafEnv) -> None:
                env.data.qpos[env._slide_qpos] = opening_m
                env.data.qvel[env._slide_dof] = 0.0

            return apply

        def pressed_shut(env: FafEnv) -> None:
            set_opening(0.0)(env)
            quat = hand_quat(env.chest_yaw_rad)
            approach = mat_from_quat(quat)[:, 2]
            tip = env._front_point(0.0, 0.09, -0.003)
            place_grasp_site_at(env, tip - FINGERTIP_OFFSET_M * approach, quat)

        return [
            StateCase("drawer shut, hand away", True, set_opening(0.002)),
            StateCase("drawer 1 cm short of shut", False, set_opening(CLOSED_M + 0.01)),
            StateCase("drawer half open", False, set_opening(0.1)),
            StateCase("drawer shut but the hand still on it", False, pressed_shut),
        ]
