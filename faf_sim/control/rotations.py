"""Quaternion helpers (MuJoCo's wxyz convention everywhere)."""

from __future__ import annotations

import mujoco
import numpy as np


def quat_from_mat(mat: np.ndarray) -> np.ndarray:
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.asarray(mat, dtype=float).reshape(9))
    return quat


def mat_from_quat(quat: np.ndarray) -> np.ndarray:
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty(4)
    mujoco.mju_mulQuat(out, np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    return out


def yaw_quat(yaw_rad: float) -> np.ndarray:
    """Rotation about world z."""
    return np.array([np.cos(yaw_rad / 2), 0.0, 0.0, np.sin(yaw_rad / 2)])


def top_down_grasp_quat(yaw_rad: float) -> np.ndarray:
    """Grasp-site orientation with the approach axis (z) pointing down and the fingers closing
    along the world direction (-sin yaw, cos yaw, 0), i.e. the hand's x axis at `yaw_rad`.
    """
    # Approach z = -world z; x = (cos yaw, sin yaw, 0); y = z cross x.
    x = np.array([np.cos(yaw_rad), np.sin(yaw_rad), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    y = np.cross(z, x)
    return quat_from_mat(np.stack([x, y, z], axis=1))


def front_grasp_quat(yaw_rad: float, pitch_down_rad: float = 0.0) -> np.ndarray:
    """Grasp-site orientation approaching horizontally along heading `yaw_rad` (tilted down by
    `pitch_down_rad`), palm x up, fingers closing horizontally.
    """
    c, s = np.cos(pitch_down_rad), np.sin(pitch_down_rad)
    heading = np.array([np.cos(yaw_rad), np.sin(yaw_rad), 0.0])
    z = c * heading + np.array([0.0, 0.0, -s])
    x = s * heading + np.array([0.0, 0.0, c])
    y = np.cross(z, x)
    return quat_from_mat(np.stack([x, y, z], axis=1))
