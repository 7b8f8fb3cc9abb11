"""Helpers shared by the pushing and articulated tasks (not a task: the registry skips it)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import mujoco
import numpy as np

from faf_sim.control.motion import Segment, min_jerk
from faf_sim.control.rotations import (
    front_grasp_quat,
    mat_from_quat,
    quat_mul,
    top_down_grasp_quat,
    yaw_quat,
)
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.expert import SegmentExpert
from faf_sim.envs.state_case import StateCase
from faf_sim.robot import constants as C
from faf_sim.scene.props import attach_prop

# Closed fingertips reach this far beyond the grasp site along the approach axis [m].
FINGERTIP_OFFSET_M = 0.02

# The dining table of the tabletop tasks stands with its 1.2 m side facing the robot, which
# starts on the -x side; the table's near edge is at x = 0.8 m.
TABLE = "table"
TABLE_CENTER_X_M = 1.2
TABLE_YAW_RAD = np.pi / 2
TABLE_HALF_DEPTH_M = 0.4
TABLE_TOP_Z_M = 0.75
TABLE_NEAR_EDGE_X_M = TABLE_CENTER_X_M - TABLE_HALF_DEPTH_M

# Robot start: its base's front this far back from the furniture [m], sideways, heading [rad].
ROBOT_GAP_RANGE_M = (0.5, 1.0)
BASE_FRONT_M = 0.22  # base centre to the front of its bumper
ROBOT_Y_RANGE_M = 0.1
ROBOT_YAW_RANGE_RAD = np.deg2rad(10.0)
DRIVE_SPEED_M_S = 0.12  # mean hand speed planned while the base drives (its limit: 0.3 m/s)


def attach_table(spec: mujoco.MjSpec) -> None:
    """The dining table of the tabletop tasks, at its fixed place."""
    attach_prop(spec, TABLE, pos=[TABLE_CENTER_X_M, 0, 0], quat=yaw_quat(TABLE_YAW_RAD))


def place_robot(env: FafEnv, rng: np.random.Generator, front_x_m: float, y_m: float) -> None:
    """Start the robot with its base 0.5-1.0 m back from furniture whose front is at
    `front_x_m`, facing +x within +-10 deg, sideways within +-10 cm of `y_m`."""
    env.set_robot_qpos(
        {
            "base_x": front_x_m - BASE_FRONT_M - rng.uniform(*ROBOT_GAP_RANGE_M),
            "base_y": y_m + rng.uniform(-ROBOT_Y_RANGE_M, ROBOT_Y_RANGE_M),
            "base_yaw": rng.uniform(-ROBOT_YAW_RANGE_RAD, ROBOT_YAW_RANGE_RAD),
        }
    )


def hand_quat(heading_rad: float, pitch_down_rad: float = 0.0, roll_rad: float = 0.0) -> np.ndarray:
    """Grasp-site orientation pointing along `heading_rad`, tilted down by `pitch_down_rad`
    and rolled by `roll_rad` about the pointing axis (0: fingers close horizontally,
    pi/2: vertically)."""
    base = front_grasp_quat(heading_rad, pitch_down_rad)
    return quat_mul(base, np.array([np.cos(roll_rad / 2), 0.0, 0.0, np.sin(roll_rad / 2)]))


def settled_drive_s(env: FafEnv, goal_m: np.ndarray) -> float:
    """Duration [s] of a move of the hand to `goal_m` that the base can keep up with."""
    return max(2.5, float(np.linalg.norm(goal_m[:2] - env.ee_pose()[:2])) / DRIVE_SPEED_M_S)


@dataclass(frozen=True)
class Wait:
    """Hold the last pose until `condition()` holds or `timeout_s` has passed, like a
    teleoperator waiting for the base to arrive before the next move."""

    condition: Callable[[], bool]
    timeout_s: float
    name: str = "wait"


class StagedExpert(SegmentExpert):
    """A SegmentExpert whose plan may hold at `Wait` stages between segments.

    Stages whose conditions watch the expert itself (`ee_reached`) are added after it is
    made, with `plan`.
    """

    def __init__(self, env: FafEnv, stages: Sequence[Segment | Wait] = ()):
        super().__init__(env)
        self._stages = list(stages)
        self._waited_s = 0.0
        self.stage_name = ""
        self.last_action = np.concatenate([env.ee_pose(), [env.gripper_state()]])

    def plan(self, stages: Sequence[Segment | Wait]) -> None:
        """Append `stages` to the plan, after those not yet played."""
        self._stages.extend(stages)

    @property
    def done(self) -> bool:
        return self.player.done and not self._stages

    def act(self, obs: dict | None = None) -> np.ndarray:
        while self.player.done and self._stages:
            stage = self._stages[0]
            if isinstance(stage, Wait):
                self.stage_name = stage.name
                if stage.condition() or self._waited_s >= stage.timeout_s:
                    self._stages.pop(0)
                    self._waited_s = 0.0
                    continue
                self._waited_s += self.env.control_dt
                break
            self._stages.pop(0)
            self.player.extend([stage])
        if not self.player.done:
            self.stage_name = self.player.current_segment
        self.last_action = super().act(obs)
        return self.last_action

    def ee_reached(self, tol_m: float = 0.015) -> Callable[[], bool]:
        """Condition: the grasp site within `tol_m` of the position last commanded."""

        def reached() -> bool:
            target = self.last_action[:3]
            return float(np.linalg.norm(self.env.ee_pose()[:3] - target)) < tol_m

        return reached


def path_segments(
    path: Callable[[float], np.ndarray], duration_s: float, dt: float, name: str
) -> list[Segment]:
    """A smooth move along `path(s)`, s in [0, 1], with a minimum-jerk timing over the whole
    path: one control-step segment per waypoint, so the motion does not stop in between."""
    n = max(1, int(round(duration_s / dt)))
    return [Segment(path(min_jerk((k + 1) / n)), dt, name=name) for k in range(n)]


def body_geoms(model: mujoco.MjModel, root_body: int) -> np.ndarray:
    """Ids of the colliding geoms of `root_body` and its descendants."""
    bodies = {root_body}
    for b in range(root_body + 1, model.nbody):
        if model.body_parentid[b] in bodies:
            bodies.add(b)
    return np.array(
        [
            g
            for g in range(model.ngeom)
            if model.geom_bodyid[g] in bodies
            and (model.geom_contype[g] or model.geom_conaffinity[g])
        ]
    )


def robot_touches(env: FafEnv, geom_ids: np.ndarray) -> bool:
    """Whether any robot geom is in contact with one of `geom_ids`."""
    robot = env.robot.robot_geom_ids
    for contact in env.data.contact[: env.data.ncon]:
        g1, g2 = contact.geom1, contact.geom2
        if (g1 in geom_ids and g2 in robot) or (g2 in geom_ids and g1 in robot):
            return True
    return False


def place_grasp_site_at(
    env: FafEnv, point: np.ndarray, quat: np.ndarray | None = None, gripper_rad: float = -0.15
) -> None:
    """Move the robot kinematically (for test states) so that the grasp site is at `point`:
    whole-body IK run to convergence from the current configuration, then `mj_forward`."""
    quat = top_down_grasp_quat(0.0) if quat is None else quat
    target = np.concatenate([point, quat])
    q_ik = env.robot.qpos(env.data)[: len(C.IK_JOINTS)]
    for _ in range(200):
        q_ik = env.ik.solve(q_ik, target, 0.1).q
    env.set_robot_qpos({**dict(zip(C.IK_JOINTS, q_ik, strict=True)), C.GRIPPER_JOINT: gripper_rad})
    mujoco.mj_forward(env.model, env.data)


# ---------------------------------------------------------------------- one-joint props
@dataclass(frozen=True)
class PropLayout:
    """A prop with one moving joint (a lid's hinge, a drawer's slide) and how each episode
    randomizes it: its root body about `pos_m` (x, y within +-range, yaw within +-range) and
    the joint's value uniform in `open_range` [rad or m]."""

    body: str
    joint: str
    pos_m: tuple[float, float, float]
    x_range_m: float
    y_range_m: float
    yaw_range_rad: float
    open_range: tuple[float, float]


@dataclass(frozen=True, eq=False)
class PropJoint:
    """Ids of a one-joint prop, resolved in a model: its root body, its colliding geoms and
    the joint's qpos and dof addresses."""

    body_id: int
    geom_ids: np.ndarray
    qpos_adr: int
    dof_adr: int

    @classmethod
    def resolve(cls, model: mujoco.MjModel, body: str, joint: str) -> PropJoint:
        body_id = model.body(body).id
        joint_id = model.joint(joint).id
        return cls(
            body_id=body_id,
            geom_ids=body_geoms(model, body_id),
            qpos_adr=model.jnt_qposadr[joint_id],
            dof_adr=model.jnt_dofadr[joint_id],
        )

    def value(self, data: mujoco.MjData) -> float:
        """The joint's position [rad or m]."""
        return float(data.qpos[self.qpos_adr])

    def speed(self, data: mujoco.MjData) -> float:
        """The joint's speed, unsigned [rad/s or m/s]."""
        return abs(float(data.qvel[self.dof_adr]))

    def set(self, data: mujoco.MjData, value: float) -> None:
        """Put the joint at `value` [rad or m], at rest."""
        data.qpos[self.qpos_adr] = value
        data.qvel[self.dof_adr] = 0.0


class ShutCheck(NamedTuple):
    """A one-joint prop pushed shut: its joint's value and speed, and the verdicts."""

    value: float  # [rad or m]
    speed: float  # unsigned [rad/s or m/s]
    closed: bool
    touching: bool  # a robot geom touches the prop
    success: bool  # closed, at rest and let go of


class PropJointEnv(FafEnv):
    """A task about one prop with one moving joint, placed each episode by `prop_layout`
    (`_place_prop`); `prop` holds its ids, `prop_yaw_rad` and `open_at_reset` its draw."""

    prop_layout: ClassVar[PropLayout]

    def _place_prop(self, rng: np.random.Generator) -> None:
        """Resolve the prop's ids, place it about its nominal pose and open its joint."""
        layout, m = self.prop_layout, self.model
        self.prop = PropJoint.resolve(m, layout.body, layout.joint)
        self.prop_yaw_rad = rng.uniform(-layout.yaw_range_rad, layout.yaw_range_rad)
        x_m, y_m, z_m = layout.pos_m
        m.body_pos[self.prop.body_id] = [
            x_m + rng.uniform(-layout.x_range_m, layout.x_range_m),
            y_m + rng.uniform(-layout.y_range_m, layout.y_range_m),
            z_m,
        ]
        m.body_quat[self.prop.body_id] = yaw_quat(self.prop_yaw_rad)
        self.open_at_reset = rng.uniform(*layout.open_range)
        self.data.qpos[self.prop.qpos_adr] = self.open_at_reset

    def shut_check(self, closed_below: float, at_rest_below: float) -> ShutCheck:
        """Whether the joint is below `closed_below` [rad or m], slower than `at_rest_below`
        and no robot geom touches the prop (it stays shut by itself)."""
        value, speed = self.prop.value(self.data), self.prop.speed(self.data)
        touching = robot_touches(self, self.prop.geom_ids)
        closed = value < closed_below
        success = closed and speed < at_rest_below and not touching
        return ShutCheck(value, speed, bool(closed), bool(touching), bool(success))


def joint_at(value: float) -> Callable[[PropJointEnv], None]:
    """State-case setup: the prop's joint at `value` [rad or m], at rest."""

    def apply(env: PropJointEnv) -> None:
        env.prop.set(env.data, value)

    return apply


# ---------------------------------------------------------------------- hinged panels
class HingedPanelEnv(PropJointEnv):
    """A prop whose joint hinges a flat panel (a box's lid, a laptop's screen) on its root
    body; `panel_body`'s frame lies on the hinge axis, the panel `panel_thickness_m` thick.

    The task is to shut it: success, the expert and the state cases are shared; a task names
    its prop (`prop_noun`, for the info keys), how the expert sweeps (`panel_sweep`, whose noun
    names the panel) and the half-open angle of its state cases."""

    panel_body: ClassVar[str]
    panel_thickness_m: ClassVar[float]
    prop_noun: ClassVar[str]  # "box": info key robot_touches_box
    panel_sweep: ClassVar[PanelSweep]
    half_open_rad: ClassVar[float]  # the "half open" state case [rad]
    closed_rad: ClassVar[float]  # success: the hinge below this [rad]
    at_rest_rad_s: ClassVar[float]  # ... and slower than this [rad/s]

    def _place_prop(self, rng: np.random.Generator) -> None:
        super()._place_prop(rng)
        self._panel_id = self.model.body(self.panel_body).id

    def panel_point(self, angle_rad: float, along_m: float, out_m: float) -> np.ndarray:
        """World point `along_m` from the hinge on the panel's plane at `angle_rad`, `out_m`
        off its outer face (the side away from the prop's inside)."""
        hinge = self.data.xpos[self._panel_id]
        R = mat_from_quat(self.model.body_quat[self.prop.body_id])
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        direction = np.array([-c, 0.0, s])
        normal = np.array([s, 0.0, c])
        return hinge + R @ (along_m * direction + (self.panel_thickness_m + out_m) * normal)

    def _evaluate(self) -> dict[str, Any]:
        shut = self.shut_check(self.closed_rad, self.at_rest_rad_s)
        return {
            "success": shut.success,
            "hinge_angle_rad": shut.value,
            "hinge_speed_rad_s": shut.speed,
            f"{self.panel_sweep.noun}_closed": shut.closed,
            f"robot_touches_{self.prop_noun}": shut.touching,
        }

    def make_expert(self, rng: np.random.Generator) -> StagedExpert:
        return close_panel_expert(
            self, rng, self.panel_point, self.open_at_reset, self.prop_yaw_rad, self.panel_sweep
        )

    def state_cases(self) -> list[StateCase]:
        return panel_state_cases(self.panel_sweep.noun, self.closed_rad, self.half_open_rad)


@dataclass(frozen=True)
class PanelSweep:
    """How the expert shuts a hinged panel: reach over its top edge, lower the closed hand
    behind it, sweep it down along the hinge's arc, ease off and lift away."""

    noun: str  # the panel in the segment names: "lid", "screen"
    length_m: float  # hinge to the free edge
    pitch_rad: float  # hand pitch below horizontal throughout
    along_range_m: tuple[float, float]  # where on the panel the fingertips push, from the hinge
    behind_range_m: tuple[float, float]  # fingertips off the outer face at the sweep's start
    clearance_range_m: tuple[float, float]  # hand over the open panel's top edge, reaching over


def close_panel_expert(
    env: FafEnv,
    rng: np.random.Generator,
    panel_point: Callable[[float, float, float], np.ndarray],
    open_rad: float,
    heading_rad: float,
    sweep: PanelSweep,
) -> StagedExpert:
    """The expert shutting a panel open at `open_rad`, the hand facing along `heading_rad`;
    `panel_point(angle_rad, along_m, out_m)` is a world point off the panel's outer face."""
    slow = 1.0 / rng.uniform(0.8, 1.2)  # duration scale of this demonstration
    along = rng.uniform(*sweep.along_range_m)
    push = rng.uniform(0.002, 0.005)  # how far the path finally runs into the panel
    behind_m = rng.uniform(*sweep.behind_range_m)
    start_rad = open_rad + rng.uniform(0.0, 0.05)
    end_rad = -0.02
    quat = front_grasp_quat(heading_rad, sweep.pitch_rad)
    approach = mat_from_quat(quat)[:, 2]

    def tip_pose(point: np.ndarray) -> np.ndarray:
        return np.concatenate([point - FINGERTIP_OFFSET_M * approach, quat])

    def sweep_pose(s: float) -> np.ndarray:
        angle = start_rad + s * (end_rad - start_rad)
        out = behind_m * (1.0 - s) ** 2 - push * min(1.0, 4.0 * s)
        return tip_pose(panel_point(angle, along, out))

    ee = env.ee_pose()
    behind = panel_point(start_rad, along, behind_m)
    top = panel_point(open_rad, sweep.length_m, behind_m)
    clear_z_m = top[2] + rng.uniform(*sweep.clearance_range_m)
    above = np.array(
        [behind[0] + rng.uniform(-0.01, 0.01), behind[1] + rng.uniform(-0.02, 0.02), clear_z_m]
    )
    raised = np.array([ee[0], ee[1], clear_z_m])
    drive_s = settled_drive_s(env, above)
    # Off the closed panel: up its normal and back towards the hinge, then away.
    rested = panel_point(0.0, along - 0.05, 0.03)
    noun = sweep.noun
    expert = StagedExpert(env)
    expert.plan(
        [
            Segment(tip_pose(raised), 2.5 * slow, gripper=1.0, name="raise the hand"),
            Segment(tip_pose(above), drive_s * slow, name=f"reach over the {noun}"),
            Wait(expert.ee_reached(0.015), 4.0, name="wait for the base"),
            Segment(None, rng.uniform(0.2, 0.6), name="pause"),
            Segment(tip_pose(behind), 1.5 * slow, name=f"lower behind the {noun}"),
            Wait(expert.ee_reached(0.015), 2.0, name=f"settle behind the {noun}"),
            *path_segments(sweep_pose, 5.0 * slow, env.control_dt, f"sweep the {noun} shut"),
            Segment(tip_pose(rested), 1.0 * slow, name="ease off"),
            Segment(tip_pose(rested + [0, 0, 0.12]), 1.2 * slow, name="lift away"),
            Segment(None, 1.0, name="hold"),
        ]
    )
    return expert


def panel_state_cases(noun: str, closed_rad: float, half_open_rad: float) -> list[StateCase]:
    """A hinged-panel task's test states: shut and let go of; just short of `closed_rad`;
    open at `half_open_rad`; shut but the hand still pressing it."""

    def pressed_shut(env: HingedPanelEnv) -> None:
        env.prop.set(env.data, 0.0)
        tip = env.panel_point(0.0, 0.15, -0.004)
        place_grasp_site_at(env, tip + [0, 0, FINGERTIP_OFFSET_M], top_down_grasp_quat(0.0))

    return [
        StateCase(f"{noun} shut, hand away", True, joint_at(0.01)),
        StateCase(f"{noun} 1 deg short of closed", False, joint_at(closed_rad + 0.02)),
        StateCase(f"{noun} half open", False, joint_at(half_open_rad)),
        StateCase(f"{noun} shut but the hand still presses it", False, pressed_shut),
    ]


# ---------------------------------------------------------------------- sliding fronts
class SlidingFrontEnv(PropJointEnv):
    """A prop whose joint slides a front (a drawer's, a bin's) out towards the robot (-x of
    the prop's frame): the front's face at `front_face_x_m` with the joint at 0, the hand's
    working height `front_z_m`."""

    front_face_x_m: ClassVar[float]
    front_z_m: ClassVar[float]

    def front_point(self, opening_m: float, y_m: float, out_m: float) -> np.ndarray:
        """World point on the front at `opening_m`, `y_m` along it, `out_m` in front."""
        R = mat_from_quat(self.model.body_quat[self.prop.body_id])
        local = np.array([self.front_face_x_m - opening_m - out_m, y_m, self.front_z_m])
        return self.model.body_pos[self.prop.body_id] + R @ local


# The small chest of drawers on the dining table (CloseDrawer, OpenDrawer): its top drawer.
TABLETOP_DRAWER = "tabletop_drawer"
TABLETOP_DRAWER_SLIDE = "tabletop_drawer_slide"
CHEST_CENTER_X_M = TABLE_NEAR_EDGE_X_M + 0.2  # nominal; the chest's front is 4 cm in
CHEST_Y_RANGE_M = 0.12


def chest_layout(open_range_m: tuple[float, float]) -> PropLayout:
    """The chest's place on the table (x +-4 cm, y +-12 cm, yaw +-15 deg) and its top
    drawer's opening at reset, uniform in `open_range_m`."""
    return PropLayout(
        body=TABLETOP_DRAWER,
        joint=TABLETOP_DRAWER_SLIDE,
        pos_m=(CHEST_CENTER_X_M, 0.0, TABLE_TOP_Z_M),
        x_range_m=0.04,
        y_range_m=CHEST_Y_RANGE_M,
        yaw_range_rad=np.deg2rad(15.0),
        open_range=open_range_m,
    )


class TabletopDrawerEnv(SlidingFrontEnv):
    """A task at the top drawer of the chest on the dining table; subclasses set
    `prop_layout = chest_layout(...)`."""

    # Top drawer front, in the chest frame at slide 0: its face [m] and the hand's height.
    front_face_x_m = -0.162
    front_z_m = 0.1475

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_table(spec)
        attach_prop(spec, TABLETOP_DRAWER, pos=[CHEST_CENTER_X_M, 0, TABLE_TOP_Z_M])


def push_front_expert(
    env: SlidingFrontEnv,
    rng: np.random.Generator,
    slow: float,
    y_m: float,
    quat: np.ndarray,
    min_push_s: float,
    names: tuple[str, str],
) -> StagedExpert:
    """The expert pushing a front shut with the closed hand at orientation `quat`, `y_m`
    along the front: reach a standoff, touch, push past shut, back off. `slow` scales the
    durations; `names` are those of the reach and push segments."""
    approach = mat_from_quat(quat)[:, 2]

    def tip_pose(point: np.ndarray) -> np.ndarray:
        return np.concatenate([point - FINGERTIP_OFFSET_M * approach, quat])

    open_m = env.open_at_reset
    standoff = env.front_point(open_m, y_m, rng.uniform(0.08, 0.12))
    standoff[2] += rng.uniform(-0.01, 0.02)
    contact = env.front_point(open_m, y_m, 0.01)
    pushed = env.front_point(-rng.uniform(0.015, 0.025), y_m, 0.0)
    backed = env.front_point(0.0, y_m, rng.uniform(0.08, 0.12))
    push_s = max(min_push_s, (open_m + 0.02) / 0.07)
    reach_name, push_name = names
    expert = StagedExpert(env)
    expert.plan(
        [
            Segment(
                tip_pose(standoff),
                settled_drive_s(env, standoff) * slow,
                gripper=1.0,
                name=reach_name,
            ),
            Wait(expert.ee_reached(0.015), 4.0, name="wait for the base"),
            Segment(tip_pose(contact), 1.0 * slow, name="touch the front"),
            Segment(tip_pose(pushed), push_s * slow, name=push_name),
            Segment(None, rng.uniform(0.2, 0.5), name="pause"),
            Segment(tip_pose(backed), 1.5 * slow, name="back off"),
            Segment(None, 1.0, name="hold"),
        ]
    )
    return expert


def pressed_front_case(y_m: float, pitch_rad: float = 0.0) -> Callable[[SlidingFrontEnv], None]:
    """State-case setup: the front shut, the closed hand (pitched `pitch_rad` down) still
    pressing it `y_m` along."""

    def apply(env: SlidingFrontEnv) -> None:
        env.prop.set(env.data, 0.0)
        quat = hand_quat(env.prop_yaw_rad, pitch_rad)
        approach = mat_from_quat(quat)[:, 2]
        tip = env.front_point(0.0, y_m, -0.003)
        place_grasp_site_at(env, tip - FINGERTIP_OFFSET_M * approach, quat)

    return apply
