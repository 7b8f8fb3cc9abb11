"""Whole-body differential IK with mink: base x/y/yaw and the five arm joints solved together.

The solver runs on a reduced copy of the robot model that keeps only the 8 IK joints (head,
torso and fingers become rigid), so that props with free joints in the task scene never enter
the QP. Each control step solves one velocity QP over the control period: a frame task on the
grasp site, a weak posture task, a damping task that makes the base costlier than the arm
(the arm moves before the base does), joint-position limits and velocity limits (DESIGN §5).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from faf_sim.robot import constants as C
from faf_sim.scene.assets import asset_path


@dataclass(frozen=True)
class IKConfig:
    """Weights and gains of the whole-body IK."""

    position_cost: float = 1.0  # frame task, per metre of error
    orientation_cost: float = 0.5  # frame task, per radian of error
    posture_cost: float = 1e-3  # pull of the arm towards the ready posture
    base_damping: float = 2.0  # velocity cost of base x/y [per m] (arm joints: arm_damping)
    base_yaw_damping: float | None = None  # velocity cost of base yaw [per rad]; None: base_damping
    arm_damping: float = 0.02
    lm_damping: float = 1e-3  # Levenberg-Marquardt damping of the frame task
    solver: str = "daqp"
    iterations: int = 1  # QP solves per control step, each over dt / iterations


@dataclass(frozen=True)
class IKResult:
    q: np.ndarray  # (8,) joint targets in the order of C.IK_JOINTS
    reached_pose: np.ndarray  # (7,) grasp-site pose at q (kinematics), wxyz
    pos_residual_m: float  # |target - reached| position
    rot_residual_rad: float  # angle between target and reached orientation


def build_ik_model() -> mujoco.MjModel:
    """The robot with only the IK joints left movable."""
    spec = mujoco.MjSpec.from_file(str(asset_path("hsr", "hsr.xml")))
    for key in list(spec.keys):
        spec.delete(key)
    for element in list(spec.actuators) + list(spec.equalities) + list(spec.excludes):
        spec.delete(element)
    for joint in list(spec.joints):
        if joint.name not in C.IK_JOINTS:
            spec.delete(joint)
    return spec.compile()


class WholeBodyIK:
    """Differential IK for the grasp site over C.IK_JOINTS."""

    def __init__(self, config: IKConfig | None = None):
        import mink  # imported here: its QP stack costs ~0.4 s, and `import faf_sim` must not

        self._mink = mink
        self.config = config or IKConfig()
        self.model = build_ik_model()
        names = [self.model.joint(i).name for i in range(self.model.njnt)]
        if tuple(names) != C.IK_JOINTS:
            raise RuntimeError(f"IK model joints {names} differ from {C.IK_JOINTS}")
        self.configuration = mink.Configuration(self.model)
        cfg = self.config
        self.frame_task = mink.FrameTask(
            C.GRASP_SITE,
            "site",
            position_cost=cfg.position_cost,
            orientation_cost=cfg.orientation_cost,
            lm_damping=cfg.lm_damping,
        )
        posture_cost = np.full(self.model.nv, cfg.posture_cost)
        posture_cost[: len(C.BASE_JOINTS)] = 0.0  # the base has no preferred place
        self.posture_task = mink.PostureTask(self.model, cost=posture_cost)
        self.posture_task.set_target(np.array([C.READY_QPOS[n] for n in C.IK_JOINTS]))
        damping = np.full(self.model.nv, cfg.arm_damping)
        damping[:2] = cfg.base_damping
        damping[2] = cfg.base_damping if cfg.base_yaw_damping is None else cfg.base_yaw_damping
        self.damping_task = mink.DampingTask(self.model, cost=damping)
        self.limits = [
            mink.ConfigurationLimit(self.model),
            mink.VelocityLimit(self.model, {n: C.VELOCITY_LIMITS[n] for n in C.IK_JOINTS}),
        ]

    def solve(self, q: np.ndarray, target_pose: np.ndarray, dt: float) -> IKResult:
        """Joint targets one control period `dt` [s] ahead, moving towards `target_pose`.

        q: (8,) current joint positions in the order of C.IK_JOINTS.
        target_pose: (7,) grasp-site target in the world frame, position and unit quaternion wxyz.
        """
        mink = self._mink
        self.configuration.update(np.asarray(q, dtype=float))
        target = mink.SE3.from_rotation_and_translation(
            mink.SO3(np.asarray(target_pose[3:], dtype=float)), np.asarray(target_pose[:3])
        )
        self.frame_task.set_target(target)
        tasks = [self.frame_task, self.posture_task, self.damping_task]
        step = dt / self.config.iterations
        for _ in range(self.config.iterations):
            velocity = mink.solve_ik(
                self.configuration, tasks, step, self.config.solver, limits=self.limits
            )
            self.configuration.integrate_inplace(velocity, step)
        q_next = self.configuration.q.copy()
        reached = self.site_pose()
        return IKResult(
            q=q_next,
            reached_pose=reached,
            pos_residual_m=float(np.linalg.norm(target_pose[:3] - reached[:3])),
            rot_residual_rad=quat_angle(target_pose[3:], reached[3:]),
        )

    def site_pose(self) -> np.ndarray:
        """(7,) grasp-site pose at the IK configuration's current q."""
        data = self.configuration.data
        site = self.model.site(C.GRASP_SITE).id
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, data.site_xmat[site])
        return np.concatenate([data.site_xpos[site], quat])


def quat_angle(q1: np.ndarray, q2: np.ndarray) -> float:
    """Rotation angle [rad] between two unit quaternions (wxyz)."""
    dot = abs(float(np.dot(q1, q2)))
    return 2.0 * float(np.arccos(min(1.0, dot)))
