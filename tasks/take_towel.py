"""TakeTowel: take a deformable towel off a mug stand's arm without snagging it on the stand.

Task description:
    A hand towel (a MuJoCo flex cloth) hangs folded over one arm of a mug stand on the floor
    in front of the robot; that arm points roughly back at the robot. The expert pinches both
    hanging halves together at their hem corner nearest the arm's end (fingers tilted down,
    closing across the two layers), then draws the towel up and out along the arm so that its
    fold slides off the arm's end and over the knob, backing the base up, and holds it clear
    of the stand. Pulling it sideways instead would drag the stand: the pinch closes a loop
    of towel around the arm.

Randomizations:
    - which arm holds the towel (the +y arm at 0.38 m or the -y arm at 0.32 m) and where along
      it (towel centre 0.12-0.14 m from the post);
    - the stand: post 0.78-0.88 m in front of the robot, +-5 cm sideways, the towel arm
      pointing back at the robot +-12 deg;
    - the robot's start: x, y +-3 cm, yaw +-5 deg;
    - the expert: speed x0.8-1.2, pinch depth and height, pull distance and height, pauses.

Success conditions (physical state only):
    - no contact between the towel and any stand geom;
    - the towel clear of the stand: its vertices' centroid more than 10 cm from both arms'
      axis segments;
    - the towel held: touching both fingers of the hand, no towel-floor contact and its
      lowest vertex > 5 cm;
    - the stand upright: its axis within 10 deg of vertical.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from faf_sim.control.motion import Segment
from faf_sim.control.rotations import front_grasp_quat, yaw_quat
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.expert import SegmentExpert
from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.robot import constants as C
from faf_sim.scene.props import attach_prop, drape_towel, towel_hang_pose

# MJCF names.
STAND = "mug_stand"
STAND_FREE = "mug_stand_free"
TOWEL = "towel"
TOWEL_FLEX = "towel_cloth"
FLOOR_GEOM = "floor"
LEFT_FINGER_BODIES = ("hand_l_proximal_link", "hand_l_distal_link")
RIGHT_FINGER_BODIES = ("hand_r_proximal_link", "hand_r_distal_link")

# Stand arm axes in the stand frame (mirror assets/props/mug_stand/mug_stand.xml) [m].
STAND_ARM_SEGMENTS_M = (
    ((0.0, 0.01, 0.38), (0.0, 0.2373, 0.4159)),
    ((0.0, -0.01, 0.32), (0.0, -0.2373, 0.3559)),
)
# Stand yaw that points arm `k` at -x (back at the robot) [rad].
ARM_TO_ROBOT_YAW_RAD = (np.pi / 2, -np.pi / 2)

# Layout [m, rad].
STAND_DISTANCE_M = (0.78, 0.88)
STAND_LATERAL_M = (-0.05, 0.05)
STAND_YAW_NOISE_RAD = np.deg2rad(12.0)
TOWEL_ALONG_M = (0.12, 0.14)
ROBOT_XY_NOISE_M = 0.03
ROBOT_YAW_NOISE_RAD = np.deg2rad(5.0)

# Expert [m, rad].
PINCH_PITCH_RAD = 0.8  # fingers tilted down; they close horizontally, across both layers
PINCH_INSET_M = (0.03, 0.045)  # fingertips this far inside the towel's end edge
PINCH_ABOVE_HEM_M = (0.035, 0.05)
PREGRASP_BACK_M = 0.1
PULL_OUT_M = (0.32, 0.4)  # along the arm, past its end
PULL_UP_M = (0.22, 0.28)
WAYPOINT_BACK_M = 0.15  # beyond the pre-grasp, towards the robot
WAYPOINT_UP_M = 0.06

# Gripper command at which the pads press a single cloth layer (at 0.64 they meet) [0-1].
PINCHED_COMMAND = 0.6

# Success thresholds.
CLEAR_OF_ARM_M = 0.10
HELD_ABOVE_FLOOR_M = 0.05
STAND_UPRIGHT_RAD = np.deg2rad(10.0)


@register_task("TakeTowel", max_episode_steps=300)
class TakeTowelEnv(FafEnv):
    """Take the towel off the mug stand; see the module docstring."""

    head_pan_rad = -0.35  # the stand is right of the arm's ready pose
    head_tilt_rad = -0.75

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        m = self.model
        self._stand_id = m.body(STAND).id
        self._stand_qadr = m.joint(STAND_FREE).qposadr[0]
        self._flex_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_FLEX, TOWEL_FLEX)
        self._stand_geoms = frozenset(
            g for g in range(m.ngeom) if self._in_subtree(m.geom_bodyid[g], self._stand_id)
        )
        self._floor_geom = m.geom(FLOOR_GEOM).id
        self._finger_geoms = tuple(
            frozenset(
                g
                for g in range(m.ngeom)
                if m.body(m.geom_bodyid[g]).name in bodies and m.geom_contype[g] > 0
            )
            for bodies in (LEFT_FINGER_BODIES, RIGHT_FINGER_BODIES)
        )
        self._towel_qadr = self._flex_qpos_adr()
        self.arm = 0

    def _in_subtree(self, body: int, root: int) -> bool:
        while body > 0:
            if body == root:
                return True
            body = self.model.body_parentid[body]
        return False

    def _flex_qpos_adr(self) -> np.ndarray:
        """(V,) qpos address of each towel vertex's first slide joint (x, y, z follow)."""
        m = self.model
        first, n = m.flex_vertadr[self._flex_id], m.flex_vertnum[self._flex_id]
        bodies = m.flex_vertbodyid[first : first + n]
        return np.array([m.jnt_qposadr[m.body_jntadr[b]] for b in bodies])

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        # The stand sits at the origin of the scene and the episode moves it with its free
        # joint; the towel has no free joint (its vertices slide along the towel frame's axes),
        # so `_initialize_episode` moves the towel's frame (a model edit) onto the chosen arm.
        attach_prop(spec, STAND, (0.0, 0.0, 0.0))
        pos, quat = towel_hang_pose(0, 0.13)
        attach_prop(spec, TOWEL, pos, quat)

    # ------------------------------------------------------------------ episode
    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self.arm = int(rng.integers(2))
        along_m = rng.uniform(*TOWEL_ALONG_M)
        stand_pos = np.array([rng.uniform(*STAND_DISTANCE_M), rng.uniform(*STAND_LATERAL_M), 0.0])
        yaw = ARM_TO_ROBOT_YAW_RAD[self.arm] + rng.uniform(-1.0, 1.0) * STAND_YAW_NOISE_RAD
        stand_quat = yaw_quat(yaw)
        adr = self._stand_qadr
        self.data.qpos[adr : adr + 3] = stand_pos
        self.data.qpos[adr + 3 : adr + 7] = stand_quat
        # The towel's frame follows the stand: compose the hang pose with the stand's pose.
        hang_pos, hang_quat = towel_hang_pose(self.arm, along_m)
        towel_body = self.model.body(TOWEL).id
        self.model.body_pos[towel_body] = stand_pos + _mat(stand_quat) @ hang_pos
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, stand_quat, hang_quat)
        self.model.body_quat[towel_body] = quat
        self.data.qpos[self._towel_qadr[:, None] + np.arange(3)] = 0.0
        drape_towel(self.model, self.data)
        self.set_robot_qpos(
            {
                "base_x": rng.uniform(-ROBOT_XY_NOISE_M, ROBOT_XY_NOISE_M),
                "base_y": rng.uniform(-ROBOT_XY_NOISE_M, ROBOT_XY_NOISE_M),
                "base_yaw": rng.uniform(-ROBOT_YAW_NOISE_RAD, ROBOT_YAW_NOISE_RAD),
            }
        )

    def instruction(self) -> str:
        return "Take the towel from the rack"

    # ------------------------------------------------------------------ state
    def towel_vertices(self) -> np.ndarray:
        """(V, 3) world positions of the towel's vertices [m]."""
        m = self.model
        first, n = m.flex_vertadr[self._flex_id], m.flex_vertnum[self._flex_id]
        return self.data.flexvert_xpos[first : first + n].copy()

    def arm_segment(self, arm: int) -> tuple[np.ndarray, np.ndarray]:
        """World end points (root, tip) of stand arm `arm`'s axis [m]."""
        R = self.data.xmat[self._stand_id].reshape(3, 3)
        p = self.data.xpos[self._stand_id]
        a, b = (np.asarray(x) for x in STAND_ARM_SEGMENTS_M[arm])
        return p + R @ a, p + R @ b

    def _towel_contacts(self) -> tuple[bool, bool, bool]:
        """(towel touches the stand, the floor, both fingers of the hand)."""
        stand = floor = left = right = False
        for k in range(self.data.ncon):
            contact = self.data.contact[k]
            flex = contact.flex
            if self._flex_id not in (flex[0], flex[1]):
                continue
            geom = contact.geom[1] if flex[0] == self._flex_id else contact.geom[0]
            stand |= geom in self._stand_geoms
            floor |= geom == self._floor_geom
            left |= geom in self._finger_geoms[0]
            right |= geom in self._finger_geoms[1]
        return stand, floor, left and right

    def _evaluate(self) -> dict[str, Any]:
        verts = self.towel_vertices()
        centroid = verts.mean(axis=0)
        clearance_m = min(_segment_distance(centroid, *self.arm_segment(k)) for k in (0, 1))
        on_stand, on_floor, pinched = self._towel_contacts()
        lowest_m = float(verts[:, 2].min())
        stand_up = self.data.xmat[self._stand_id].reshape(3, 3)[2, 2]
        stand_tilt_rad = float(np.arccos(np.clip(stand_up, -1.0, 1.0)))
        held = pinched and lowest_m > HELD_ABOVE_FLOOR_M and not on_floor
        success = (
            not on_stand
            and clearance_m > CLEAR_OF_ARM_M
            and held
            and stand_tilt_rad < STAND_UPRIGHT_RAD
        )
        return {
            "success": bool(success),
            "towel_touches_stand": bool(on_stand),
            "towel_touches_floor": bool(on_floor),
            "towel_pinched": bool(pinched),
            "towel_clearance_m": float(clearance_m),
            "towel_lowest_m": lowest_m,
            "stand_tilt_rad": stand_tilt_rad,
        }

    # ------------------------------------------------------------------ expert
    def _arm_out_dir(self) -> np.ndarray:
        """Horizontal unit vector along the towel arm, from the post towards its end."""
        root, tip = self.arm_segment(self.arm)
        d = (tip - root) * np.array([1.0, 1.0, 0.0])
        return d / np.linalg.norm(d)

    def _pinch_point(self, inset_m: float, above_hem_m: float) -> np.ndarray:
        """Between the two layers, `inset_m` inside the towel's outer end edge and `above_hem_m`
        above its hem [m] (from the towel's vertices now)."""
        verts = self.towel_vertices()
        root, _ = self.arm_segment(self.arm)
        out = self._arm_out_dir()
        side = np.cross([0.0, 0.0, 1.0], out)
        along = (verts - root) @ out
        lateral = float(np.median((verts - root) @ side))
        edge = float(along.max())
        hem_z = float(verts[:, 2].min())
        point = root + (edge - inset_m) * out + lateral * side
        point[2] = hem_z + above_hem_m
        return point

    def make_expert(self, rng: np.random.Generator) -> SegmentExpert:
        s = rng.uniform(0.8, 1.2)
        inset_m = rng.uniform(*PINCH_INSET_M)
        above_m = rng.uniform(*PINCH_ABOVE_HEM_M)
        # Draw the pinched towel out along the arm and up, so that its fold slides along the
        # arm and off its end (pinching both layers closes a loop around the arm: pulling
        # sideways would drag the stand).
        out_m = rng.uniform(*PULL_OUT_M)
        up_m = rng.uniform(*PULL_UP_M)

        def quat() -> np.ndarray:
            out = self._arm_out_dir()
            heading = float(np.arctan2(-out[1], -out[0]))  # fingers point back along the arm
            return front_grasp_quat(heading, PINCH_PITCH_RAD)

        def pregrasp() -> np.ndarray:
            q = quat()
            point = self._pinch_point(inset_m, above_m) + PREGRASP_BACK_M * self._arm_out_dir()
            return np.concatenate([point, q])

        def clear_of_arm_end() -> np.ndarray:
            # Low and well short of the arm's end first: a straight line from the ready pose
            # to the towel would sweep the hand through the end knob.
            pose = pregrasp()
            pose[:3] += WAYPOINT_BACK_M * self._arm_out_dir() + [0.0, 0.0, WAYPOINT_UP_M]
            return pose

        def pinch() -> np.ndarray:
            return np.concatenate([self._pinch_point(inset_m, above_m), self.ee_pose()[3:]])

        def pull(out_m: float, rise_m: float):
            def goal() -> np.ndarray:
                pose = self._last_target_pose.copy()
                pose[:3] += out_m * self._arm_out_dir() + [0.0, 0.0, rise_m]
                return pose

            return goal

        segments = [
            Segment(clear_of_arm_end, 2.5 / s, gripper=0.0, name="down, short of the arm"),
            Segment(pregrasp, 1.5 / s, name="approach the towel's end"),
            Segment(None, rng.uniform(0.0, 0.4), name="pause"),
            Segment(pinch, 1.5 / s, name="fingers around both layers"),
            Segment(None, 1.0, gripper=1.0, name="pinch"),
            Segment(None, rng.uniform(0.2, 0.4), name="settle"),
            Segment(pull(0.5 * out_m, 0.6 * up_m), 2.5 / s, name="draw out along the arm"),
            Segment(pull(0.5 * out_m, 0.4 * up_m), 2.5 / s, name="off the arm's end"),
            Segment(None, 1.5, name="hold"),
        ]
        return SegmentExpert(self, segments)

    # ------------------------------------------------------------------ state cases
    def _shift_towel(self, offset_m: np.ndarray) -> None:
        # The vertices' slide joints are along the towel frame's axes.
        R = self.data.xmat[self.model.body(TOWEL).id].reshape(3, 3)
        self.data.qpos[self._towel_qadr[:, None] + np.arange(3)] += R.T @ np.asarray(offset_m)
        self.data.qvel[:] = 0.0

    def _arm_axis_dir(self) -> np.ndarray:
        root, tip = self.arm_segment(self.arm)
        return (tip - root) / np.linalg.norm(tip - root)

    def state_cases(self) -> list[StateCase]:
        def pinch_corner(env: TakeTowelEnv) -> None:
            # Carry the towel (shape as draped) so that its hem corner at the arm's end sits
            # between the finger pads of the hand (at its ready pose, well above the stand),
            # and close the fingers on it.
            verts = env.towel_vertices()
            root, _ = env.arm_segment(env.arm)
            score = (verts - root) @ env._arm_out_dir() - verts[:, 2]
            corner = verts[int(np.argmax(score))]
            env._shift_towel(env.ee_pose()[:3] - corner)
            env.set_robot_qpos({C.GRIPPER_JOINT: C.gripper_command_to_rad(PINCHED_COMMAND)})

        def dropped_in_the_air(env: TakeTowelEnv) -> None:
            # The towel falling, clear of the stand but not held.
            env._shift_towel(0.35 * env._arm_out_dir() + [0.0, 0.0, 0.15])

        def draped(env: TakeTowelEnv) -> None:
            pass  # as reset: on the arm

        def over_the_knob(env: TakeTowelEnv) -> None:
            # Slid 0.1 m past the arm's end along its axis: the centroid is more than 10 cm
            # from the arm, but the fold still rests on the end knob.
            env._shift_towel(0.2 * env._arm_axis_dir())

        def lifted_on_arm(env: TakeTowelEnv) -> None:
            # Lifted 3 cm along the arm, still wrapped around it.
            env._shift_towel(0.06 * env._arm_axis_dir())

        def stand_knocked_over(env: TakeTowelEnv) -> None:
            pinch_corner(env)
            # The stand tipped 30 deg sideways about its base (away from the towel).
            adr = env._stand_qadr
            tilt = np.empty(4)
            mujoco.mju_axisAngle2Quat(
                tilt, np.cross([0.0, 0.0, 1.0], env._arm_out_dir()), np.deg2rad(30.0)
            )
            quat = np.empty(4)
            mujoco.mju_mulQuat(quat, tilt, env.data.qpos[adr + 3 : adr + 7].copy())
            env.data.qpos[adr + 3 : adr + 7] = quat
            env.data.qpos[adr + 2] += 0.05

        return [
            StateCase("towel pinched in the hand, clear of the stand", True, pinch_corner),
            StateCase("towel clear of the stand but falling", False, dropped_in_the_air),
            StateCase("towel still draped on the arm", False, draped),
            StateCase("towel past the arm's end but on the knob", False, over_the_knob),
            StateCase("towel slid along the arm, still on it", False, lifted_on_arm),
            StateCase("towel clear but the stand knocked over", False, stand_knocked_over),
        ]


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from point p to the segment a-b [m]."""
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


def _mat(quat: np.ndarray) -> np.ndarray:
    out = np.empty(9)
    mujoco.mju_quat2Mat(out, np.asarray(quat, dtype=float))
    return out.reshape(3, 3)
