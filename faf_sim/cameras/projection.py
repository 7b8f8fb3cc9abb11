"""Pinhole model of MuJoCo cameras: intrinsics, OpenCV-convention poses, world -> pixel.

Pixel coordinates (u, v) have u to the right and v down, with (0, 0) the top-left corner of the
top-left pixel, so the centre of pixel (row i, column j) is (j + 0.5, i + 0.5). This is how
MuJoCo's renderer samples the image: `project_points` and `mujoco.Renderer` agree.
"""

from __future__ import annotations

import mujoco
import numpy as np

# MuJoCo cameras look along -z with y up; OpenCV cameras look along +z with y down.
_MJ_TO_CV = np.diag([1.0, -1.0, -1.0])


def intrinsics(model: mujoco.MjModel, camera: str | int, width: int, height: int) -> np.ndarray:
    """(3, 3) intrinsic matrix K [px] of `camera` rendered at width x height."""
    cam_id = model.camera(camera).id
    fovy_rad = np.deg2rad(model.cam_fovy[cam_id])
    f = 0.5 * height / np.tan(0.5 * fovy_rad)
    return np.array([[f, 0.0, 0.5 * width], [0.0, f, 0.5 * height], [0.0, 0.0, 1.0]])


def T_world_cam(data: mujoco.MjData, camera: str | int) -> np.ndarray:
    """(4, 4) pose of `camera` in the world, OpenCV axes (x right, y down, z forward)."""
    cam = data.cam(camera)
    T = np.eye(4)
    T[:3, :3] = cam.xmat.reshape(3, 3) @ _MJ_TO_CV
    T[:3, 3] = cam.xpos
    return T


def project(
    points_world: np.ndarray, K: np.ndarray, T_wc: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Project world points into pixels.

    points_world: (..., 3) [m]. Returns uv_px (..., 2) and depth_m (...,) along the optical axis
    (negative behind the camera, where uv is meaningless).
    """
    R = T_wc[:3, :3]
    p_cam = (np.asarray(points_world) - T_wc[:3, 3]) @ R  # (..., 3) = R^T (p - t)
    depth = p_cam[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = p_cam[..., :2] / depth[..., None]
    uv = uv * np.array([K[0, 0], K[1, 1]]) + np.array([K[0, 2], K[1, 2]])
    return uv, depth


def project_points(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    camera: str | int,
    points_world: np.ndarray,
    width: int,
    height: int,
) -> tuple[np.ndarray, np.ndarray]:
    """World points (..., 3) [m] -> pixels (..., 2) and depth (...,) [m] in `camera`'s image."""
    return project(
        points_world, intrinsics(model, camera, width, height), T_world_cam(data, camera)
    )


def unproject(
    uv_px: np.ndarray, depth_m: np.ndarray, K: np.ndarray, T_wc: np.ndarray
) -> np.ndarray:
    """Pixels (..., 2) with depth along the optical axis (...,) [m] -> world points (..., 3)."""
    uv = np.asarray(uv_px, dtype=float)
    x = (uv[..., 0] - K[0, 2]) / K[0, 0]
    y = (uv[..., 1] - K[1, 2]) / K[1, 1]
    p_cam = np.stack([x, y, np.ones_like(x)], axis=-1) * np.asarray(depth_m)[..., None]
    return p_cam @ T_wc[:3, :3].T + T_wc[:3, 3]
