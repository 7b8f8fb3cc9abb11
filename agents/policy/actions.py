"""What a policy predicts and sees of the robot, in the episode frame (numpy, no torch).

The **episode frame** is the robot base's frame at reset: origin at the base's (x, y) at
reset, x along its heading at reset, z up (the world's z). The flow camera `head_fixed` is fixed
to it (placed at the head camera's pose at reset), so a point's pixel in a flow and its
position in this frame relate the same way in every episode, whatever the robot's randomized
start; in the world frame they would shift with the start (5 degrees of start yaw move the
image by 5 degrees of the field of view). The base pose at reset is the robot's own odometry,
not privileged.

An `ee_pose` action `[x, y, z, qw, qx, qy, qz, gripper]` (world) becomes the 10-vector
`[p (3), r6 (6), gripper (1)]`: the position in the episode frame and the first two columns of
the rotation matrix (Zhou et al. 2019: continuous, and without the q / -q ambiguity of a
quaternion); decoding orthonormalizes r6 (Gram-Schmidt) back into a rotation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from faf_sim.control.rotations import quat_from_mat
from faf_sim.robot import constants as C

ACTION_DIM = 10  # p (3), r6 (6), gripper (1)
GRIPPER = 9  # index of the gripper command in the 10-vector
_BASE = [C.JOINTS.index(name) for name in C.BASE_JOINTS]
_ARM_HEAD = [C.JOINTS.index(name) for name in C.ARM_JOINTS + C.HEAD_JOINTS]


def quat_to_matrix(quat_wxyz: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions (wxyz) -> (..., 3, 3) rotation matrices."""
    q = np.asarray(quat_wxyz, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def matrix_to_quat(mat: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions (wxyz, w >= 0)."""
    m = np.asarray(mat, dtype=np.float64)
    quats = np.array([quat_from_mat(r) for r in m.reshape(-1, 3, 3)]).reshape(*m.shape[:-2], 4)
    return np.where(quats[..., :1] < 0, -quats, quats)


def matrix_to_r6(mat: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 6): the first two columns, column after column."""
    m = np.asarray(mat)
    return np.concatenate([m[..., :, 0], m[..., :, 1]], axis=-1)


def r6_to_matrix(r6: np.ndarray) -> np.ndarray:
    """(..., 6) -> (..., 3, 3): Gram-Schmidt on the two columns, the third their cross product."""
    r6 = np.asarray(r6, dtype=np.float64)
    a, b = r6[..., :3], r6[..., 3:]
    x = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-9)
    b = b - np.sum(x * b, axis=-1, keepdims=True) * x
    y = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), 1e-9)
    return np.stack([x, y, np.cross(x, y)], axis=-1)


@dataclass(frozen=True)
class EpisodeFrame:
    """The base's planar pose at reset: T_world_episode = (x, y, yaw)."""

    x_m: float
    y_m: float
    yaw_rad: float

    @classmethod
    def from_qpos(cls, qpos: np.ndarray) -> EpisodeFrame:
        """From a (11,) `qpos` observation (C.JOINTS order) taken at reset."""
        x, y, yaw = (float(v) for v in np.asarray(qpos)[_BASE])
        return cls(x, y, yaw)

    @property
    def rotation(self) -> np.ndarray:
        """(3, 3) R_world_episode."""
        c, s = np.cos(self.yaw_rad), np.sin(self.yaw_rad)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def position_in(self, p_world: np.ndarray) -> np.ndarray:
        """(..., 3) world points -> episode frame."""
        offset = np.asarray(p_world) - np.array([self.x_m, self.y_m, 0.0])
        return offset @ self.rotation  # R^T p, row vectors

    def position_out(self, p_episode: np.ndarray) -> np.ndarray:
        """(..., 3) episode-frame points -> world."""
        return np.asarray(p_episode) @ self.rotation.T + np.array([self.x_m, self.y_m, 0.0])


def encode_pose(frame: EpisodeFrame, pose_world: np.ndarray) -> np.ndarray:
    """(..., 7) world poses [p, quat wxyz] -> (..., 9) [p, r6] in the episode frame."""
    pose = np.asarray(pose_world, dtype=np.float64)
    rot = frame.rotation.T @ quat_to_matrix(pose[..., 3:7])
    return np.concatenate([frame.position_in(pose[..., :3]), matrix_to_r6(rot)], axis=-1)


def encode_actions(frame: EpisodeFrame, actions_world: np.ndarray) -> np.ndarray:
    """(..., 8) `ee_pose` actions (world) -> (..., 10) policy actions (episode frame)."""
    a = np.asarray(actions_world, dtype=np.float64)
    return np.concatenate([encode_pose(frame, a[..., :7]), a[..., 7:8]], axis=-1)


def decode_actions(frame: EpisodeFrame, actions: np.ndarray) -> np.ndarray:
    """(..., 10) policy actions (episode frame) -> (..., 8) `ee_pose` actions (world), the
    gripper clipped to [0, 1]."""
    a = np.asarray(actions, dtype=np.float64)
    rot = frame.rotation @ r6_to_matrix(a[..., 3:9])
    gripper = np.clip(a[..., 9:10], 0.0, 1.0)
    return np.concatenate([frame.position_out(a[..., :3]), matrix_to_quat(rot), gripper], -1)


ACTION_FRAMES = ("episode", "ee")  # PolicyConfig.action_frame


def to_ee_frame(ee: np.ndarray, actions: np.ndarray) -> np.ndarray:
    """(..., C, 10) episode-frame actions -> the same relative to `ee` (..., 9), the grasp
    site's pose [p, r6] (episode frame) when the chunk was predicted: p' = Rᵀ (p - p_ee),
    R' = Rᵀ R_a, the gripper as it is (UMI's relative trajectory, Chi et al. 2024)."""
    ee = np.asarray(ee, dtype=np.float64)[..., None, :]
    a = np.asarray(actions, dtype=np.float64)
    rot_ee = r6_to_matrix(ee[..., 3:9])  # (..., 1, 3, 3)
    p = np.einsum("...ji,...j->...i", rot_ee, a[..., :3] - ee[..., :3])
    rot = np.swapaxes(rot_ee, -1, -2) @ r6_to_matrix(a[..., 3:9])
    return np.concatenate([p, matrix_to_r6(rot), a[..., 9:10]], axis=-1)


def from_ee_frame(ee: np.ndarray, actions: np.ndarray) -> np.ndarray:
    """The inverse of `to_ee_frame`: (..., C, 10) actions relative to `ee` -> episode frame."""
    ee = np.asarray(ee, dtype=np.float64)[..., None, :]
    a = np.asarray(actions, dtype=np.float64)
    rot_ee = r6_to_matrix(ee[..., 3:9])
    p = np.einsum("...ij,...j->...i", rot_ee, a[..., :3]) + ee[..., :3]
    rot = rot_ee @ r6_to_matrix(a[..., 3:9])
    return np.concatenate([p, matrix_to_r6(rot), a[..., 9:10]], axis=-1)


def robot_state(frame: EpisodeFrame, qpos: np.ndarray, ee_pose: np.ndarray, gripper) -> np.ndarray:
    """(..., 21) policy state s_t: the grasp-site pose in the episode frame [p, r6] (9), the
    gripper opening (1), the base pose in the episode frame [x, y, cos yaw, sin yaw] (4) and
    the arm and head joints (7) [m, rad]. All from the robot's own sensors and odometry."""
    qpos = np.asarray(qpos, dtype=np.float64)
    base = qpos[..., _BASE]
    xy = frame.position_in(np.concatenate([base[..., :2], np.zeros_like(base[..., :1])], -1))
    yaw = base[..., 2] - frame.yaw_rad
    return np.concatenate(
        [
            encode_pose(frame, ee_pose),
            np.asarray(gripper, dtype=np.float64).reshape(*qpos.shape[:-1], 1),
            xy[..., :2],
            np.cos(yaw)[..., None],
            np.sin(yaw)[..., None],
            qpos[..., _ARM_HEAD],
        ],
        axis=-1,
    )


STATE_DIM = 21
