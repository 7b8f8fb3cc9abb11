"""PushBinIntoShelf: push a drawer-like storage bin back into its shelf slot.

Task description: a storage bin sticks out of the bottom slot of a shelf standing on the
floor. The robot drives up to it, brings its closed hand, pointing forward and tilted down,
against the bin's front wall and pushes the bin into the slot by driving its base forward,
then backs the hand off.

Randomizations: how far the bin sticks out (12-28 cm of its 28 cm travel), the shelf's place
(x +-5 cm, y +-15 cm) and yaw (+-12 deg), the pushing point on the bin's front and the robot's
start (its base 0.5-1.0 m back from the bin, 20-40 cm to the shelf's left so that the bin
is in view, yaw +-10 deg).

Success conditions: `shelf_storage_bin_slide` below 1.5 cm (the bin in its slot), the bin at
rest and no robot geom touching the shelf or bin.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop
from faf_sim.tasks._articulated import (
    PropLayout,
    SlidingFrontEnv,
    StagedExpert,
    hand_quat,
    joint_at,
    place_robot,
    pressed_front_case,
    push_front_expert,
)

SHELF = "shelf"
BIN_SLIDE = "shelf_storage_bin_slide"

SHELF_X_M = 1.3  # nominal place of the shelf's centre on the floor
LAYOUT = PropLayout(
    body=SHELF,
    joint=BIN_SLIDE,
    pos_m=(SHELF_X_M, 0.0, 0.0),
    x_range_m=0.05,
    y_range_m=0.15,
    yaw_range_rad=np.deg2rad(12.0),
    open_range=(0.12, 0.28),
)
ROBOT_RIGHT_OF_SHELF_M = 0.3  # robot start to the shelf's left (+y), +-10 cm

# Bin front wall, in the shelf frame with the bin in: its face [m] and the pushing height.
FRONT_FACE_X_M = -0.188
FRONT_Z_M = 0.17
PUSH_Y_RANGE_M = 0.06
TOOL_PITCH_RAD = 0.7  # hand tilted down towards the low bin

CLOSED_M = 0.015
AT_REST_M_S = 0.01


@register_task("PushBinIntoShelf", max_episode_steps=300)
class PushBinIntoShelfEnv(SlidingFrontEnv):
    """Push the storage bin into the shelf (see the module docstring)."""

    head_pan_rad = -0.35
    head_tilt_rad = -0.55
    prop_layout = LAYOUT
    front_face_x_m = FRONT_FACE_X_M
    front_z_m = FRONT_Z_M

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_prop(spec, SHELF, pos=[SHELF_X_M, 0, 0])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self._place_prop(rng)
        front_x_m = self.front_point(self.open_at_reset, 0.15, 0.0)[0]
        front_x_m = min(front_x_m, self.front_point(self.open_at_reset, -0.15, 0.0)[0])
        # The shelf stands to the robot's front-right, where the arm (on the left of the base)
        # does not hide the bin from the head camera.
        shelf_y_m = self.model.body_pos[self.prop.body_id][1]
        place_robot(self, rng, front_x_m, shelf_y_m + ROBOT_RIGHT_OF_SHELF_M)

    def instruction(self) -> str:
        return "Close drawer"

    def _evaluate(self) -> dict[str, Any]:
        shut = self.shut_check(CLOSED_M, AT_REST_M_S)
        return {
            "success": shut.success,
            "bin_out_m": shut.value,
            "bin_speed_m_s": shut.speed,
            "robot_touches_shelf": shut.touching,
        }

    def make_expert(self, rng: np.random.Generator) -> StagedExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)
        y = rng.uniform(-PUSH_Y_RANGE_M, PUSH_Y_RANGE_M)
        quat = hand_quat(
            self.prop_yaw_rad + rng.uniform(-0.1, 0.1), TOOL_PITCH_RAD + rng.uniform(-0.1, 0.1)
        )
        names = ("reach the bin", "push the bin in")
        return push_front_expert(self, rng, slow, y, quat, min_push_s=2.5, names=names)

    def state_cases(self) -> list[StateCase]:
        return [
            StateCase("bin in its slot, hand away", True, joint_at(0.003)),
            StateCase("bin 1 cm short of its slot", False, joint_at(CLOSED_M + 0.01)),
            StateCase("bin half out", False, joint_at(0.14)),
            StateCase(
                "bin in but the hand still on it", False, pressed_front_case(0.0, TOOL_PITCH_RAD)
            ),
        ]
