"""CloseLaptop: close an open laptop's hinged screen, from a random opening angle.

Task description: a laptop stands open on a dining table in front of the robot. The robot
drives up to the table, reaches over the screen's top edge, sweeps the closed gripper down
behind the screen along the hinge's arc until the screen lies on the keyboard, and lifts away.

Randomizations: the screen's opening angle (0.9-1.9 rad, i.e. leaning towards the robot or
past vertical), the laptop's place on the table (x +-4 cm, y +-12 cm) and yaw (+-15 deg), the
robot's start (0.5-1.0 m back from the table's edge, y +-10 cm, yaw +-10 deg).

Success conditions: `laptop_hinge` below 0.08 rad (the screen's top edge within ~1.7 cm of
the keyboard), the hinge at rest, and no robot geom touching the laptop (the screen stays shut
by itself, not because the hand holds it down).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from faf_sim.control.motion import Segment, min_jerk
from faf_sim.control.rotations import (
    front_grasp_quat,
    mat_from_quat,
    top_down_grasp_quat,
    yaw_quat,
)
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.expert import SegmentExpert
from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.robot import constants as C
from faf_sim.scene.props import attach_prop

TABLE = "table"
LAPTOP = "laptop"
LAPTOP_HINGE = "laptop_hinge"
LAPTOP_SCREEN_BODY = "laptop_screen"

# The table stands with its 1.2 m side facing the robot; its near edge is at x = 0.8 m.
TABLE_CENTER_X_M = 1.2
TABLE_YAW_RAD = np.pi / 2
TABLE_HALF_DEPTH_M = 0.4
TABLE_TOP_Z_M = 0.75
TABLE_NEAR_EDGE_X_M = TABLE_CENTER_X_M - TABLE_HALF_DEPTH_M

LAPTOP_CENTER_X_M = TABLE_NEAR_EDGE_X_M + 0.22  # nominal, on the table
LAPTOP_X_RANGE_M = 0.04
LAPTOP_Y_RANGE_M = 0.12
LAPTOP_YAW_RANGE_RAD = np.deg2rad(15.0)
OPEN_RANGE_RAD = (0.9, 1.9)

ROBOT_GAP_RANGE_M = (0.5, 1.0)  # base centre to the table's near edge
ROBOT_Y_RANGE_M = 0.1
ROBOT_YAW_RANGE_RAD = np.deg2rad(10.0)

SCREEN_LENGTH_M = 0.22  # hinge to top edge
SCREEN_THICKNESS_M = 0.007
FINGERTIP_OFFSET_M = 0.02  # closed fingertips beyond the grasp site, along the approach axis

# Hand pitch below horizontal while sweeping [rad]: pointing straight down, the grasp site
# reaches only ~0.93 m, under a vertical screen's top edge.
MIN_PITCH_RAD = 0.6
MAX_PITCH_RAD = 1.1
DRIVE_SPEED_M_S = 0.12  # mean hand speed while the base drives (its limit is 0.3 m/s)

CLOSED_RAD = 0.08
AT_REST_RAD_S = 0.01


def path_segments(
    path: Callable[[float], np.ndarray], duration_s: float, dt: float, name: str
) -> list[Segment]:
    """A smooth move along `path(s)`, s in [0, 1], with a minimum-jerk timing over the whole
    path: one control-step segment per waypoint, so the motion does not stop in between."""
    n = max(1, int(round(duration_s / dt)))
    return [Segment(path(min_jerk((k + 1) / n)), dt, name=name) for k in range(n)]


def robot_touches(env: FafEnv, geom_ids: np.ndarray) -> bool:
    """Whether any robot geom is in contact with one of `geom_ids`."""
    robot = env.robot.robot_geom_ids
    for contact in env.data.contact[: env.data.ncon]:
        g1, g2 = contact.geom1, contact.geom2
        if (g1 in geom_ids and g2 in robot) or (g2 in geom_ids and g1 in robot):
            return True
    return False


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


@register_task("CloseLaptop", max_episode_steps=300)
class CloseLaptopEnv(FafEnv):
    """Close the laptop on the table (see the module docstring for the full spec)."""

    head_tilt_rad = -0.5

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_prop(spec, TABLE, pos=[TABLE_CENTER_X_M, 0, 0], quat=yaw_quat(TABLE_YAW_RAD))
        attach_prop(spec, LAPTOP, pos=[LAPTOP_CENTER_X_M, 0, TABLE_TOP_Z_M])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        m = self.model
        self._laptop_id = m.body(LAPTOP).id
        self._laptop_geoms = body_geoms(m, self._laptop_id)
        self._hinge_qpos = m.jnt_qposadr[m.joint(LAPTOP_HINGE).id]
        self._hinge_dof = m.jnt_dofadr[m.joint(LAPTOP_HINGE).id]
        self.laptop_yaw_rad = rng.uniform(-LAPTOP_YAW_RANGE_RAD, LAPTOP_YAW_RANGE_RAD)
        m.body_pos[self._laptop_id] = [
            LAPTOP_CENTER_X_M + rng.uniform(-LAPTOP_X_RANGE_M, LAPTOP_X_RANGE_M),
            rng.uniform(-LAPTOP_Y_RANGE_M, LAPTOP_Y_RANGE_M),
            TABLE_TOP_Z_M,
        ]
        m.body_quat[self._laptop_id] = yaw_quat(self.laptop_yaw_rad)
        self.open_rad = rng.uniform(*OPEN_RANGE_RAD)
        self.data.qpos[self._hinge_qpos] = self.open_rad
        laptop_y = m.body_pos[self._laptop_id][1]
        self.set_robot_qpos(
            {
                "base_x": TABLE_NEAR_EDGE_X_M - rng.uniform(*ROBOT_GAP_RANGE_M),
                "base_y": laptop_y + rng.uniform(-ROBOT_Y_RANGE_M, ROBOT_Y_RANGE_M),
                "base_yaw": rng.uniform(-ROBOT_YAW_RANGE_RAD, ROBOT_YAW_RANGE_RAD),
            }
        )

    def instruction(self) -> str:
        return "Close the laptop"

    def _evaluate(self) -> dict[str, Any]:
        angle = float(self.data.qpos[self._hinge_qpos])
        speed = abs(float(self.data.qvel[self._hinge_dof]))
        touching = robot_touches(self, self._laptop_geoms)
        closed = angle < CLOSED_RAD
        return {
            "success": bool(closed and speed < AT_REST_RAD_S and not touching),
            "hinge_angle_rad": angle,
            "hinge_speed_rad_s": speed,
            "screen_closed": bool(closed),
            "robot_touches_laptop": bool(touching),
        }

    # ------------------------------------------------------------------ expert
    def _screen_point(self, angle_rad: float, along_m: float, out_m: float) -> np.ndarray:
        """World point `along_m` from the hinge on the screen's plane at `angle_rad`, `out_m`
        off its back face (the side away from the keyboard)."""
        hinge = self.data.xpos[self.model.body(LAPTOP_SCREEN_BODY).id]
        R = mat_from_quat(self.model.body_quat[self._laptop_id])
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        direction = np.array([-c, 0.0, s])
        normal = np.array([s, 0.0, c])
        return hinge + R @ (along_m * direction + (SCREEN_THICKNESS_M + out_m) * normal)

    def _tool_quat(self, pitch_rad: float) -> np.ndarray:
        """Hand orientation pointing away from the robot over the laptop, `pitch_rad` down."""
        return front_grasp_quat(self.laptop_yaw_rad, pitch_rad)

    def make_expert(self, rng: np.random.Generator) -> SegmentExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)  # duration scale of this demonstration
        along = rng.uniform(0.18, 0.2)  # where on the screen the fingertips push
        push = rng.uniform(0.002, 0.006)  # how far the path finally runs into the screen
        behind_m = rng.uniform(0.03, 0.04)  # fingertips behind the screen's back at the start
        start_rad = self.open_rad + rng.uniform(0.0, 0.05)
        end_rad = -0.02

        def tip_pose(point: np.ndarray, pitch_rad: float) -> np.ndarray:
            quat = self._tool_quat(pitch_rad)
            approach = mat_from_quat(quat)[:, 2]
            return np.concatenate([point - FINGERTIP_OFFSET_M * approach, quat])

        def pitch_at(angle_rad: float) -> float:
            # The hand lies along the screen where it can; it cannot reach high enough pointing
            # straight down, so near vertical screens it stays tilted (fingertips still behind).
            return float(np.clip(angle_rad, MIN_PITCH_RAD, MAX_PITCH_RAD))

        def sweep(s: float) -> np.ndarray:
            angle = start_rad + s * (end_rad - start_rad)
            out = behind_m * (1.0 - s) ** 2 - push * min(1.0, 4.0 * s)
            return tip_pose(self._screen_point(angle, along, out), pitch_at(angle))

        ee = self.ee_pose()
        behind = self._screen_point(start_rad, along, behind_m)
        top = self._screen_point(self.open_rad, SCREEN_LENGTH_M, behind_m)
        clear_z_m = top[2] + rng.uniform(0.02, 0.04)
        start_pitch = pitch_at(start_rad)
        above = np.array([behind[0] + rng.uniform(-0.01, 0.01),
                          behind[1] + rng.uniform(-0.02, 0.02), clear_z_m])
        raised = np.array([ee[0], ee[1], clear_z_m])
        drive_s = max(2.5, np.linalg.norm(above[:2] - raised[:2]) / DRIVE_SPEED_M_S)
        closed = self._screen_point(0.0, along, 0.0)
        segments = [
            Segment(tip_pose(raised, start_pitch), 2.5 * slow, gripper=1.0, name="raise the hand"),
            Segment(tip_pose(above, start_pitch), drive_s * slow, name="reach over the screen"),
            Segment(None, 0.8 + rng.uniform(0.0, 0.4), name="settle over the screen"),
            Segment(tip_pose(behind, start_pitch), 1.5 * slow, name="lower behind the screen"),
            *path_segments(sweep, 3.5 * slow, self.control_dt, "sweep the screen shut"),
            Segment(tip_pose(closed + [0, 0, 0.02], MIN_PITCH_RAD), 0.8 * slow, name="ease off"),
            Segment(tip_pose(closed + [0, 0, 0.15], MIN_PITCH_RAD), 1.2 * slow, name="lift away"),
            Segment(None, 1.0, name="hold"),
        ]
        return SegmentExpert(self, segments)

    # ------------------------------------------------------------------ test states
    def state_cases(self) -> list[StateCase]:
        def set_angle(angle_rad: float) -> Callable[[FafEnv], None]:
            def apply(env: FafEnv) -> None:
                env.data.qpos[env._hinge_qpos] = angle_rad
                env.data.qvel[env._hinge_dof] = 0.0

            return apply

        def pressed_shut(env: FafEnv) -> None:
            # Closed, but the fingertips still rest on the screen's back.
            set_angle(0.0)(env)
            tip = env._screen_point(0.0, 0.15, -0.002)
            place_grasp_site_at(env, tip + [0, 0, FINGERTIP_OFFSET_M])

        return [
            StateCase("screen shut, hand away", True, set_angle(0.01)),
            StateCase("screen 1 deg short of closed", False, set_angle(CLOSED_RAD + 0.02)),
            StateCase("screen half open", False, set_angle(0.6)),
            StateCase("screen shut but the hand still presses it", False, pressed_shut),
        ]


def place_grasp_site_at(
    env: FafEnv, point: np.ndarray, quat: np.ndarray | None = None, gripper_rad: float = -0.5
) -> None:
    """Move the robot (kinematically, for test states) so that the grasp site is at `point`,
    by running the whole-body IK to convergence from the current configuration."""
    quat = top_down_grasp_quat(0.0) if quat is None else quat
    target = np.concatenate([point, quat])
    q_ik = env.robot.qpos(env.data)[: len(C.IK_JOINTS)]
    for _ in range(200):
        q_ik = env.ik.solve(q_ik, target, 0.1).q
    env.set_robot_qpos({**dict(zip(C.IK_JOINTS, q_ik, strict=True)), C.GRIPPER_JOINT: gripper_rad})
    mujoco.mj_forward(env.model, env.data)

