"""BinPicking: pick the named object from the table, turn the base and drop it into the bin.

Task description: objects stand on a table in front of the robot; a bin stands on the floor to
the robot's front-right, about 60-75 deg clockwise of the table (the base turns by 70-90 deg).
The robot grasps the named object top-down, lifts it, turns its base to face the bin and
releases the object into it.

Randomizations: which 3 of {can, snack box, sponge, apple, block} are on the table (props not
used wait out of view behind the robot) and which one is the target; their positions (x
0.48-0.64, y -0.26..-0.02 m, footprints at least 1 cm apart) and yaws (uniform); the bin's
position (+-3 cm) and yaw (90 +-12 deg); the robot's start (x, y +-3 cm, yaw +-3 deg).

Success conditions: the target's centre of mass inside the bin's interior volume
(`bin_interior`), the target at rest (< 3 cm/s, < 0.5 rad/s), and no finger touching it
(released).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop
from faf_sim.tasks import _pick_place as pp

BIN = "bin"
BIN_INTERIOR_SITE = "bin_interior"
BIN_RIM_Z_M = 0.22
BIN_YAW_RAD = np.pi / 2
BIN_YAW_JITTER_RAD = np.deg2rad(12.0)
OBJECTS = ("can", "snack_box", "sponge", "apple", "block")
N_ON_TABLE = 3


@register_task("BinPicking", max_episode_steps=300)
class BinPickingEnv(pp.PickPlaceEnv):
    """Put <object> in the bin (see the module docstring)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        pp.attach_table(spec)
        self._bin_frame = attach_prop(spec, BIN, [*pp.DEST_XY_M, 0.0])
        for i, name in enumerate(OBJECTS):
            attach_prop(spec, name, [*pp.park_xy(i), 0.0])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        model, data = self.model, self.data
        if not hasattr(self, "_objects"):
            self._objects = {n: pp.FreeBody(model, n, f"{n}_free") for n in OBJECTS}
            self._bin_body = model.body(BIN).id
            self._bin_site = model.site(BIN_INTERIOR_SITE).id
            self._fingers = pp.finger_geom_ids(model)
        pp.start_robot(self, rng)
        bin_xy = np.asarray(pp.DEST_XY_M) + rng.uniform(-pp.DEST_JITTER_M, pp.DEST_JITTER_M, 2)
        bin_yaw = BIN_YAW_RAD + rng.uniform(-BIN_YAW_JITTER_RAD, BIN_YAW_JITTER_RAD)
        # The bin is static (no joint): move its body in the model, as ReachTarget moves its site.
        model.body_pos[self._bin_body] = [*bin_xy, 0.0]
        model.body_quat[self._bin_body] = pp.yaw_quat(bin_yaw)
        chosen = [OBJECTS[i] for i in rng.permutation(len(OBJECTS))[:N_ON_TABLE]]
        self.target = chosen[0]
        radii = [pp.GRASPABLES[n].radius_m for n in chosen]
        xy = pp.sample_separated_xy(rng, radii, pp.OBJECT_X_RANGE_M, pp.OBJECT_Y_RANGE_M)
        for i, name in enumerate(OBJECTS):
            if name in chosen:
                pos = [*xy[chosen.index(name)], pp.TABLE_TOP_Z_M]
                quat = pp.yaw_quat(rng.uniform(-np.pi, np.pi))
            else:
                pos, quat = [*pp.park_xy(i), 0.0], [1.0, 0.0, 0.0, 0.0]
            self._objects[name].set_pose(data, pos, quat)

    def instruction(self) -> str:
        return f"Put {pp.GRASPABLES[self.target].label} in the bin."

    def carried_body(self) -> int:
        return self._objects[self.target].body_id

    def _evaluate(self) -> dict[str, Any]:
        obj = self._objects[self.target]
        in_bin = pp.in_box_site(self.model, self.data, self._bin_site, obj.com(self.data))
        at_rest = obj.at_rest(self.data)
        released = not obj.touches(self.model, self.data, self._fingers)
        return {
            "success": in_bin and at_rest and released,
            "object_in_bin": in_bin,
            "object_at_rest": at_rest,
            "gripper_released": released,
        }

    def make_expert(self, rng: np.random.Generator) -> pp.PickPlaceExpert:
        obj = self._objects[self.target]
        others = [o for n, o in self._objects.items() if n != self.target]
        spec = pp.into_receptacle_spec(
            self, obj, self.target, self._bin_site, BIN_RIM_Z_M, neighbours=others
        )
        return pp.make_pick_place_expert(self, rng, spec)

    def state_cases(self) -> list[StateCase]:
        def put(dxy: tuple[float, float], z_m: float, vel: float = 0.0, settle: bool = True):
            def apply(env) -> None:
                obj = env._objects[env.target]
                center = env.data.site_xpos[env._bin_site]
                obj.set_pose(env.data, [center[0] + dxy[0], center[1] + dxy[1], z_m], [1, 0, 0, 0])
                if settle:
                    mujoco.mj_step(env.model, env.data, nstep=400)
                env.data.qvel[obj.dof_adr + 2] = vel

            return apply

        return [
            StateCase("object_resting_in_bin", True, put((0.0, 0.0), 0.02)),
            StateCase(
                "object_falling_into_bin", False, put((0.0, 0.0), 0.15, vel=-0.8, settle=False)
            ),
            StateCase("object_on_floor_beside_bin", False, put((0.0, 0.26), 0.0)),
            StateCase("object_left_on_table", False, lambda env: None),
        ]
