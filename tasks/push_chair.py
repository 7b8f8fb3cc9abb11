"""PushChair: push a chair under the dining table by its curved backrest.

Task description: a dining chair stands in front of a table with its backrest towards the
robot. The robot drives up to it, puts its closed hand, pointing forward, against the top of
the backrest and pushes the chair under the table by driving its base forward. The backrest
is curved and the chair slides on felt feet, so a straight push turns it: the expert watches
the chair's heading and shifts its contact point along the backrest to steer it straight.

Randomizations: the chair's place (15-35 cm in front of the table's edge, y +-18 cm) and yaw
(+-10 deg), the robot's start (its base 0.5-1.0 m back from the chair, y +-10 cm,
yaw +-10 deg).

Success conditions: the chair's centre at least 10 cm in under the table's edge and within
its legs sideways, its heading within 15 deg of the table's normal, upright, at rest, and no
robot geom touching it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import mujoco
import numpy as np

from faf_sim.control.motion import Segment
from faf_sim.control.rotations import mat_from_quat, quat_mul, yaw_quat
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.state_case import StateCase
from faf_sim.registry import register_task
from faf_sim.scene.props import attach_prop
from faf_sim.tasks._articulated import (
    FINGERTIP_OFFSET_M,
    TABLE_NEAR_EDGE_X_M,
    StagedExpert,
    Wait,
    attach_table,
    body_geoms,
    hand_quat,
    place_robot,
    robot_touches,
    settled_drive_s,
)

CHAIR = "chair"
CHAIR_FREE = "chair_free"
CHAIR_PUSH_SITE = "chair_push"

CHAIR_GAP_RANGE_M = (0.15, 0.35)  # seat front to the table's edge
CHAIR_HALF_M = 0.21
CHAIR_Y_RANGE_M = 0.18
CHAIR_YAW_RANGE_RAD = np.deg2rad(10.0)
BACKREST_BACK_M = 0.23  # chair centre to the back of the backrest

UNDER_DEPTH_M = 0.1  # chair centre this far past the table's edge
UNDER_HALF_WIDTH_M = 0.3  # chair centre within this of the table's centre sideways
ALIGNED_RAD = np.deg2rad(15.0)
UPRIGHT_COS = 0.95
AT_REST_M_S = 0.02
GOAL_DEPTH_M = 0.14  # where the expert pushes the chair's centre to (the backrest stops at ~0.15)

STEER_GAIN_M_PER_RAD = 0.6  # contact shift along the backrest per radian of heading error
STEER_LIMIT_M = 0.1
CENTRING_RAD_PER_M = 0.5  # heading wanted towards the table's centre line per metre off it
PUSH_LEAD_M = 0.04  # the hand's target runs this far ahead of the backrest


class PushChairExpert(StagedExpert):
    """Plays its stages, but steers the push itself: each step, it aims the hand a little
    past the backrest at a point shifted along it against the chair's heading error. Once
    the chair is in, it plays `retreat` before any stages left."""

    def __init__(self, env: PushChairEnv, retreat: Sequence[Segment | Wait], push_after: int = 0):
        super().__init__(env)
        self._push_after = push_after  # stages left when the push starts
        self._retreat = list(retreat)
        self._pushing = False
        self._push_steps = 0

    @property
    def done(self) -> bool:
        # Done only once the push has ended (`_push_after` is then -1) and the retreat played:
        # while it pushes, the segment player and the stage list are both empty.
        return self._push_after < 0 and super().done

    def act(self, obs: dict | None = None) -> np.ndarray:
        env: PushChairEnv = self.env
        if not self._pushing and self.player.done and len(self._stages) == self._push_after:
            self._pushing = True
        if self._pushing:
            self._push_steps += 1
            depth = env.chair_depth_m()
            if depth >= GOAL_DEPTH_M or self._push_steps > 200:
                self._pushing = False
                self._push_after = -1
                # Restart the player from the hand's last target, then retreat.
                self.player = type(self.player)(self.last_action[:7], 1.0, env.control_dt)
                self._stages = self._retreat + self._stages
            else:
                self.stage_name = "push the chair"
                self.last_action = np.concatenate([env.push_target(), [1.0]]).astype(np.float32)
                return self.last_action
        return super().act(obs)


@register_task("PushChair", max_episode_steps=400)
class PushChairEnv(FafEnv):
    """Put the chair away under the table (see the module docstring)."""

    head_tilt_rad = -0.45

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        attach_table(spec)
        attach_prop(spec, CHAIR, pos=[TABLE_NEAR_EDGE_X_M - 0.5, 0, 0])

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        m = self.model
        self._chair_id = m.body(CHAIR).id
        self._chair_geoms = body_geoms(m, self._chair_id)
        joint = m.joint(CHAIR_FREE).id
        self._free_qpos = m.jnt_qposadr[joint]
        self._free_dof = m.jnt_dofadr[joint]
        self._push_site = m.site(CHAIR_PUSH_SITE).id
        x = TABLE_NEAR_EDGE_X_M - CHAIR_HALF_M - rng.uniform(*CHAIR_GAP_RANGE_M)
        y = rng.uniform(-CHAIR_Y_RANGE_M, CHAIR_Y_RANGE_M)
        yaw = rng.uniform(-CHAIR_YAW_RANGE_RAD, CHAIR_YAW_RANGE_RAD)
        self.data.qpos[self._free_qpos : self._free_qpos + 7] = [x, y, 0.0, *yaw_quat(yaw)]
        place_robot(self, rng, x - BACKREST_BACK_M, y)
        self._push_drop_m = 0.05  # the expert's pushing height below the backrest's top

    def instruction(self) -> str:
        return "Put the chair away"

    # ------------------------------------------------------------------ chair state
    def chair_yaw_rad(self) -> float:
        R = self.data.xmat[self._chair_id].reshape(3, 3)
        return float(np.arctan2(R[1, 0], R[0, 0]))

    def chair_depth_m(self) -> float:
        """How far the chair's centre is in past the table's near edge [m]."""
        return float(self.data.xpos[self._chair_id][0] - TABLE_NEAR_EDGE_X_M)

    def _evaluate(self) -> dict[str, Any]:
        pos = self.data.xpos[self._chair_id]
        R = self.data.xmat[self._chair_id].reshape(3, 3)
        depth = self.chair_depth_m()
        yaw = self.chair_yaw_rad()
        upright = float(R[2, 2])
        speed = float(np.linalg.norm(self.data.qvel[self._free_dof : self._free_dof + 3]))
        touching = robot_touches(self, self._chair_geoms)
        under = depth >= UNDER_DEPTH_M and abs(pos[1]) <= UNDER_HALF_WIDTH_M
        aligned = abs(yaw) <= ALIGNED_RAD
        return {
            "success": bool(
                under and aligned and upright > UPRIGHT_COS and speed < AT_REST_M_S and not touching
            ),
            "chair_depth_m": depth,
            "chair_y_m": float(pos[1]),
            "chair_yaw_rad": yaw,
            "chair_upright_cos": upright,
            "chair_speed_m_s": speed,
            "robot_touches_chair": bool(touching),
        }

    # ------------------------------------------------------------------ expert
    def _hand_quat(self) -> np.ndarray:
        return hand_quat(0.0)

    def _backrest_point(self, along_m: float, out_m: float) -> np.ndarray:
        """World point on the backrest top, `along_m` sideways in the chair frame, `out_m`
        behind it (towards the robot)."""
        R = self.data.xmat[self._chair_id].reshape(3, 3)
        site = self.data.site_xpos[self._push_site]
        return site + R @ np.array([-out_m, along_m, 0.0]) - [0, 0, self._push_drop_m]

    def push_target(self) -> np.ndarray:
        """Hand target of the steered push: just past the backrest, towards the table."""
        # Steer the heading towards the table's centre line: pushing the backrest left of its
        # middle turns the chair clockwise.
        y_m = float(self.data.xpos[self._chair_id][1])
        heading_error = self.chair_yaw_rad() + np.clip(CENTRING_RAD_PER_M * y_m, -0.15, 0.15)
        along = float(np.clip(STEER_GAIN_M_PER_RAD * heading_error, -STEER_LIMIT_M, STEER_LIMIT_M))
        point = self._backrest_point(along, -PUSH_LEAD_M)
        approach = mat_from_quat(self._hand_quat())[:, 2]
        return np.concatenate([point - FINGERTIP_OFFSET_M * approach, self._hand_quat()])

    def make_expert(self, rng: np.random.Generator) -> PushChairExpert:
        slow = 1.0 / rng.uniform(0.8, 1.2)
        self._push_drop_m = rng.uniform(0.03, 0.07)  # below the backrest's top
        quat = self._hand_quat()
        approach = mat_from_quat(quat)[:, 2]

        def tip_pose(point: np.ndarray) -> np.ndarray:
            return np.concatenate([point - FINGERTIP_OFFSET_M * approach, quat])

        standoff = self._backrest_point(rng.uniform(-0.02, 0.02), rng.uniform(0.08, 0.12))
        retreat = [
            Segment(None, rng.uniform(0.2, 0.5), name="pause"),
            Segment(lambda: tip_pose(self._backrest_point(0.0, 0.15)), 1.5 * slow, name="back off"),
            Segment(None, 1.0, name="hold"),
        ]
        expert = PushChairExpert(self, retreat)
        expert.plan(
            [
                Segment(
                    tip_pose(standoff),
                    settled_drive_s(self, standoff) * slow,
                    gripper=1.0,
                    name="reach the backrest",
                ),
                Wait(expert.ee_reached(0.015), 4.0, name="wait for the base"),
                Segment(
                    lambda: tip_pose(self._backrest_point(0.0, 0.01)),
                    1.0 * slow,
                    name="touch the backrest",
                ),
            ]
        )
        return expert

    # ------------------------------------------------------------------ test states
    def state_cases(self) -> list[StateCase]:
        def put_chair(depth_m: float, y_m: float, yaw_rad: float) -> Callable[[FafEnv], None]:
            def apply(env: FafEnv) -> None:
                x = TABLE_NEAR_EDGE_X_M + depth_m
                env.data.qpos[env._free_qpos : env._free_qpos + 7] = [
                    x,
                    y_m,
                    0.0,
                    *yaw_quat(yaw_rad),
                ]
                env.data.qvel[env._free_dof : env._free_dof + 6] = 0.0

            return apply

        def tipped(env: FafEnv) -> None:
            put_chair(0.18, 0.0, 0.0)(env)
            adr = env._free_qpos
            tilt = np.array([np.cos(0.2), 0.0, np.sin(0.2), 0.0])  # 23 deg about y
            env.data.qpos[adr + 3 : adr + 7] = quat_mul(env.data.qpos[adr + 3 : adr + 7], tilt)
            env.data.qpos[adr + 2] = 0.05

        return [
            StateCase("chair under the table, aligned", True, put_chair(0.18, 0.05, 0.1)),
            StateCase("chair 2 cm short of under", False, put_chair(UNDER_DEPTH_M - 0.02, 0, 0)),
            StateCase(
                "chair under but turned 20 deg", False, put_chair(0.18, 0.0, np.deg2rad(20.0))
            ),
            StateCase("chair under but tipped over", False, tipped),
        ]
