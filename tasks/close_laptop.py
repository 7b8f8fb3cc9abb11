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

from typing import Any

import mujoco
import numpy as np

from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop
from faf_sim.tasks._articulated import (
    TABLE_NEAR_EDGE_X_M,
    TABLE_TOP_Z_M,
    HingedPanelEnv,
    PanelSweep,
    PropLayout,
    attach_table,
    place_robot,
)

LAPTOP = "laptop"
LAPTOP_HINGE = "laptop_hinge"
LAPTOP_SCREEN_BODY = "laptop_screen"

LAPTOP_CENTER_X_M = TABLE_NEAR_EDGE_X_M + 0.22  # nominal, on the table
LAYOUT = PropLayout(
    body=LAPTOP,
    joint=LAPTOP_HINGE,
    pos_m=(LAPTOP_CENTER_X_M, 0.0, TABLE_TOP_Z_M),
    x_range_m=0.04,
    y_range_m=0.12,
    yaw_range_rad=np.deg2rad(15.0),
    open_range=(0.9, 1.9),
)

SCREEN_THICKNESS_M = 0.007
SWEEP = PanelSweep(
    noun="screen",
    length_m=0.22,  # hinge to top edge
    # Pointing straight down, the grasp site reaches only ~0.93 m, under a vertical screen's
    # top edge; tilted 27 deg it reaches 1.07 m.
    pitch_rad=1.1,
    along_range_m=(0.17, 0.19),
    behind_range_m=(0.03, 0.04),
    clearance_range_m=(0.02, 0.04),
)

CLOSED_RAD = 0.08
AT_REST_RAD_S = 0.01


@register_task("CloseLaptop", max_episode_steps=300)
class CloseLaptopEnv(HingedPanelEnv):
    """Close the laptop on the table (see the module docstring for the full spec)."""

    head_tilt_rad = -0.42
    prop_layout = LAYOUT
    panel_body = LAPTOP_SCREEN_BODY
    panel_thickness_m = SCREEN_THICKNESS_M
    prop_noun = "laptop"
    panel_sweep = SWEEP
    half_open_rad = 0.6
    closed_rad = CLOSED_RAD
    at_rest_rad_s = AT_REST_RAD_S

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_table(spec)
        attach_prop(spec, LAPTOP, pos=[LAPTOP_CENTER_X_M, 0, TABLE_TOP_Z_M])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self._place_prop(rng)
        place_robot(self, rng, TABLE_NEAR_EDGE_X_M, self.model.body_pos[self.prop.body_id][1])

    def instruction(self) -> str:
        return "Close the laptop"
