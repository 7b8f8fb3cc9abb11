"""ReachTarget: move the grasp site to a randomized pose above a table.

A warm-up task that exercises the whole stack (robot, whole-body IK, cameras, success check)
before the household tasks; not one of the paper's 13.

Randomized: the target position (x 0.45-0.8 m, y +-0.3 m, 0.08-0.2 m above the 0.72 m table:
a top-down hand cannot reach higher than ~0.93 m, the wrist flex limit stops it),
its yaw (+-60 deg about a top-down grasp), the robot's start (x, y +-5 cm, yaw +-10 deg).
Success: the grasp site within 2 cm and 10 deg of the target (the site's physical pose).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from faf_sim.control.ik import quat_angle
from faf_sim.control.motion import Segment
from faf_sim.control.rotations import top_down_grasp_quat
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.expert import SegmentExpert
from faf_sim.registry import register_task

TABLE_TOP_Z_M = 0.72
TABLE_CENTER_X_M = 0.85
SUCCESS_POS_M = 0.02
SUCCESS_ROT_RAD = np.deg2rad(10.0)


@register_task("ReachTarget", max_episode_steps=100, benchmark=False)
class ReachTargetEnv(FafEnv):
    head_tilt_rad = -0.55

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        table = spec.worldbody.add_body(name="table", pos=[TABLE_CENTER_X_M, 0, 0])
        table.add_geom(
            name="table_top",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.3, 0.5, 0.02],
            pos=[0, 0, TABLE_TOP_Z_M - 0.02],
            rgba=[0.55, 0.4, 0.28, 1],
        )
        for i, (x, y) in enumerate([(-0.26, -0.46), (-0.26, 0.46), (0.26, -0.46), (0.26, 0.46)]):
            table.add_geom(
                name=f"table_leg{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.02, 0.02, (TABLE_TOP_Z_M - 0.04) / 2],
                pos=[x, y, (TABLE_TOP_Z_M - 0.04) / 2],
                rgba=[0.4, 0.3, 0.2, 1],
            )
        spec.worldbody.add_site(
            name="reach_target",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.02, 0.005, 0.005],
            rgba=[0.1, 0.8, 0.2, 0.8],
        )

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        self.target_pose = np.concatenate(
            [
                [
                    rng.uniform(0.45, 0.8),
                    rng.uniform(-0.3, 0.3),
                    TABLE_TOP_Z_M + rng.uniform(0.08, 0.2),
                ],
                top_down_grasp_quat(rng.uniform(-np.pi / 3, np.pi / 3)),
            ]
        )
        site = self.model.site("reach_target").id
        self.model.site_pos[site] = self.target_pose[:3]
        self.model.site_quat[site] = self.target_pose[3:]
        start = {
            "base_x": rng.uniform(-0.05, 0.05),
            "base_y": rng.uniform(-0.05, 0.05),
            "base_yaw": rng.uniform(-np.pi / 18, np.pi / 18),
        }
        self.set_robot_qpos(start)

    def _evaluate(self) -> dict[str, Any]:
        ee = self.ee_pose()
        pos_err = float(np.linalg.norm(ee[:3] - self.target_pose[:3]))
        rot_err = quat_angle(ee[3:], self.target_pose[3:])
        return {
            "success": pos_err < SUCCESS_POS_M and rot_err < SUCCESS_ROT_RAD,
            "target_pos_error_m": pos_err,
            "target_rot_error_rad": rot_err,
        }

    def make_expert(self, rng: np.random.Generator) -> SegmentExpert:
        duration = rng.uniform(2.0, 3.0)
        return SegmentExpert(
            self,
            [
                Segment(self.target_pose.copy(), duration, gripper=0.0, name="reach"),
                Segment(None, 1.5, name="hold"),  # wait for the base and arm to settle
            ],
        )
