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

from typing import Any

import numpy as np

from faf_sim.control.motion import Segment
from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.tasks._articulated import (
    TABLE_NEAR_EDGE_X_M,
    StagedExpert,
    TabletopDrawerEnv,
    Wait,
    chest_layout,
    hand_quat,
    joint_at,
    place_grasp_site_at,
    place_robot,
    robot_touches,
    settled_drive_s,
)

HANDLE_OUT_M = 0.025  # the handle sticks out this far from the front
GRASP_DEPTH_M = 0.022  # grasp site this far out from the front: the pads cover the handle

OPENED_M = 0.12


@register_task("OpenDrawer", max_episode_steps=300)
class OpenDrawerEnv(TabletopDrawerEnv):
    """Open the top drawer of the tabletop chest (see the module docstring)."""

    head_tilt_rad = -0.35
    prop_layout = chest_layout(open_range_m=(0.0, 0.01))  # shut or ajar

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self._place_prop(rng)
        place_robot(self, rng, TABLE_NEAR_EDGE_X_M, self.model.body_pos[self.prop.body_id][1])

    def instruction(self) -> str:
        return "Open top drawer"

    def _evaluate(self) -> dict[str, Any]:
        opening = self.prop.value(self.data)
        return {
            "success": bool(opening > OPENED_M),
            "drawer_opening_m": opening,
            "drawer_speed_m_s": float(self.data.qvel[self.prop.dof_adr]),
            "robot_touches_drawer": bool(robot_touches(self, self.prop.geom_ids)),
        }

    # ------------------------------------------------------------------ expert
    def make_expert(self, rng: np.random.Generator) -> StagedExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)
        # Hand pointing at the drawer, rolled so that the fingers close on the handle from
        # above and below.
        quat = hand_quat(self.prop_yaw_rad + rng.uniform(-0.05, 0.05), 0.0, np.pi / 2)
        y = rng.uniform(-0.01, 0.01)
        pull_m = rng.uniform(0.16, 0.19)
        ajar_m = self.open_at_reset
        standoff = self.front_point(ajar_m, y, GRASP_DEPTH_M + rng.uniform(0.08, 0.12))
        standoff[2] += rng.uniform(-0.005, 0.01)
        grasp = self.front_point(ajar_m, y, GRASP_DEPTH_M)
        pulled = self.front_point(pull_m, y, GRASP_DEPTH_M)
        released = self.front_point(pull_m, y, GRASP_DEPTH_M + 0.1)
        expert = StagedExpert(self)
        expert.plan(
            [
                Segment(
                    np.concatenate([standoff, quat]),
                    settled_drive_s(self, standoff) * slow,
                    gripper=0.0,
                    name="reach the handle",
                ),
                Wait(expert.ee_reached(0.01), 4.0, name="wait for the base"),
                Segment(np.concatenate([grasp, quat]), 1.5 * slow, name="slide onto the handle"),
                Wait(expert.ee_reached(0.006), 1.5, name="settle on the handle"),
                Segment(None, 1.0 * slow, gripper=1.0, name="grasp the handle"),
                Segment(None, rng.uniform(0.3, 0.6), name="let the grasp settle"),
                Segment(
                    np.concatenate([pulled, quat]), pull_m / 0.06 * slow, name="pull by backing up"
                ),
                Segment(None, 0.5, name="hold"),
                Segment(None, 1.0, gripper=0.0, name="release"),
                Segment(np.concatenate([released, quat]), 1.5, name="back off"),
            ]
        )
        return expert

    # ------------------------------------------------------------------ test states
    def state_cases(self) -> list[StateCase]:
        def grasped_shut(env: OpenDrawerEnv) -> None:
            env.prop.set(env.data, 0.0)
            quat = hand_quat(env.prop_yaw_rad, 0.0, np.pi / 2)
            place_grasp_site_at(env, env.front_point(0.0, 0.0, GRASP_DEPTH_M), quat, -0.3)

        return [
            StateCase("drawer pulled open", True, joint_at(0.15)),
            StateCase("drawer 1 cm short of the threshold", False, joint_at(OPENED_M - 0.01)),
            StateCase("drawer shut", False, joint_at(0.0)),
            StateCase("handle grasped, drawer still shut", False, grasped_shut),
        ]
