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

from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
from faf_sim.tasks._articulated import (
    FINGERTIP_OFFSET_M,
    StagedExpert,
    Wait,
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

SHELF = "shelf"
BIN_SLIDE = "shelf_storage_bin_slide"

SHELF_X_M = 1.3  # nominal place of the shelf's centre on the floor
SHELF_X_RANGE_M = 0.05
SHELF_Y_RANGE_M = 0.15
SHELF_YAW_RANGE_RAD = np.deg2rad(12.0)
OPEN_RANGE_M = (0.12, 0.28)
ROBOT_RIGHT_OF_SHELF_M = 0.3  # robot start to the shelf's left (+y), +-10 cm

# Bin front wall, in the shelf frame with the bin in: its face [m] and the pushing height.
FRONT_FACE_X_M = -0.188
FRONT_Z_M = 0.17
PUSH_Y_RANGE_M = 0.06
TOOL_PITCH_RAD = 0.7  # hand tilted down towards the low bin

CLOSED_M = 0.015
AT_REST_M_S = 0.01


@register_task("PushBinIntoShelf", max_episode_steps=300)
class PushBinIntoShelfEnv(FafEnv):
    """Push the storage bin into the shelf (see the module docstring)."""

    head_pan_rad = -0.35
    head_tilt_rad = -0.55

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_prop(spec, SHELF, pos=[SHELF_X_M, 0, 0])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        m = self.model
        self._shelf_id = m.body(SHELF).id
        self._shelf_geoms = body_geoms(m, self._shelf_id)
        self._slide_qpos = m.jnt_qposadr[m.joint(BIN_SLIDE).id]
        self._slide_dof = m.jnt_dofadr[m.joint(BIN_SLIDE).id]
        self.shelf_yaw_rad = rng.uniform(-SHELF_YAW_RANGE_RAD, SHELF_YAW_RANGE_RAD)
        m.body_pos[self._shelf_id] = [
            SHELF_X_M + rng.uniform(-SHELF_X_RANGE_M, SHELF_X_RANGE_M),
            rng.uniform(-SHELF_Y_RANGE_M, SHELF_Y_RANGE_M),
            0.0,
        ]
        m.body_quat[self._shelf_id] = yaw_quat(self.shelf_yaw_rad)
        self.open_m = rng.uniform(*OPEN_RANGE_M)
        self.data.qpos[self._slide_qpos] = self.open_m
        front_x_m = self._front_point(self.open_m, 0.15, 0.0)[0]
        front_x_m = min(front_x_m, self._front_point(self.open_m, -0.15, 0.0)[0])
        # The shelf stands to the robot's front-right, where the arm (on the left of the base)
        # does not hide the bin from the head camera.
        place_robot(self, rng, front_x_m, m.body_pos[self._shelf_id][1] + ROBOT_RIGHT_OF_SHELF_M)

    def instruction(self) -> str:
        return "Close drawer"

    def _evaluate(self) -> dict[str, Any]:
        opening = float(self.data.qpos[self._slide_qpos])
        speed = abs(float(self.data.qvel[self._slide_dof]))
        touching = robot_touches(self, self._shelf_geoms)
        return {
            "success": bool(opening < CLOSED_M and speed < AT_REST_M_S and not touching),
            "bin_out_m": opening,
            "bin_speed_m_s": speed,
            "robot_touches_shelf": bool(touching),
        }

    # ------------------------------------------------------------------ expert
    def _front_point(self, opening_m: float, y_m: float, out_m: float) -> np.ndarray:
        """World point on the bin front at `opening_m`, `y_m` along it, `out_m` in front."""
        R = mat_from_quat(self.model.body_quat[self._shelf_id])
        local = np.array([FRONT_FACE_X_M - opening_m - out_m, y_m, FRONT_Z_M])
        return self.model.body_pos[self._shelf_id] + R @ local

    def make_expert(self, rng: np.random.Generator) -> StagedExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)
        y = rng.uniform(-PUSH_Y_RANGE_M, PUSH_Y_RANGE_M)
        quat = hand_quat(self.shelf_yaw_rad + rng.uniform(-0.1, 0.1),
                         TOOL_PITCH_RAD + rng.uniform(-0.1, 0.1))
        approach = mat_from_quat(quat)[:, 2]

        def tip_pose(point: np.ndarray) -> np.ndarray:
            return np.concatenate([point - FINGERTIP_OFFSET_M * approach, quat])

        standoff = self._front_point(self.open_m, y, rng.uniform(0.08, 0.12))
        standoff[2] += rng.uniform(-0.01, 0.02)
        contact = self._front_point(self.open_m, y, 0.01)
        pushed = self._front_point(-rng.uniform(0.015, 0.025), y, 0.0)
        backed = self._front_point(0.0, y, rng.uniform(0.08, 0.12))
        push_s = max(2.5, (self.open_m + 0.02) / 0.07)
        expert = StagedExpert(self, [])
        expert._stages = [
            Segment(tip_pose(standoff), settled_drive_s(self, standoff) * slow, gripper=1.0,
                    name="reach the bin"),
            Wait(expert.ee_reached(0.015), 4.0, name="wait for the base"),
            Segment(tip_pose(contact), 1.0 * slow, name="touch the front"),
            Segment(tip_pose(pushed), push_s * slow, name="push the bin in"),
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
            quat = hand_quat(env.shelf_yaw_rad, TOOL_PITCH_RAD)
            approach = mat_from_quat(quat)[:, 2]
            tip = env._front_point(0.0, 0.0, -0.003)
            place_grasp_site_at(env, tip - FINGERTIP_OFFSET_M * approach, quat)

        return [
            StateCase("bin in its slot, hand away", True, set_opening(0.003)),
            StateCase("bin 1 cm short of its slot", False, set_opening(CLOSED_M + 0.01)),
            StateCase("bin half out", False, set_opening(0.14)),
            StateCase("bin in but the hand still on it", False, pressed_shut),
        ]
