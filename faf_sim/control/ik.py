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

FROZEN_BASE_DAMPING = 1e3  # base velocity cost of the arm-only pass of solve_split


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
    # how far the base's commanded position may lead its measured one as the start of the
    # kinematic pass of solve_split [m, rad]: the lag of free driving at the velocity limits
    # stays within it, a base pushed against furniture does not
    base_leash_m: float = 0.01
    base_leash_rad: float = 0.02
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
        # The arm-only pass of `solve_split`: the base's velocity cost so high that the QP
        # leaves it where the kinematic pass put it.
        cfg_leash = (cfg.base_leash_m, cfg.base_leash_m, cfg.base_leash_rad)
        self._leash = np.array(cfg_leash)
        frozen = damping.copy()
        frozen[: len(C.BASE_JOINTS)] = FROZEN_BASE_DAMPING
        self.frozen_base_task = mink.DampingTask(self.model, cost=frozen)

    def solve_split(
        self, q_command: np.ndarray, q_measured: np.ndarray, target_pose: np.ndarray, dt: float
    ) -> IKResult:
        """Joint targets for `target_pose` from both the commanded and the measured joints.

        The base comes from a kinematic pass that starts at the last commanded joints (the
        base at most `base_leash_*` ahead of where it is): its residual closes as the commanded
        configuration reaches the target, so the base goes where the free-space solution puts
        it and no further, whatever holds the hand back. The arm comes from a second pass that
        starts at the measured joints with the base held there, so that a lagging or loaded arm
        and a base held back by contact (CloseBox's base against the box) are still made up for
        by the arm (the integral action of feedback from measured joints), the arm one
        velocity-limited step ahead of where it is. From the measured joints alone, a hand held
        back by contact (a target a few cm into a table) leaves a residual that never closes,
        and the IK integrates it into base motion step after step: on ReachTarget seed 6,
        3.5 cm into the table, 43 deg of base yaw and 0.5 m of travel in 20 s
        (tests/test_ik.py). From the commanded joints alone, a base held back by contact is
        taken to be where it was sent, and the hand falls short by as much.
        """
        base = len(C.BASE_JOINTS)
        q_measured = np.asarray(q_measured, dtype=float)
        lead = np.clip(q_command[:base] - q_measured[:base], -self._leash, self._leash)
        q_start = np.concatenate([q_measured[:base] + lead, q_command[base:]])
        kinematic = self.solve(q_start, target_pose, dt)
        arm = self.solve(q_measured, target_pose, dt, damping_task=self.frozen_base_task)
        q = np.concatenate([kinematic.q[:base], arm.q[base:]])
        self.configuration.update(q)
        reached = self.site_pose()
        return IKResult(
            q=q,
            reached_pose=reached,
            pos_residual_m=float(np.linalg.norm(target_pose[:3] - reached[:3])),
            rot_residual_rad=quat_angle(target_pose[3:], reached[3:]),
        )

    def solve(
        self, q: np.ndarray, target_pose: np.ndarray, dt: float, damping_task=None
    ) -> IKResult:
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
        tasks = [self.frame_task, self.posture_task, damping_task or self.damping_task]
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
