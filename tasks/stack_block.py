"""StackBlock: pick a block from the table, turn the base and stack it on a two-block tower.

Task description: a block lies on a table in front of the robot; a tower of two blocks stands
on a low stool on the floor to the robot's front-right, about 60-75 deg clockwise of the table
(the base turns 70-90 deg). The robot grasps the block top-down, turns its base to the tower
and sets the block precisely on its top block (4.5 cm cubes: a few degrees of base-turn
error misplace it).

Randomizations: the loose block's position on the table (x 0.48-0.64, y -0.26..-0.02 m) and
yaw (uniform); the stool's position (+-3 cm) and yaw (+-12 deg); the tower's place on the stool
(+-4 cm) and yaw (uniform), its upper block's offset (+-3 mm) and yaw (+-5 deg) on the lower
one; the robot's start (x, y +-3 cm, yaw +-3 deg).

Success conditions: the block rests on the tower's top block (centres within 1.5 cm
horizontally, 4.5 +-0.6 cm apart vertically, block level within 10 deg), the tower still
stands (upper block on the lower one, lower one on the stool, within the same tolerances), the
block at rest (< 3 cm/s, < 0.5 rad/s) and no finger touching it (released).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop
from faf_sim.tasks import _pick_place as pp

STOOL = "stool"
STOOL_TOP_Z_M = 0.4
STOOL_YAW_JITTER_RAD = np.deg2rad(12.0)
BLOCK = "block"
BLOCK_SIZE_M = 0.045
PICK_PREFIX = "pick_"
TOWER_PREFIXES = ("tower0_", "tower1_")  # bottom, top
PICK_RGBA = (0.85, 0.2, 0.2, 1.0)
TOWER_RGBA = ((0.2, 0.35, 0.85, 1.0), (0.95, 0.8, 0.15, 1.0))
TOWER_OFFSET_M = 0.04  # tower placement on the stool, +- [m]
TOWER_STACK_JITTER_M = 0.003
TOWER_STACK_YAW_RAD = np.deg2rad(5.0)
STACKED_XY_TOL_M = 0.015
STACKED_Z_TOL_M = 0.006
LEVEL_COS = float(np.cos(np.deg2rad(10.0)))
RELEASE_GAP_M = 0.003  # block bottom above the tower top when the hand opens [m]
GRASP_HEIGHT_M = BLOCK_SIZE_M / 2


@register_task("StackBlock", max_episode_steps=300)
class StackBlockEnv(pp.PickPlaceEnv):
    """Stack block (see the module docstring)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        model = self.model
        self._pick = pp.FreeBody(model, PICK_PREFIX + BLOCK, f"{PICK_PREFIX}{BLOCK}_free")
        self._tower = [pp.FreeBody(model, p + BLOCK, f"{p}{BLOCK}_free") for p in TOWER_PREFIXES]
        self._stool = model.body(STOOL).id
        self._fingers = pp.finger_geom_ids(model)

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        pp.attach_table(spec)
        attach_prop(spec, STOOL, [*pp.DEST_XY_M, 0.0])
        attach_prop(spec, BLOCK, [*pp.park_xy(0), 0.0], prefix=PICK_PREFIX, rgba=PICK_RGBA)
        for i, (prefix, rgba) in enumerate(zip(TOWER_PREFIXES, TOWER_RGBA)):
            attach_prop(spec, BLOCK, [*pp.park_xy(i + 1), 0.0], prefix=prefix, rgba=rgba)

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        model, data = self.model, self.data
        pp.start_robot(self, rng)
        stool_xy = np.asarray(pp.DEST_XY_M) + rng.uniform(-pp.DEST_JITTER_M, pp.DEST_JITTER_M, 2)
        # The stool is static (no joint): move its body in the model.
        model.body_pos[self._stool] = [*stool_xy, 0.0]
        model.body_quat[self._stool] = pp.yaw_quat(rng.uniform(-1, 1) * STOOL_YAW_JITTER_RAD)
        xy = pp.sample_separated_xy(rng, [0.03], pp.OBJECT_X_RANGE_M, pp.OBJECT_Y_RANGE_M)[0]
        self._pick.set_pose(data, [*xy, pp.TABLE_TOP_Z_M], pp.yaw_quat(rng.uniform(-np.pi, np.pi)))
        base_xy = stool_xy + rng.uniform(-TOWER_OFFSET_M, TOWER_OFFSET_M, 2)
        base_yaw = rng.uniform(-np.pi, np.pi)
        self._tower[0].set_pose(data, [*base_xy, STOOL_TOP_Z_M], pp.yaw_quat(base_yaw))
        top_xy = base_xy + rng.uniform(-TOWER_STACK_JITTER_M, TOWER_STACK_JITTER_M, 2)
        top_yaw = base_yaw + rng.uniform(-TOWER_STACK_YAW_RAD, TOWER_STACK_YAW_RAD)
        self._tower[1].set_pose(data, [*top_xy, STOOL_TOP_Z_M + BLOCK_SIZE_M], pp.yaw_quat(top_yaw))

    def instruction(self) -> str:
        return "Stack block"

    def _on_top(self, upper: pp.FreeBody, lower_pos: np.ndarray) -> bool:
        pos = upper.pos(self.data)
        dz = pos[2] - lower_pos[2]
        return bool(
            np.linalg.norm(pos[:2] - lower_pos[:2]) < STACKED_XY_TOL_M
            and abs(dz - BLOCK_SIZE_M) < STACKED_Z_TOL_M
            and upper.up_z(self.data) > LEVEL_COS
        )

    def carried_body(self) -> int:
        return self._pick.body_id

    def _evaluate(self) -> dict[str, Any]:
        data = self.data
        bottom, top = self._tower
        stool_top = np.array([*data.xpos[self._stool][:2], STOOL_TOP_Z_M - BLOCK_SIZE_M])
        bottom_pos = bottom.pos(data)
        tower_standing = (
            abs(bottom_pos[2] - STOOL_TOP_Z_M) < STACKED_Z_TOL_M
            and bottom.up_z(data) > LEVEL_COS
            and self._on_top(top, bottom_pos)
        )
        del stool_top
        stacked = self._on_top(self._pick, top.pos(data))
        at_rest = self._pick.at_rest(data)
        released = not self._pick.touches(self.model, data, self._fingers)
        return {
            "success": stacked and tower_standing and at_rest and released,
            "block_on_tower": stacked,
            "tower_standing": tower_standing,
            "block_at_rest": at_rest,
            "gripper_released": released,
        }

    def make_expert(self, rng: np.random.Generator) -> pp.PickPlaceExpert:
        block, top = self._pick, self._tower[1]

        def place_point() -> np.ndarray:
            pos = top.pos(self.data)
            return pos + [0.0, 0.0, BLOCK_SIZE_M + RELEASE_GAP_M + GRASP_HEIGHT_M]

        def place_yaw(turned_yaw: float) -> float:
            # Turn the held block square with the tower: its yaw relative to the hand is
            # known once held, and a cube repeats every quarter turn.
            offset = block.yaw(self.data) - pp.hand_yaw(self)
            wanted = top.yaw(self.data) - offset
            return turned_yaw + (wanted - turned_yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4

        spec = pp.PickPlaceSpec(
            grasp_point=lambda: block.pos(self.data) + [0.0, 0.0, GRASP_HEIGHT_M],
            grasp_yaw=lambda: block.yaw(self.data),
            pregrasp_gripper=pp.GRASPABLES["block"].pregrasp_gripper,
            place_point=place_point,
            place_clearance_m=0.06,
            place_jitter_m=0.002,
            place_yaw=place_yaw,
            held_xy=lambda: block.pos(self.data)[:2],
        )
        return pp.make_pick_place_expert(self, rng, spec)

    def state_cases(self) -> list[StateCase]:
        def put(dxy: tuple[float, float], dz: float, yaw: float = 0.0, topple: bool = False):
            def apply(env) -> None:
                top = env._tower[1]
                pos = top.pos(env.data) + [dxy[0], dxy[1], BLOCK_SIZE_M + dz]
                env._pick.set_pose(env.data, pos, pp.yaw_quat(top.yaw(env.data) + yaw))
                if topple:
                    bottom = env._tower[0].pos(env.data)
                    top.set_pose(env.data, bottom + [0.09, 0.0, 0.0], [1, 0, 0, 0])
                    env._pick.set_pose(env.data, bottom + [0.0, 0.09, 0.0], [1, 0, 0, 0])
                mujoco.mj_step(env.model, env.data, nstep=300)

            return apply

        return [
            StateCase("block_resting_on_tower", True, put((0.0, 0.0), 0.001)),
            StateCase("block_resting_on_tower_turned", True, put((0.004, -0.003), 0.001, yaw=0.3)),
            StateCase("block_overhanging_tower_edge", False, put((0.02, 0.0), 0.001)),
            StateCase("tower_knocked_over", False, put((0.0, 0.0), 0.0, topple=True)),
            StateCase("block_left_on_table", False, lambda env: None),
        ]
