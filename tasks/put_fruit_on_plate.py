"""PutFruitOnPlate: pick the named fruit from the table, turn the base and set it on a plate
that already holds another fruit, without knocking that one off.

Task description: fruits lie on a table in front of the robot; a plate with one fruit on it
stands on a low stool on the floor to the robot's front-right, about 60-75 deg clockwise of the
table. The robot grasps the named fruit top-down, turns its base to the plate and sets the
fruit down on the free half of the plate.

Randomizations: which of {apple, orange, lemon} is the target, which is already on the plate
(at 4.5 cm from its centre, in a random direction) and which is a distractor on the table; the
table fruits' positions and yaws; the stool's position (+-3 cm) and yaw (+-12 deg); the plate's
place on the stool (+-3 cm) and yaw; the robot's start (x, y +-3 cm, yaw +-3 deg).

Success conditions: the fruit rests on the plate (touching it, its centre within the plate's
11 cm rim radius horizontally and above the plate's base), the fruit that was on the plate is
still on it (same test), the plate still on the stool, the fruit at rest (< 3 cm/s,
< 0.5 rad/s) and no finger touching it (released).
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
PLATE = "plate"
PLATE_FREE = "plate_free"
PLATE_SURFACE_Z_M = 0.009  # above the plate's bottom
PLATE_RIM_RADIUS_M = 0.11
PLATE_OFFSET_M = 0.03
FRUITS = ("apple", "orange", "lemon")
ON_PLATE_OFFSET_M = 0.045  # the resting fruit's and the placed fruit's distance from the centre
RELEASE_GAP_M = 0.012  # fruit bottom above the plate surface when the hand opens [m]


@register_task("PutFruitOnPlate", max_episode_steps=300)
class PutFruitOnPlateEnv(pp.PickPlaceEnv):
    """Put <fruit> on the plate (see the module docstring)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        model = self.model
        self._fruits = {n: pp.FreeBody(model, n, f"{n}_free") for n in FRUITS}
        self._plate = pp.FreeBody(model, PLATE, PLATE_FREE)
        self._stool = model.body(STOOL).id
        self._fingers = pp.finger_geom_ids(model)

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        pp.attach_table(spec)
        attach_prop(spec, STOOL, [*pp.DEST_XY_M, 0.0])
        attach_prop(spec, PLATE, [*pp.DEST_XY_M, STOOL_TOP_Z_M])
        for i, name in enumerate(FRUITS):
            attach_prop(spec, name, [*pp.park_xy(i), 0.0])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        model, data = self.model, self.data
        pp.start_robot(self, rng)
        stool_xy = np.asarray(pp.DEST_XY_M) + rng.uniform(-pp.DEST_JITTER_M, pp.DEST_JITTER_M, 2)
        # The stool is static (no joint): move its body in the model.
        model.body_pos[self._stool] = [*stool_xy, 0.0]
        model.body_quat[self._stool] = pp.yaw_quat(rng.uniform(-1, 1) * STOOL_YAW_JITTER_RAD)
        plate_xy = stool_xy + rng.uniform(-PLATE_OFFSET_M, PLATE_OFFSET_M, 2)
        self._plate.set_pose(
            data, [*plate_xy, STOOL_TOP_Z_M], pp.yaw_quat(rng.uniform(-np.pi, np.pi))
        )
        order = [FRUITS[i] for i in rng.permutation(len(FRUITS))]
        self.target, self.resting, distractor = order
        xy = pp.sample_separated_xy(
            rng,
            [pp.GRASPABLES[n].radius_m for n in (self.target, distractor)],
            pp.OBJECT_X_RANGE_M,
            pp.OBJECT_Y_RANGE_M,
        )
        for name, p in zip((self.target, distractor), xy):
            quat = pp.yaw_quat(rng.uniform(-np.pi, np.pi))
            self._fruits[name].set_pose(data, [*p, pp.TABLE_TOP_Z_M], quat)
        angle = rng.uniform(-np.pi, np.pi)
        self._resting_dir = np.array([np.cos(angle), np.sin(angle)])
        rest_xy = plate_xy + ON_PLATE_OFFSET_M * self._resting_dir
        z = STOOL_TOP_Z_M + PLATE_SURFACE_Z_M + 0.001
        self._fruits[self.resting].set_pose(data, [*rest_xy, z], pp.yaw_quat(angle))

    def instruction(self) -> str:
        return f"Put {pp.GRASPABLES[self.target].label} on the plate"

    def _on_plate(self, fruit: pp.FreeBody) -> bool:
        plate_pos = self._plate.pos(self.data)
        com = fruit.com(self.data)
        return bool(
            np.linalg.norm(com[:2] - plate_pos[:2]) < PLATE_RIM_RADIUS_M
            and com[2] > plate_pos[2] + PLATE_SURFACE_Z_M
            and fruit.touches(self.model, self.data, self._plate.geom_ids)
        )

    def carried_body(self) -> int:
        return self._fruits[self.target].body_id

    def _evaluate(self) -> dict[str, Any]:
        data = self.data
        fruit = self._fruits[self.target]
        on_plate = self._on_plate(fruit)
        resting_kept = self._on_plate(self._fruits[self.resting])
        plate_z = self._plate.pos(data)[2]
        plate_on_stool = abs(plate_z - STOOL_TOP_Z_M) < 0.01 and self._plate.up_z(data) > 0.98
        at_rest = fruit.at_rest(data)
        released = not fruit.touches(self.model, data, self._fingers)
        return {
            "success": on_plate and resting_kept and plate_on_stool and at_rest and released,
            "fruit_on_plate": on_plate,
            "other_fruit_still_on_plate": resting_kept,
            "plate_on_stool": plate_on_stool,
            "fruit_at_rest": at_rest,
            "gripper_released": released,
        }

    def _free_spot(self) -> np.ndarray:
        """The plate's free half: opposite the resting fruit, where it is now."""
        plate_xy = self._plate.pos(self.data)[:2]
        away = plate_xy - self._fruits[self.resting].com(self.data)[:2]
        away /= max(np.linalg.norm(away), 1e-6)
        return plate_xy + ON_PLATE_OFFSET_M * away

    def make_expert(self, rng: np.random.Generator) -> pp.PickPlaceExpert:
        fruit = self._fruits[self.target]
        info = pp.GRASPABLES[self.target]

        def place_point() -> np.ndarray:
            z = self._plate.pos(self.data)[2] + PLATE_SURFACE_Z_M + RELEASE_GAP_M
            return np.array([*self._free_spot(), z + info.grasp_height_m])

        spec = pp.PickPlaceSpec(
            grasp_point=lambda: fruit.pos(self.data) + [0.0, 0.0, info.grasp_height_m],
            grasp_yaw=lambda: fruit.yaw(self.data) + info.grasp_yaw_offset_rad,
            pregrasp_gripper=info.pregrasp_gripper,
            place_point=place_point,
            place_clearance_m=0.06,
            held_xy=lambda: fruit.com(self.data)[:2],
            place_jitter_m=0.004,
        )
        return pp.make_pick_place_expert(self, rng, spec)

    def state_cases(self) -> list[StateCase]:
        def put(where: str):
            def apply(env) -> None:
                fruit = env._fruits[env.target]
                plate = env._plate.pos(env.data)
                if where == "plate":
                    xy = env._free_spot()
                elif where == "rim":
                    rest = env._fruits[env.resting].com(env.data)[:2]
                    away = (plate[:2] - rest) / np.linalg.norm(plate[:2] - rest)
                    xy = plate[:2] + 0.125 * away
                else:  # knock the resting fruit off onto the stool, the target on the plate
                    xy = env._free_spot()
                    rest = env._fruits[env.resting]
                    off = plate[:2] - 0.15 * (plate[:2] - rest.com(env.data)[:2]) / 0.045
                    rest.set_pose(env.data, [*off, STOOL_TOP_Z_M + 0.002], [1, 0, 0, 0])
                z = plate[2] + PLATE_SURFACE_Z_M + 0.003
                fruit.set_pose(env.data, [*xy, z], [1, 0, 0, 0])
                mujoco.mj_step(env.model, env.data, nstep=500)

            return apply

        return [
            StateCase("fruit_resting_on_plate", True, put("plate")),
            StateCase("fruit_beside_plate_on_stool", False, put("rim")),
            StateCase("other_fruit_knocked_off", False, put("knock")),
            StateCase("fruit_left_on_table", False, lambda env: None),
        ]
