"""BussingTable: pick the named object from the table, turn the base and put it in the named
one of two receptacles (a bin and an open cardboard box) standing side by side.

Task description: objects stand on a table in front of the robot; a bin and an open cardboard
box stand next to each other on the floor to the robot's front-right, 55-90 deg clockwise of
the table (the base turns by 65-90 deg). The robot grasps the named object top-down, turns its
base towards the named receptacle and releases the object into it.

Randomizations: which 3 of {can, snack box, sponge, apple, block} are on the table (props not
used wait out of view behind the robot), which one is the target and which receptacle is named
(each 50 %); their positions and yaws on the table; which receptacle stands in the nearer and
which in the farther slot, each +-2 cm and +-8 deg; the box lid's opening (1.9-2.2 rad, folded
back away from the robot); the robot's start (x, y +-3 cm, yaw +-3 deg).

Success conditions: the target's centre of mass inside the named receptacle's interior volume
and not inside the other's, the target at rest (< 3 cm/s, < 0.5 rad/s), no finger touching it.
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
BOX = "cardboard_box"
RECEPTACLES = (BIN, BOX)
INTERIOR_SITES = {BIN: "bin_interior", BOX: "cardboard_box_interior"}
LABELS = {BIN: "the bin", BOX: "the cardboard box"}
RIM_Z_M = {BIN: 0.22, BOX: 0.2}
LID_HINGE = "cardboard_box_lid_hinge"
LID_OPEN_RAD = (1.9, 2.2)
SLOTS_XY_M = ((0.42, -0.56), (0.1, -0.62))  # nearer to the table, farther round [m]
SLOT_JITTER_M = 0.02
SLOT_YAW_JITTER_RAD = np.deg2rad(8.0)
OBJECTS = ("can", "snack_box", "sponge", "apple", "block")
N_ON_TABLE = 3


@register_task("BussingTable", max_episode_steps=300)
class BussingTableEnv(pp.PickPlaceEnv):
    """Put <object> in <the bin / the cardboard box> (see the module docstring)."""

    head_pan_rad = -0.65  # further right than the others: two receptacles to keep in view

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        model = self.model
        self._objects = {n: pp.FreeBody(model, n, f"{n}_free") for n in OBJECTS}
        self._bodies = {r: model.body(r).id for r in RECEPTACLES}
        self._sites = {r: model.site(INTERIOR_SITES[r]).id for r in RECEPTACLES}
        self._lid_adr = int(model.jnt_qposadr[model.joint(LID_HINGE).id])
        self._fingers = pp.finger_geom_ids(model)

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        pp.attach_table(spec)
        for receptacle, slot in zip(RECEPTACLES, SLOTS_XY_M):
            attach_prop(spec, receptacle, [*slot, 0.0])
        for i, name in enumerate(OBJECTS):
            attach_prop(spec, name, [*pp.park_xy(i), 0.0])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        model, data = self.model, self.data
        pp.start_robot(self, rng)
        order = rng.permutation(2)
        for receptacle, slot in zip(RECEPTACLES, order):
            xy = np.asarray(SLOTS_XY_M[slot]) + rng.uniform(-SLOT_JITTER_M, SLOT_JITTER_M, 2)
            # Face the robot with the receptacle's front (-x): its +x points away from it.
            yaw = np.arctan2(xy[1], xy[0]) + rng.uniform(-1, 1) * SLOT_YAW_JITTER_RAD
            # Receptacles are static (the box's only joint is its lid): move them in the model.
            model.body_pos[self._bodies[receptacle]] = [*xy, 0.0]
            model.body_quat[self._bodies[receptacle]] = pp.yaw_quat(yaw)
        data.qpos[self._lid_adr] = rng.uniform(*LID_OPEN_RAD)
        self.receptacle = RECEPTACLES[int(rng.integers(2))]
        chosen = pp.scatter_on_table(rng, self._objects, OBJECTS, N_ON_TABLE, data)
        self.target = chosen[0]

    def instruction(self) -> str:
        return f"Put {pp.GRASPABLES[self.target].label} in {LABELS[self.receptacle]}."

    def carried_body(self) -> int:
        return self._objects[self.target].body_id

    def _evaluate(self) -> dict[str, Any]:
        obj = self._objects[self.target]
        com = obj.com(self.data)
        model, data = self.model, self.data
        inside = {r: pp.in_box_site(model, data, self._sites[r], com) for r in RECEPTACLES}
        other = BOX if self.receptacle == BIN else BIN
        at_rest = obj.at_rest(self.data)
        released = not obj.touches(self.model, self.data, self._fingers)
        return {
            "success": inside[self.receptacle] and not inside[other] and at_rest and released,
            "object_in_named_receptacle": inside[self.receptacle],
            "object_in_other_receptacle": inside[other],
            "object_at_rest": at_rest,
            "gripper_released": released,
        }

    def make_expert(self, rng: np.random.Generator) -> pp.PickPlaceExpert:
        obj = self._objects[self.target]
        site = self._sites[self.receptacle]
        others = [o for n, o in self._objects.items() if n != self.target]
        spec = pp.into_receptacle_spec(
            self, obj, self.target, site, RIM_Z_M[self.receptacle], neighbours=others
        )
        return pp.make_pick_place_expert(self, rng, spec)

    def state_cases(self) -> list[StateCase]:
        def put_in(which: str, z_m: float = 0.02):
            def apply(env) -> None:
                receptacle = (
                    env.receptacle if which == "named" else (BOX if env.receptacle == BIN else BIN)
                )
                obj = env._objects[env.target]
                center = env.data.site_xpos[env._sites[receptacle]]
                obj.set_pose(env.data, [center[0], center[1], z_m], [1, 0, 0, 0])
                mujoco.mj_step(env.model, env.data, nstep=400)

            return apply

        def between(env) -> None:
            obj = env._objects[env.target]
            a, b = (env.data.site_xpos[env._sites[r]] for r in RECEPTACLES)
            mid = (a + b) / 2
            obj.set_pose(env.data, [mid[0], mid[1], 0.0], [1, 0, 0, 0])
            mujoco.mj_step(env.model, env.data, nstep=400)

        return [
            StateCase("object_resting_in_named_receptacle", True, put_in("named")),
            StateCase("object_resting_in_other_receptacle", False, put_in("other")),
            StateCase("object_on_floor_between_receptacles", False, between),
            StateCase("object_left_on_table", False, lambda env: None),
        ]
