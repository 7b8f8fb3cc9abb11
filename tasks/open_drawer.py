"""OpenDrawer: grasp the small handle of a tabletop drawer and pull the drawer open.

Task description: a small chest of drawers stands shut on a dining table. The robot drives up
to the table, grasps the top drawer's small handle from the front with the fingers closing
vertically on it, and pulls the drawer out along its slide by backing the base up.

Randomizations: the chest's place on the table (x +-4 cm, y +-12 cm) and yaw (+-15 deg), how
far the drawer starts ajar (0-1 cm), the robot's start (its base 0.5-1.0 m back from the
table, y +-10 cm, yaw +-10 deg).

Success conditions: `tabletop_drawer_slide` past 12 cm (of its 20 cm travel).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
from faf_sim.tasks._articulated import (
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
AJAR_RANGE_M = (0.0, 0.01)

# Top drawer front, in the chest frame at slide 0: its face [m] and the pushing height.
FRONT_FACE_X_M = -0.162
FRONT_Z_M = 0.1475
HANDLE_OUT_M = 0.025  # the handle sticks out this far from the front
GRASP_DEPTH_M = 0.022  # grasp site this far out from the front: the pads cover the handle

OPENED_M = 0.12


@register_task("OpenDrawer", max_episode_steps=300)
class OpenDrawerEnv(FafEnv):
    """Open the top drawer of the tabletop chest (see the module docstring)."""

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
        self.open_m = rng.uniform(*AJAR_RANGE_M)
        self.data.qpos[self._slide_qpos] = self.open_m
        place_robot(self, rng, TABLE_NEAR_EDGE_X_M, m.body_pos[self._chest_id][1])

    def instruction(self) -> str:
        return "Open top drawer"

    def _evaluate(self) -> dict[str, Any]:
        opening = float(self.data.qpos[self._slide_qpos])
        return {
            "success": bool(opening > OPENED_M),
            "drawer_opening_m": opening,
            "drawer_speed_m_s": float(self.data.qvel[self._slide_dof]),
            "robot_touches_drawer": bool(robot_touches(self, self._chest_geoms)),
        }

    # ------------------------------------------------------------------ expert
    def _front_point(self, opening_m: float, y_m: float, out_m: float) -> np.ndarray:
        """World point on the drawer front at `opening_m`, `y_m` along it, `out_m` in front."""
        R = mat_from_quat(self.model.body_quat[self._chest_id])
        local = np.array([FRONT_FACE_X_M - opening_m - out_m, y_m, FRONT_Z_M])
        return self.model.body_pos[self._chest_id] + R @ local

    def make_expert(self, rng: np.random.Generator) -> StagedExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)
        # Hand pointing at the drawer, rolled so that the fingers close on the handle from
        # above and below.
        quat = hand_quat(self.chest_yaw_rad + rng.uniform(-0.05, 0.05), 0.0, np.pi / 2)
        y = rng.uniform(-0.01, 0.01)
        pull_m = rng.uniform(0.16, 0.19)
        standoff = self._front_point(self.open_m, y, GRASP_DEPTH_M + rng.uniform(0.08, 0.12))
        standoff[2] += rng.uniform(-0.005, 0.01)
        grasp = self._front_point(self.open_m, y, GRASP_DEPTH_M)
        pulled = self._front_point(pull_m, y, GRASP_DEPTH_M)
        released = self._front_point(pull_m, y, GRASP_DEPTH_M + 0.1)
        expert = StagedExpert(self, [])
        expert._stages = [
            Segment(np.concatenate([standoff, quat]), settled_drive_s(self, standoff) * slow,
                    gripper=0.0, name="reach the handle"),
            Wait(expert.ee_reached(0.01), 4.0, name="wait for the base"),
            Segment(np.concatenate([grasp, quat]), 1.5 * slow, name="slide onto the handle"),
            Wait(expert.ee_reached(0.006), 1.5, name="settle on the handle"),
            Segment(None, 1.0 * slow, gripper=1.0, name="grasp the handle"),
            Segment(None, rng.uniform(0.3, 0.6), name="let the grasp settle"),
            Segment(np.concatenate([pulled, quat]), pull_m / 0.06 * slow,
                    name="pull by backing up"),
            Segment(None, 0.5, name="hold"),
            Segment(None, 1.0, gripper=0.0, name="release"),
            Segment(np.concatenate([released, quat]), 1.5, name="back off"),
        ]
        return expert

    # ------------------------------------------------------------------ test states
    def state_cases(self) -> list[StateCase]:
        def set_opening(opening_m: float) -> Callable[[FafEnv], None]:
            def apply(env: FafEnv) -> None:
                env.data.qpos[env._slide_qpos] = opening_m
                env.data.qvel[env._slide_dof] = 0.0

            return apply

        def grasped_shut(env: FafEnv) -> None:
            set_opening(0.0)(env)
            quat = hand_quat(env.chest_yaw_rad, 0.0, np.pi / 2)
            place_grasp_site_at(env, env._front_point(0.0, 0.0, GRASP_DEPTH_M), quat, -0.3)

        return [
            StateCase("drawer pulled open", True, set_opening(0.15)),
            StateCase("drawer 1 cm short of the threshold", False, set_opening(OPENED_M - 0.01)),
            StateCase("drawer shut", False, set_opening(0.0)),
            StateCase("handle grasped, drawer still shut", False, grasped_shut),
        ]
