"""Index views of the robot inside a compiled model: ids resolved once, never hard-coded."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from faf_sim.robot import constants as C


@dataclass(frozen=True)
class RobotIndex:
    """qpos/qvel addresses and ids of the robot's elements in one MjModel."""

    qpos_adr: np.ndarray  # (11,) qpos address of each joint of C.JOINTS
    dof_adr: np.ndarray  # (11,) qvel address of each joint of C.JOINTS
    actuator_ids: np.ndarray  # (11,) actuator of each joint of C.JOINTS
    mimic_qpos_adr: np.ndarray  # (4,) torso and finger mimic joints
    grasp_site_id: int
    base_body_id: int
    ee_geom_ids: np.ndarray  # geoms of the end-effector bodies
    robot_geom_ids: np.ndarray  # every geom of the robot's subtree

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> RobotIndex:
        def joint(name: str) -> int:
            return model.joint(name).id

        joints = [joint(name) for name in C.JOINTS]
        mimic = [joint(name) for name in (C.TORSO_JOINT, *C.FINGER_MIMIC_JOINTS)]
        ee_bodies = {model.body(name).id for name in C.EE_BODIES}
        base = model.body(C.BASE_BODY).id
        robot_bodies = {b for b in range(model.nbody) if _has_ancestor(model, b, base)}
        return cls(
            qpos_adr=model.jnt_qposadr[joints].copy(),
            dof_adr=model.jnt_dofadr[joints].copy(),
            actuator_ids=np.array([model.actuator(name).id for name in C.ACTUATORS]),
            mimic_qpos_adr=model.jnt_qposadr[mimic].copy(),
            grasp_site_id=model.site(C.GRASP_SITE).id,
            base_body_id=base,
            ee_geom_ids=np.array(
                [g for g in range(model.ngeom) if model.geom_bodyid[g] in ee_bodies]
            ),
            robot_geom_ids=np.array(
                [g for g in range(model.ngeom) if model.geom_bodyid[g] in robot_bodies]
            ),
        )

    def qpos(self, data: mujoco.MjData) -> np.ndarray:
        """(11,) joint positions in the order of C.JOINTS [m, rad]."""
        return data.qpos[self.qpos_adr].copy()

    def qvel(self, data: mujoco.MjData) -> np.ndarray:
        """(11,) joint velocities in the order of C.JOINTS [m/s, rad/s]."""
        return data.qvel[self.dof_adr].copy()

    def set_qpos(self, model: mujoco.MjModel, data: mujoco.MjData, q: dict[str, float]) -> None:
        """Write joint positions by name, keep the mimic joints consistent, zero velocities."""
        for name, value in q.items():
            data.qpos[self.qpos_adr[C.JOINTS.index(name)]] = value
        lift = data.qpos[self.qpos_adr[C.JOINTS.index("arm_lift_joint")]]
        hand = data.qpos[self.qpos_adr[C.JOINTS.index(C.GRIPPER_JOINT)]]
        torso, l_distal, r_proximal, r_distal = self.mimic_qpos_adr
        data.qpos[torso] = 0.5 * lift
        data.qpos[r_proximal] = hand
        data.qpos[l_distal] = data.qpos[r_distal] = -0.087 - hand
        data.qvel[self.dof_adr] = 0.0

    def ee_pose(self, data: mujoco.MjData) -> np.ndarray:
        """(7,) grasp-site pose in the world frame: position [m] and quaternion (wxyz)."""
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, data.site_xmat[self.grasp_site_id])
        if quat[0] < 0:  # one hemisphere, so that equal poses give equal observations
            quat = -quat
        return np.concatenate([data.site_xpos[self.grasp_site_id], quat])


def _has_ancestor(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = model.body_parentid[body]
    return ancestor == 0
