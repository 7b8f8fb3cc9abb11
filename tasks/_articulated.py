"""Helpers shared by the pushing and articulated tasks (not a task: the registry skips it)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from faf_sim.control.motion import Segment, min_jerk
from faf_sim.control.rotations import front_grasp_quat, quat_mul, top_down_grasp_quat, yaw_quat
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.expert import SegmentExpert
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
    """A SegmentExpert whose plan may hold at `Wait` stages between segments."""

    def __init__(self, env: FafEnv, stages: Sequence[Segment | Wait]):
        super().__init__(env)
        self._stages = list(stages)
        self._waited_s = 0.0
        self.stage_name = ""
        self.last_action = np.concatenate([env.ee_pose(), [env.gripper_state()]])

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
