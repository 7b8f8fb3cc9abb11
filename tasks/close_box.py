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

from typing import Any

import mujoco
import numpy as np

from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop
from faf_sim.tasks._articulated import (
    HingedPanelEnv,
    PanelSweep,
    PropLayout,
    place_robot,
)

BOX = "cardboard_box"
BOX_LID_HINGE = "cardboard_box_lid_hinge"
BOX_LID_BODY = "cardboard_box_lid"

BOX_X_M = 1.0  # nominal place of the box's centre on the floor
BOX_HALF_DEPTH_M = 0.15
ROBOT_RIGHT_OF_BOX_M = 0.3  # robot start to the box's left (+y), +-10 cm
OPEN_RANGE_RAD = (0.5, 1.45)
LAYOUT = PropLayout(
    body=BOX,
    joint=BOX_LID_HINGE,
    pos_m=(BOX_X_M, 0.0, 0.0),
    x_range_m=0.05,
    y_range_m=0.15,
    yaw_range_rad=np.deg2rad(15.0),
    open_range=OPEN_RANGE_RAD,
)

LID_LENGTH_M = 0.3  # hinge to the free edge
LID_THICKNESS_M = 0.005
SWEEP = PanelSweep(
    noun="lid",
    length_m=LID_LENGTH_M,
    pitch_rad=np.pi / 2,  # the hand points straight down: the box is low
    along_range_m=(0.18, 0.23),
    behind_range_m=(0.04, 0.05),
    clearance_range_m=(0.06, 0.1),
)

CLOSED_RAD = 0.08
AT_REST_RAD_S = 0.01


@register_task("CloseBox", max_episode_steps=300)
class CloseBoxEnv(HingedPanelEnv):
    """Close the cardboard box on the floor (see the module docstring for the full spec)."""

    head_pan_rad = -0.35
    head_tilt_rad = -0.7
    prop_layout = LAYOUT
    panel_body = BOX_LID_BODY
    panel_thickness_m = LID_THICKNESS_M
    prop_noun = "box"
    panel_sweep = SWEEP
    half_open_rad = 0.7
    closed_rad = CLOSED_RAD
    at_rest_rad_s = AT_REST_RAD_S

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_prop(spec, BOX, pos=[BOX_X_M, 0, 0])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self._place_prop(rng)
        box_pos = self.model.body_pos[self.prop.body_id]
        front_x_m = box_pos[0] - BOX_HALF_DEPTH_M - LID_LENGTH_M * np.cos(OPEN_RANGE_RAD[0])
        # The box stands to the robot's front-right, where the arm (on the left of the base)
        # does not hide it from the head camera.
        place_robot(self, rng, front_x_m, box_pos[1] + ROBOT_RIGHT_OF_BOX_M)

    def instruction(self) -> str:
        return "Close the cardboard box"
