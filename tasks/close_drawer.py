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

from typing import Any

import numpy as np

from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.tasks._articulated import (
    CHEST_Y_RANGE_M,
    TABLE_NEAR_EDGE_X_M,
    StagedExpert,
    TabletopDrawerEnv,
    chest_layout,
    hand_quat,
    joint_at,
    place_robot,
    pressed_front_case,
    push_front_expert,
)

PUSH_Y_RANGE_M = (0.07, 0.12)  # beside the 8 cm handle, either side

CLOSED_M = 0.01
AT_REST_M_S = 0.01


@register_task("CloseDrawer", max_episode_steps=300)
class CloseDrawerEnv(TabletopDrawerEnv):
    """Close the top drawer of the tabletop chest (see the module docstring)."""

    head_tilt_rad = -0.35
    prop_layout = chest_layout(open_range_m=(0.08, 0.2))

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self._place_prop(rng)
        front_x_m = self.front_point(self.open_at_reset, CHEST_Y_RANGE_M, 0.03)[0]
        chest_y_m = self.model.body_pos[self.prop.body_id][1]
        place_robot(self, rng, min(TABLE_NEAR_EDGE_X_M, front_x_m), chest_y_m)

    def instruction(self) -> str:
        return "Close top drawer"

    def _evaluate(self) -> dict[str, Any]:
        shut = self.shut_check(CLOSED_M, AT_REST_M_S)
        return {
            "success": shut.success,
            "drawer_opening_m": shut.value,
            "drawer_speed_m_s": shut.speed,
            "robot_touches_drawer": shut.touching,
        }

    def make_expert(self, rng: np.random.Generator) -> StagedExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)
        side = rng.choice([-1.0, 1.0])
        y = side * rng.uniform(*PUSH_Y_RANGE_M)
        quat = hand_quat(self.prop_yaw_rad + rng.uniform(-0.1, 0.1), rng.uniform(0.0, 0.2))
        names = ("reach the drawer", "push the drawer shut")
        return push_front_expert(self, rng, slow, y, quat, min_push_s=2.0, names=names)

    def state_cases(self) -> list[StateCase]:
        return [
            StateCase("drawer shut, hand away", True, joint_at(0.002)),
            StateCase("drawer 1 cm short of shut", False, joint_at(CLOSED_M + 0.01)),
            StateCase("drawer half open", False, joint_at(0.1)),
            StateCase("drawer shut but the hand still on it", False, pressed_front_case(0.09)),
        ]
