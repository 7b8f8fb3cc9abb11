"""Shared layout, physical checks and scripted expert of the pick-and-place tasks."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from faf_sim.control.ik import IKConfig
from faf_sim.control.motion import Segment, SegmentPlayer, min_jerk, slerp
from faf_sim.control.rotations import top_down_grasp_quat
from faf_sim.envs.base_env import FafEnv, set_free_pose
from faf_sim.envs.expert import SegmentExpert
from faf_sim.robot import constants as C
from faf_sim.scene.props import attach_prop

# The table stands in front of the robot (which starts at the origin facing +x); the
# destination (bin, box, stool) stands on the floor to the robot's front-right, so that the
# robot grasps facing the table and turns its base clockwise to place. Both lie in the view of
# the head camera, panned to the right and tilted down (the fixed flow camera must see both).
TABLE = "table"
TABLE_POS_M = (1.02, 0.1, 0.0)
TABLE_TOP_Z_M = 0.75
OBJECT_X_RANGE_M = (0.48, 0.64)  # where objects stand on the table [m]
OBJECT_Y_RANGE_M = (-0.26, -0.02)
DEST_XY_M = (0.33, -0.58)  # nominal destination centre on the floor [m]
DEST_JITTER_M = 0.03
HEAD_PAN_RAD = -0.5
HEAD_TILT_RAD = -0.95
# Robot start: arm raised over the table edge, hand turned down, visible to the head camera.
START_ARM_QPOS = {
    "arm_lift_joint": 0.45,
    "arm_flex_joint": -0.8,
    "arm_roll_joint": -0.8,
    "wrist_flex_joint": -2.1,
}
START_XY_JITTER_M = 0.03
START_YAW_JITTER_RAD = 0.05

FINGER_GEOMS = (
    "hand_l_pad",
    "hand_r_pad",
    "hand_l_distal_body",
    "hand_r_distal_body",
    "hand_l_proximal_body",
    "hand_r_proximal_body",
)
AT_REST_LIN_M_S = 0.03
AT_REST_ANG_RAD_S = 0.5
CARRY_Z_M = TABLE_TOP_Z_M + 0.22  # grasp-site height while turning [m]


# ----------------------------------------------------------------------------- scene helpers
def attach_table(spec: mujoco.MjSpec) -> None:
    attach_prop(spec, TABLE, TABLE_POS_M)


def yaw_quat(yaw_rad: float) -> np.ndarray:
    return np.array([np.cos(yaw_rad / 2), 0.0, 0.0, np.sin(yaw_rad / 2)])


def sample_separated_xy(
    rng: np.random.Generator,
    radii_m: Sequence[float],
    x_range_m: Sequence[float],
    y_range_m: Sequence[float],
    gap_m: float = 0.02,
    max_tries: int = 200,
) -> np.ndarray:
    """(n, 2) footprint centres in the rectangle, footprints (radii) at least `gap_m` apart."""
    for _ in range(max_tries):  # whole layouts, so that a crowded first pick cannot dead-end
        points: list[np.ndarray] = []
        for r in radii_m:
            for _ in range(50):
                p = np.array([rng.uniform(*x_range_m), rng.uniform(*y_range_m)])
                if all(np.linalg.norm(p - q) >= r + rq + gap_m for q, rq in zip(points, radii_m)):
                    points.append(p)
                    break
            else:
                break
        if len(points) == len(radii_m):
            return np.array(points)
    raise RuntimeError(f"could not place footprints {list(radii_m)} in {x_range_m} x {y_range_m}")


def start_robot(env, rng: np.random.Generator) -> None:
    """The robot's randomized start: near the origin facing the table, arm over its edge."""
    env.set_robot_qpos(
        {
            "base_x": rng.uniform(-START_XY_JITTER_M, START_XY_JITTER_M),
            "base_y": rng.uniform(-START_XY_JITTER_M, START_XY_JITTER_M),
            "base_yaw": rng.uniform(-START_YAW_JITTER_RAD, START_YAW_JITTER_RAD),
            **START_ARM_QPOS,
        }
    )


class FreeBody:
    """A prop with a free joint: its pose, velocity, geoms and contacts, ids resolved once."""

    def __init__(self, model: mujoco.MjModel, body: str, joint: str):
        self.body_id = model.body(body).id
        jid = model.joint(joint).id
        self.qpos_adr = int(model.jnt_qposadr[jid])
        self.dof_adr = int(model.jnt_dofadr[jid])
        self.geom_ids = frozenset(
            g
            for g in range(model.ngeom)
            if model.geom_bodyid[g] == self.body_id
            and model.geom_contype[g] | model.geom_conaffinity[g]
        )

    def set_pose(self, data: mujoco.MjData, pos: Sequence[float], quat: Sequence[float]) -> None:
        set_free_pose(data, self.qpos_adr, self.dof_adr, pos, quat)

    def pos(self, data: mujoco.MjData) -> np.ndarray:
        """Frame origin (the bottom centre of the prop) in the world [m]."""
        return data.xpos[self.body_id].copy()

    def com(self, data: mujoco.MjData) -> np.ndarray:
        return data.xipos[self.body_id].copy()

    def yaw(self, data: mujoco.MjData) -> float:
        mat = data.xmat[self.body_id].reshape(3, 3)
        return float(np.arctan2(mat[1, 0], mat[0, 0]))

    def up_z(self, data: mujoco.MjData) -> float:
        """z component of the body's z axis (1 upright, 0 on its side)."""
        return float(data.xmat[self.body_id].reshape(3, 3)[2, 2])

    def at_rest(self, data: mujoco.MjData) -> bool:
        vel = data.qvel[self.dof_adr : self.dof_adr + 6]
        lin, ang = np.linalg.norm(vel[:3]), np.linalg.norm(vel[3:])
        return bool(lin < AT_REST_LIN_M_S and ang < AT_REST_ANG_RAD_S)

    def top_z(self, model: mujoco.MjModel, data: mujoco.MjData) -> float:
        """Height of the prop's highest point in the world [m] (its geoms' bounding boxes)."""
        top = -np.inf
        for g in self.geom_ids:
            center, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
            rot = data.geom_xmat[g].reshape(3, 3)
            top = max(top, float((data.geom_xpos[g] + rot @ center)[2] + np.abs(rot[2]) @ half))
        return top

    def touches(self, model: mujoco.MjModel, data: mujoco.MjData, geom_ids: frozenset[int]) -> bool:
        for i in range(data.ncon):
            c = data.contact[i]
            if (c.geom1 in self.geom_ids and c.geom2 in geom_ids) or (
                c.geom2 in self.geom_ids and c.geom1 in geom_ids
            ):
                return True
        return False


def finger_geom_ids(model: mujoco.MjModel) -> frozenset[int]:
    return frozenset(model.geom(name).id for name in FINGER_GEOMS)


def in_box_site(
    model: mujoco.MjModel, data: mujoco.MjData, site_id: int, point: np.ndarray
) -> bool:
    """Whether a world point lies inside a box site (its half-sizes in its own frame)."""
    local = data.site_xmat[site_id].reshape(3, 3).T @ (np.asarray(point) - data.site_xpos[site_id])
    return bool(np.all(np.abs(local) <= model.site_size[site_id]))


# ----------------------------------------------------------------------------- the expert
@dataclass
class ArcSegment(Segment):
    """A move along an arc about a vertical axis through `pivot` (world xy, or a function
    giving it when the segment starts): radius, angle and height interpolate together, and the
    hand yaw turns with the angle, so that the whole-body IK turns the base about its centre."""

    pivot: np.ndarray | Callable[[], np.ndarray] | None = None


class ArcPlayer(SegmentPlayer):
    """SegmentPlayer that also plays ArcSegments."""

    def _start(self, seg: Segment) -> None:
        super()._start(seg)
        self._pivot = None
        if isinstance(seg, ArcSegment) and seg.pivot is not None:
            self._pivot = np.asarray(seg.pivot() if callable(seg.pivot) else seg.pivot, dtype=float)
            a0 = self._from_pose[:2] - self._pivot
            a1 = self._to_pose[:2] - self._pivot
            self._polar0 = np.array([np.hypot(*a0), np.arctan2(a0[1], a0[0])])
            self._polar1 = np.array([np.hypot(*a1), np.arctan2(a1[1], a1[0])])
            turn = (self._polar1[1] - self._polar0[1] + np.pi) % (2 * np.pi) - np.pi
            self._polar1[1] = self._polar0[1] + turn

    def next_action(self) -> np.ndarray:
        if self._active is None and self._queue:
            self._start(self._queue.pop(0))
        if self._active is None or self._pivot is None:
            return super().next_action()
        seg = self._active
        self._t += self.control_dt
        s = min_jerk(self._t / max(seg.duration_s, 1e-9))
        radius, angle = self._polar0 + s * (self._polar1 - self._polar0)
        z = self._from_pose[2] + s * (self._to_pose[2] - self._from_pose[2])
        pos = [self._pivot[0] + radius * np.cos(angle), self._pivot[1] + radius * np.sin(angle), z]
        self._pose = np.concatenate([pos, slerp(self._from_pose[3:], self._to_pose[3:], s)])
        if seg.gripper is not None:
            self._gripper = self._from_gripper + s * (seg.gripper - self._from_gripper)
        if self._t >= seg.duration_s - 1e-9:
            self._active = None
        return np.concatenate([self._pose, [self._gripper]])


class PickPlaceExpert(SegmentExpert):
    """SegmentExpert whose player also plays ArcSegments (turns of the base)."""

    def __init__(self, env, segments: Sequence[Segment] = ()):
        self.env = env
        self.player = ArcPlayer(env.ee_pose(), env.gripper_state(), env.control_dt)
        self.player.extend(segments)


def nearest_grasp_yaw(yaw_rad: float, reference_rad: float) -> float:
    """The grasp yaw equivalent to `yaw_rad` (the hand is symmetric under a half turn) that is
    closest to `reference_rad`."""
    return reference_rad + (yaw_rad - reference_rad + np.pi / 2) % np.pi - np.pi / 2


# A neighbour this near the target (centres) and this near the line the open fingers close
# along lies where a finger or the palm comes down: with firm prop contacts the hand can no
# longer brush through it, and it closes beside its target (results/prop_contacts/).
NEIGHBOUR_NEAR_M = 0.17
NEIGHBOUR_LINE_RAD = np.deg2rad(30.0)
# The open fingertips hang this far below the grasp site, plus a margin: the hover point over
# the target keeps them above every object's top (a 9-14 cm hover over a block put the
# fingers into the 16 cm snack box beside it, which fell onto the block).
HOVER_ABOVE_TOPS_M = 0.06
FREE_YAW_CANDIDATES = 36  # grasp yaws tried over a half turn for a round prop (5 deg apart)


def on_table(data: mujoco.MjData, bodies: Sequence[FreeBody]) -> list[FreeBody]:
    """The `bodies` standing on the table (not parked on the floor out of view)."""
    return [b for b in bodies if b.pos(data)[2] > TABLE_TOP_Z_M - 0.05]


def bearing_from_finger_line(offset_xy: np.ndarray, grasp_yaw: float) -> float:
    """Angle in [0, pi/2] between the direction `offset_xy` and the line the fingers close
    along (the hand's y axis; `grasp_yaw` is the yaw of its x axis)."""
    angle = np.arctan2(offset_xy[1], offset_xy[0]) - (grasp_yaw + np.pi / 2)
    return float(abs((angle + np.pi / 2) % np.pi - np.pi / 2))


def clear_grasp_yaw(
    yaw: float, yaw_step: float, target_xy: np.ndarray, neighbours_xy: Sequence[np.ndarray]
) -> float:
    """`yaw`, unless a neighbour within NEIGHBOUR_NEAR_M lies within NEIGHBOUR_LINE_RAD of its
    finger line: then the equivalent grasp yaw (`yaw + k yaw_step`; any yaw for a step of 0)
    that keeps the near neighbours farthest from the line (the first of equals)."""
    near = [np.asarray(n)[:2] - target_xy[:2] for n in neighbours_xy]
    near = [d for d in near if np.linalg.norm(d) < NEIGHBOUR_NEAR_M]

    def clearance(candidate: float) -> float:
        return min((bearing_from_finger_line(d, candidate) for d in near), default=np.pi / 2)

    if clearance(yaw) >= NEIGHBOUR_LINE_RAD or yaw_step >= np.pi:
        return yaw
    count = FREE_YAW_CANDIDATES if yaw_step <= 0 else int(round(np.pi / yaw_step))
    step = np.pi / count if yaw_step <= 0 else yaw_step
    candidates = [yaw + k * step for k in range(count)]
    return max(candidates, key=clearance)  # max keeps the first of equal clearances


def hand_yaw(env) -> float:
    """Yaw of the grasp site's x axis in the world [rad]."""
    mat = env.data.site_xmat[env.robot.grasp_site_id].reshape(3, 3)
    return float(np.arctan2(mat[1, 0], mat[0, 0]))


def base_xy(env) -> np.ndarray:
    adr = env.robot.qpos_adr
    return env.data.qpos[[adr[C.JOINTS.index("base_x")], adr[C.JOINTS.index("base_y")]]].copy()


def base_yaw(env) -> float:
    return float(env.data.qpos[env.robot.qpos_adr[C.JOINTS.index("base_yaw")]])


@dataclass(frozen=True)
class PickPlaceSpec:
    """What the expert picks and where it puts it.

    grasp_point: world point the grasp site closes on, read when the approach starts [m].
    grasp_yaw: world yaw of the hand's x axis for the grasp (fingers close across it) [rad].
    place_point: world point where the grasp site opens, read when the turn starts [m].
    place_clearance_m: height of the hover point above `place_point` before the last descent.
    place_yaw: given the hand yaw at the end of the turn, the hand yaw to place with (e.g. to
        align a held block with the stack); None keeps the turned yaw.
    held_xy: the held object's reference point (world xy), read before the last two moves:
        the hand is shifted so that this point, not the grasp site, ends over `place_point`.
    place_jitter_m: per-episode horizontal variation of the release point, +- [m].
    pregrasp_gripper: gripper command while approaching: the hand opens only as wide as the
        object needs, so that its fingers do not land on a neighbour.
    hover_floor_z: the lowest height of the grasp site above the object before the descent,
        read when the approach starts (above the tall neighbours); the hand first rises
        straight up to it. None: no floor, no rise.
    """

    grasp_point: Callable[[], np.ndarray]
    grasp_yaw: Callable[[], float]
    place_point: Callable[[], np.ndarray]
    place_clearance_m: float = 0.08
    place_yaw: Callable[[float], float] | None = None
    held_xy: Callable[[], np.ndarray] | None = None
    place_jitter_m: float = 0.01
    pregrasp_gripper: float = 0.0
    hover_floor_z: Callable[[], float] | None = None


def pick_place_segments(
    env, rng: np.random.Generator, spec: PickPlaceSpec
) -> tuple[list[Segment], dict]:
    """The teleoperator-like pick, turn and place, with per-episode variation from `rng`:
    speed x0.8-1.2, pre-grasp height 9-14 cm, short pauses, release point jitter."""
    speed = rng.uniform(0.8, 1.2)
    pregrasp_m = rng.uniform(0.09, 0.14)
    pause = lambda: rng.uniform(0.0, 0.4)  # noqa: E731
    jitter = rng.uniform(-spec.place_jitter_m, spec.place_jitter_m, size=2)
    plan: dict[str, np.ndarray | float] = {}

    def grasp_quat() -> np.ndarray:
        yaw = nearest_grasp_yaw(spec.grasp_yaw(), base_yaw(env))
        plan["grasp_yaw"] = yaw
        return top_down_grasp_quat(yaw)

    def above_object() -> np.ndarray:
        point = spec.grasp_point()
        plan["grasp_point"] = point
        hover = point + [0, 0, pregrasp_m]
        if spec.hover_floor_z is not None:
            hover[2] = max(hover[2], spec.hover_floor_z())
        return np.concatenate([hover, grasp_quat()])

    def risen() -> np.ndarray:
        """Straight up from where the hand starts to the hover's height: from a start beside a
        tall neighbour, a move towards the target would sweep a finger through it."""
        pose = player_pose().copy()
        pose[2] = max(pose[2], spec.hover_floor_z())
        return pose

    def at_object() -> np.ndarray:
        point = spec.grasp_point()
        return np.concatenate([point, top_down_grasp_quat(plan["grasp_yaw"])])

    def lifted() -> np.ndarray:
        point = player_pose()[:3]
        quat = top_down_grasp_quat(plan["grasp_yaw"])
        return np.concatenate([[point[0], point[1], CARRY_Z_M], quat])

    def pivot() -> np.ndarray:
        return base_xy(env)

    def turned() -> np.ndarray:
        target = spec.place_point()
        target = target + [jitter[0], jitter[1], 0.0]
        plan["place_point"] = target
        center = base_xy(env)
        start = player_pose()[:2]
        turn = np.arctan2(*(target[:2] - center)[::-1]) - np.arctan2(*(start - center)[::-1])
        turn = (turn + np.pi) % (2 * np.pi) - np.pi
        yaw = plan["grasp_yaw"] + turn
        if spec.place_yaw is not None:
            yaw = spec.place_yaw(yaw)
        plan["place_yaw"] = yaw
        return np.concatenate([[target[0], target[1], CARRY_Z_M], top_down_grasp_quat(yaw)])

    def held_offset() -> np.ndarray:
        """Grasp site minus the held object's reference point, horizontally [m]."""
        if spec.held_xy is None:
            return np.zeros(3)
        site = env.data.site_xpos[env.robot.grasp_site_id]
        return np.array([*(site[:2] - spec.held_xy()), 0.0])

    def hover() -> np.ndarray:
        target = plan["place_point"] + [0, 0, spec.place_clearance_m] + held_offset()
        return np.concatenate([target, top_down_grasp_quat(plan["place_yaw"])])

    def release() -> np.ndarray:
        target = plan["place_point"] + held_offset()
        return np.concatenate([target, top_down_grasp_quat(plan["place_yaw"])])

    def retreat() -> np.ndarray:
        target = plan["place_point"] + [0, 0, 0.15]
        return np.concatenate([target, top_down_grasp_quat(plan["place_yaw"])])

    def player_pose() -> np.ndarray:
        return expert_ref["expert"].player._pose

    expert_ref: dict = {}
    rise = [] if spec.hover_floor_z is None else [Segment(risen, 0.8 / speed, name="rise")]
    segments = rise + [
        Segment(above_object, 2.5 / speed, gripper=spec.pregrasp_gripper, name="approach"),
        Segment(None, pause(), name="pause"),
        Segment(at_object, 1.2 / speed, name="descend"),
        Segment(None, 0.8, gripper=1.0, name="close"),
        # The hand motor closes at 1 rad/s (1.8 s from open to closed): wait for the squeeze.
        Segment(None, 1.2, name="settle_grasp"),
        Segment(lifted, 1.2 / speed, name="lift"),
        ArcSegment(turned, 3.5 / speed, name="turn", pivot=pivot),
        Segment(None, 0.3 + pause(), name="pause"),
        Segment(hover, 1.5 / speed, name="lower"),
        Segment(release, 1.0 / speed, name="place"),
        Segment(None, 0.6, gripper=0.0, name="open"),
        # The fingers open at the hand motor's 1 rad/s: let them part before moving away.
        Segment(None, 1.0, name="let_go"),
        Segment(retreat, 1.2 / speed, name="retreat"),
        Segment(None, 1.0, name="wait"),
    ]
    return segments, expert_ref


def make_pick_place_expert(env, rng: np.random.Generator, spec: PickPlaceSpec) -> PickPlaceExpert:
    segments, ref = pick_place_segments(env, rng, spec)
    expert = PickPlaceExpert(env, segments)
    ref["expert"] = expert
    return expert


# ----------------------------------------------------------------------------- objects
@dataclass(frozen=True)
class Graspable:
    """How the expert grasps a prop top-down.

    label: its name in the instruction ("the can").
    grasp_height_m: height of the grasp point above the prop's bottom [m].
    grasp_yaw_offset_rad: hand yaw relative to the prop's yaw (the fingers close across the
        hand's x axis, i.e. along the prop's axis at offset + 90 deg).
    radius_m: footprint radius, for spacing objects on the table [m].
    width_m: its size across the fingers [m].
    yaw_step_rad: the turns of the grasp yaw that grasp it the same way: 0 for a round prop (any
        yaw), a quarter turn for the cube, a half turn (which the hand's own symmetry gives
        anyway) for the box-shaped ones, whose other side does not fit the open hand.
    """

    label: str
    grasp_height_m: float
    grasp_yaw_offset_rad: float
    radius_m: float
    width_m: float
    yaw_step_rad: float = np.pi

    @property
    def pregrasp_gripper(self) -> float:
        """Gripper command that leaves ~3.5 cm of play around the object (0 = fully open)."""
        return float(np.clip(1.0 - (self.width_m + 0.035) / OPEN_GAP_M, 0.0, 0.5))


OPEN_GAP_M = 0.125  # finger-pad gap of the open hand [m]
GRASPABLES: dict[str, Graspable] = {
    "can": Graspable("the can", 0.075, 0.0, 0.035, 0.066, yaw_step_rad=0.0),
    "snack_box": Graspable("the snack box", 0.11, np.pi / 2, 0.06, 0.05),
    "sponge": Graspable("the sponge", 0.018, 0.0, 0.055, 0.065),
    "apple": Graspable("the apple", 0.04, 0.0, 0.04, 0.08, yaw_step_rad=0.0),
    "block": Graspable("the block", 0.0225, 0.0, 0.03, 0.045, yaw_step_rad=np.pi / 2),
    "orange": Graspable("the orange", 0.037, 0.0, 0.038, 0.074, yaw_step_rad=0.0),
    "lemon": Graspable("the lemon", 0.027, 0.0, 0.038, 0.054, yaw_step_rad=0.0),
}
PARK_XY_M = (-2.5, 0.0)  # where props of the scene that this episode does not use wait [m]


def park_xy(index: int) -> np.ndarray:
    """Floor spot behind the robot, out of every camera's view, for unused props."""
    return np.array([PARK_XY_M[0], PARK_XY_M[1] + 0.4 * index])


# ----------------------------------------------------------------------------- control
# The default whole-body IK damps base x, y and yaw alike, so a hand displacement costs less by
# translating the base than by turning it (a turn moves the hand r ~ 0.6 m per radian): a target
# beside the robot makes the base slide sideways instead of turning, and the paper's "rotate the
# mobile base" never happens. These tasks make turning the cheaper motion.
PICK_PLACE_IK = IKConfig(base_damping=1.0, base_yaw_damping=0.15)

# Where an object is let go over a receptacle: its bottom this far relative to the rim [m]
# (below it: released higher, the light sponge tunnelled through the thin bin bottom).
RELEASE_ABOVE_RIM_M = -0.08


class PickPlaceEnv(FafEnv):
    """What the four pick-and-place tasks share: the base turns (PICK_PLACE_IK) and the head
    looks at the table and the destination at its front-right."""

    ik_config = PICK_PLACE_IK
    head_pan_rad = HEAD_PAN_RAD
    head_tilt_rad = HEAD_TILT_RAD


def into_receptacle_spec(
    env: FafEnv,
    obj: FreeBody,
    name: str,
    site_id: int,
    rim_z_m: float,
    neighbours: Sequence[FreeBody] = (),
) -> PickPlaceSpec:
    """Pick the graspable `name` (its FreeBody `obj`) and let it go over the receptacle
    interior site `site_id`, whose rim is at `rim_z_m`.

    With firm prop contacts (the env default) the hand cannot brush through a neighbour, so the
    expert plans around the `neighbours` on the table: the grasp yaw turns the finger line away
    from those near the target (clear_grasp_yaw), and the hand rises from its start and hovers
    above every object's top, the target's included, before it descends. With
    `prop_contacts="soft"` it approaches as the data collected before did (the object's own
    yaw, the hover 9-14 cm above the grasp point; tests/test_golden.py's legacy physics)."""
    info = GRASPABLES[name]
    firm = env.prop_contacts == "firm"

    def grasp_yaw() -> float:
        yaw = obj.yaw(env.data) + info.grasp_yaw_offset_rad
        if not firm:
            return yaw
        neighbours_xy = [n.pos(env.data) for n in on_table(env.data, neighbours)]
        return clear_grasp_yaw(yaw, info.yaw_step_rad, obj.pos(env.data), neighbours_xy)

    def hover_floor_z() -> float:
        tops = [n.top_z(env.model, env.data) for n in [obj, *on_table(env.data, neighbours)]]
        return max(tops, default=-np.inf) + HOVER_ABOVE_TOPS_M

    def place_point() -> np.ndarray:
        center = env.data.site_xpos[site_id]
        return np.array([center[0], center[1], rim_z_m + RELEASE_ABOVE_RIM_M + info.grasp_height_m])

    return PickPlaceSpec(
        grasp_point=lambda: obj.pos(env.data) + [0.0, 0.0, info.grasp_height_m],
        grasp_yaw=grasp_yaw,
        pregrasp_gripper=info.pregrasp_gripper,
        hover_floor_z=hover_floor_z if firm else None,
        place_point=place_point,
        held_xy=lambda: obj.com(env.data)[:2],
    )


def scatter_on_table(
    rng: np.random.Generator, objects: dict[str, FreeBody], names: Sequence[str], n: int, data
) -> list[str]:
    """Put `n` of `names` (chosen at random) on the table at random separated spots and yaws,
    the others parked out of view; returns the chosen names, the first being the target."""
    chosen = [names[i] for i in rng.permutation(len(names))[:n]]
    radii = [GRASPABLES[name].radius_m for name in chosen]
    xy = sample_separated_xy(rng, radii, OBJECT_X_RANGE_M, OBJECT_Y_RANGE_M)
    for i, name in enumerate(names):
        if name in chosen:
            pos = [*xy[chosen.index(name)], TABLE_TOP_Z_M]
            quat = yaw_quat(rng.uniform(-np.pi, np.pi))
        else:
            pos, quat = [*park_xy(i), 0.0], [1.0, 0.0, 0.0, 0.0]
        objects[name].set_pose(data, pos, quat)
    return chosen
