"""TakeTowel: take a deformable towel off a mug stand without snagging it on the stand.

Task description:
    A hand towel (a MuJoCo flex cloth) hangs folded over one arm of a mug stand on the floor in
    front of the robot. The robot reaches under the towel's hem, pinches both hanging halves
    together and lifts them high enough that the fold rises off the stand arm, then backs the
    towel away from the stand. Pulling the towel sideways instead snags it on the arm and can
    topple the stand.

Randomizations:
    - which arm the towel hangs on (the +y arm at 0.38 m or the -y arm at 0.32 m), and where
      along it (0.12-0.14 m from the post);
    - the stand: 0.62-0.7 m in front of the robot, +-0.06 m sideways, yaw +-15 deg;
    - the robot's start: x, y +-3 cm, yaw +-5 deg;
    - the expert: speed x0.8-1.2, lift height, retreat distance, pauses.

Success conditions:
    - no towel vertex touches the stand;
    - the towel clear of the stand arm: its vertices' centroid more than 10 cm from the arm's
      axis segment, and the towel off the floor (lowest vertex > 5 cm, i.e. held);
    - the stand upright (its axis within 10 deg of vertical).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from faf_sim.control.motion import Segment
from faf_sim.control.rotations import top_down_grasp_quat, yaw_quat
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.expert import SegmentExpert
from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop, drape_towel, towel_hang_pose

# MJCF names.
STAND = "mug_stand"
STAND_FREE = "mug_stand_free"
TOWEL = "towel"
TOWEL_FLEX = "towel_cloth"
STAND_ARM_GEOMS = ("mug_stand_arm0", "mug_stand_arm1")
FLOOR_GEOM = "floor"

# Stand arm axes in the stand frame (mirror assets/props/mug_stand/mug_stand.xml) [m].
STAND_ARM_SEGMENTS_M = (
    ((0.0, 0.01, 0.38), (0.0, 0.2373, 0.4159)),
    ((0.0, -0.01, 0.32), (0.0, -0.2373, 0.3559)),
)

# Layout [m, rad].
STAND_DISTANCE_M = (0.62, 0.70)
STAND_LATERAL_M = (-0.06, 0.06)
STAND_YAW_RAD = (np.deg2rad(-15.0), np.deg2rad(15.0))
TOWEL_ALONG_M = (0.12, 0.14)

# Success thresholds.
CLEAR_OF_ARM_M = 0.10
HELD_ABOVE_FLOOR_M = 0.05
STAND_UPRIGHT_RAD = np.deg2rad(10.0)


@register_task("TakeTowel", max_episode_steps=300)
class TakeTowelEnv(FafEnv):
    """Take the towel off the mug stand; see the module docstring."""

    head_pan_rad = 0.0
    head_tilt_rad = -0.8

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        m = self.model
        self._stand_id = m.body(STAND).id
        self._flex_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_FLEX, TOWEL_FLEX)
        self._stand_geoms = frozenset(
            g for g in range(m.ngeom) if self._in_subtree(m.geom_bodyid[g], self._stand_id))
        self._floor_geom = m.geom(FLOOR_GEOM).id
        self._towel_qadr = self._flex_qpos_adr()

    def _in_subtree(self, body: int, root: int) -> bool:
        while body > 0:
            if body == root:
                return True
            body = self.model.body_parentid[body]
        return False

    def _flex_qpos_adr(self) -> np.ndarray:
        m = self.model
        first, n = m.flex_vertadr[self._flex_id], m.flex_vertnum[self._flex_id]
        bodies = m.flex_vertbodyid[first:first + n]
        return np.array([m.jnt_qposadr[m.body_jntadr[b]] for b in bodies])

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        # The stand sits at the origin of the scene; the episode moves it with its free joint,
        # and the towel (no free joint: flex vertices are world-frame slides) is attached on
        # arm 0; `_initialize_episode` re-drapes it over the chosen arm of the moved stand.
        attach_prop(spec, STAND, (0.0, 0.0, 0.0))
        pos, quat = towel_hang_pose(0, 0.13)
        attach_prop(spec, TOWEL, pos, quat)

    # ------------------------------------------------------------------ episode
    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self.arm = int(rng.integers(2))
        along = rng.uniform(*TOWEL_ALONG_M)
        distance = rng.uniform(*STAND_DISTANCE_M)
        stand_pos = np.array([distance, rng.uniform(*STAND_LATERAL_M), 0.0])
        stand_quat = yaw_quat(rng.uniform(*STAND_YAW_RAD))
        adr = self.model.joint(STAND_FREE).qposadr[0]
        self.data.qpos[adr:adr + 3] = stand_pos
        self.data.qpos[adr + 3:adr + 7] = stand_quat
        # The towel's frame follows the stand: compose the hang pose with the stand's pose.
        hang_pos, hang_quat = towel_hang_pose(self.arm, along)
        R_stand = _mat(stand_quat)
        towel_body = self.model.body(TOWEL).id
        self.model.body_pos[towel_body] = stand_pos + R_stand @ hang_pos
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, stand_quat, hang_quat)
        self.model.body_quat[towel_body] = quat
        self.data.qpos[self._towel_qadr[:, None] + np.arange(3)] = 0.0
        drape_towel(self.model, self.data)
        self.set_robot_qpos({
            "base_x": rng.uniform(-0.03, 0.03),
            "base_y": rng.uniform(-0.03, 0.03),
            "base_yaw": rng.uniform(-np.deg2rad(5.0), np.deg2rad(5.0)),
        })

    def instruction(self) -> str:
        return "Take the towel from the rack"

    # ------------------------------------------------------------------ success
    def towel_vertices(self) -> np.ndarray:
        """(V, 3) world positions of the towel's vertices [m]."""
        m = self.model
        first, n = m.flex_vertadr[self._flex_id], m.flex_vertnum[self._flex_id]
        return self.data.flexvert_xpos[first:first + n].copy()

    def arm_segment(self, arm: int) -> tuple[np.ndarray, np.ndarray]:
        """World end points of stand arm `arm`'s axis [m]."""
        R = self.data.xmat[self._stand_id].reshape(3, 3)
        p = self.data.xpos[self._stand_id]
        a, b = (np.asarray(x) for x in STAND_ARM_SEGMENTS_M[arm])
        return p + R @ a, p + R @ b

    def _towel_contacts(self) -> tuple[bool, bool]:
        """(towel touches the stand, towel touches the floor)."""
        stand = floor = False
        for contact in self.data.contact[: self.data.ncon]:
            flex = contact.flex
            if self._flex_id not in (flex[0], flex[1]):
                continue
            geom = contact.geom[1] if flex[0] == self._flex_id else contact.geom[0]
            stand |= geom in self._stand_geoms
            floor |= geom == self._floor_geom
        return stand, floor

    def _evaluate(self) -> dict[str, Any]:
        verts = self.towel_vertices()
        centroid = verts.mean(axis=0)
        a, b = self.arm_segment(self.arm)
        t = np.clip(np.dot(centroid - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        clearance_m = float(np.linalg.norm(centroid - (a + t * (b - a))))
        on_stand, on_floor = self._towel_contacts()
        lowest_m = float(verts[:, 2].min())
        stand_up = self.data.xmat[self._stand_id].reshape(3, 3)[2, 2]
        stand_tilt_rad = float(np.arccos(np.clip(stand_up, -1.0, 1.0)))
        held = lowest_m > HELD_ABOVE_FLOOR_M and not on_floor
        success = (not on_stand and clearance_m > CLEAR_OF_ARM_M and held
                   and stand_tilt_rad < STAND_UPRIGHT_RAD)
        return {
            "success": bool(success),
            "towel_touches_stand": bool(on_stand),
            "towel_clearance_m": clearance_m,
            "towel_lowest_m": lowest_m,
            "stand_tilt_rad": stand_tilt_rad,
        }

    # ------------------------------------------------------------------ expert
    def make_expert(self, rng: np.random.Generator) -> SegmentExpert:
        s = rng.uniform(0.8, 1.2)
        below_m = rng.uniform(0.09, 0.11)  # grasp site under the hem before rising to it
        lift_m = rng.uniform(0.36, 0.42)  # hem lift: the fold must rise off the arm
        back_m = rng.uniform(0.22, 0.3)

        def hem() -> tuple[np.ndarray, float]:
            # Centre of the towel's lowest vertex row and the stand's yaw.
            verts = self.towel_vertices()
            low = verts[verts[:, 2] < verts[:, 2].min() + 0.01]
            R = self.data.xmat[self._stand_id].reshape(3, 3)
            return low.mean(axis=0), float(np.arctan2(R[1, 0], R[0, 0]))

        def quat() -> np.ndarray:
            # Fingers close along the stand's x: across both hanging halves.
            return top_down_grasp_quat(hem()[1])

        def under_hem_far() -> np.ndarray:
            p, yaw = hem()
            back = np.array([np.cos(yaw), np.sin(yaw), 0.0])
            return np.concatenate([p - 0.15 * back + [0, 0, -below_m], quat()])

        def under_hem() -> np.ndarray:
            p, _ = hem()
            return np.concatenate([p + [0, 0, -below_m], self.ee_pose()[3:]])

        def at_hem() -> np.ndarray:
            p, _ = hem()
            return np.concatenate([p + [0, 0, -0.035], self.ee_pose()[3:]])

        def lifted() -> np.ndarray:
            pose = self.ee_pose().copy()
            pose[2] += lift_m
            return pose

        def backed() -> np.ndarray:
            pose = self.ee_pose().copy()
            yaw = hem()[1]
            pose[:2] -= back_m * np.array([np.cos(yaw), np.sin(yaw)])
            return pose

        segments = [
            Segment(under_hem_far, 3.0 / s, gripper=0.0, name="approach low"),
            Segment(under_hem, 1.5 / s, name="under the hem"),
            Segment(at_hem, 1.2 / s, name="rise to the hem"),
            Segment(None, 1.0, gripper=1.0, name="pinch"),
            Segment(None, rng.uniform(0.2, 0.5), name="settle"),
            Segment(lifted, 3.0 / s, name="lift off the arm"),
            Segment(backed, 2.0 / s, name="back away"),
            Segment(None, 1.0, name="hold"),
        ]
        return SegmentExpert(self, segments)

    # ------------------------------------------------------------------ state cases
    def state_cases(self) -> list[StateCase]:
        return []


def _mat(quat: np.ndarray) -> np.ndarray:
    out = np.empty(9)
    mujoco.mju_quat2Mat(out, np.asarray(quat, dtype=float))
    return out.reshape(3, 3)
