"""Offscreen rendering of RGB, depth and segmentation at the control rate.

One `mujoco.Renderer` per image size is kept and reused. Shadows, reflections and multisample
anti-aliasing are off by default: on a CPU with Mesa, shadows cost ~75 ms a frame and 4x MSAA
triples the cost of a 128 px frame (measured: ~25 ms with it, ~7 ms without).
"""

from __future__ import annotations

import mujoco
import numpy as np

from faf_sim.robot import constants as C


def make_fast(model: mujoco.MjModel) -> None:
    """Turn off costly effects in a compiled model: shadows, reflections, MSAA, fine meshes."""
    model.light_castshadow[:] = 0
    model.mat_reflectance[:] = 0.0
    model.vis.quality.shadowsize = 0
    model.vis.quality.offsamples = 0
    # Coarser tessellation of cylinders, capsules and spheres: invisible at 128-256 px and ~15%
    # less CPU time a frame with llvmpipe (measured 7.5 -> 6.3 ms at 128 px).
    model.vis.quality.numslices = 16
    model.vis.quality.numstacks = 8


class CameraRenderer:
    """Renders named cameras of one model at a fixed square or rectangular size."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int):
        if model.vis.global_.offwidth < width or model.vis.global_.offheight < height:
            model.vis.global_.offwidth = max(width, model.vis.global_.offwidth)
            model.vis.global_.offheight = max(height, model.vis.global_.offheight)
        self.width, self.height = width, height
        self._renderer = mujoco.Renderer(model, height=height, width=width)
        self._model = model
        # MuJoCo's default groups (0-2: world, robot, visuals; 3 holds the props' collision
        # twins of their visuals and stays hidden) plus the robot's head group, which is left
        # out of the cameras that sit in or behind the head.
        self._option_all = mujoco.MjvOption()
        self._option_all.geomgroup[C.HEAD_GEOM_GROUP] = 1
        self._option_no_head = mujoco.MjvOption()
        self._option_no_head.geomgroup[C.HEAD_GEOM_GROUP] = 0
        self._no_head_cams = {
            model.camera(name).id
            for name in C.SELF_OCCLUDING_CAMERAS
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name) >= 0
        }

    def _update(self, data: mujoco.MjData, camera) -> None:
        if isinstance(camera, str):
            cam_id = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        else:
            cam_id = camera if isinstance(camera, int) else -2
        option = self._option_no_head if cam_id in self._no_head_cams else self._option_all
        self._renderer.update_scene(data, camera, scene_option=option)

    @property
    def renderer(self) -> mujoco.Renderer:
        """The underlying `mujoco.Renderer` (for modes this class does not wrap)."""
        return self._renderer

    def rgb(self, data: mujoco.MjData, camera: str | int | mujoco.MjvCamera) -> np.ndarray:
        """(H, W, 3) uint8."""
        self._update(data, camera)
        return self._renderer.render()

    def depth(self, data: mujoco.MjData, camera: str | int | mujoco.MjvCamera) -> np.ndarray:
        """(H, W) float32 depth along the optical axis [m]."""
        self._renderer.enable_depth_rendering()
        try:
            self._update(data, camera)
            return self._renderer.render().astype(np.float32)
        finally:
            self._renderer.disable_depth_rendering()

    def rgb_depth(
        self, data: mujoco.MjData, camera: str | int | mujoco.MjvCamera
    ) -> tuple[np.ndarray, np.ndarray]:
        """(H, W, 3) uint8 and (H, W) float32 depth [m] read from ONE render.

        `depth()` renders again with segmentation flags, as `mujoco.Renderer` does; reading the
        depth buffer of the colour render instead halves the cost of an RGB-D frame and gives
        the same depth (tests/test_rendering.py).
        """
        r = self._renderer
        self._update(data, camera)
        r._gl_context.make_current()
        mujoco.mjr_render(r._rect, r._scene, r._mjr_context)
        rgb = np.empty((self.height, self.width, 3), dtype=np.uint8)
        z_buffer = np.empty((self.height, self.width), dtype=np.float32)
        mujoco.mjr_readPixels(rgb, z_buffer, r._rect, r._mjr_context)
        return np.flipud(rgb).copy(), np.flipud(self._metric_depth(r, z_buffer)).copy()

    @staticmethod
    def _metric_depth(r: mujoco.Renderer, z_buffer: np.ndarray) -> np.ndarray:
        """OpenGL reversed-Z buffer -> depth along the optical axis [m] (perspective cameras)."""
        extent = r.model.stat.extent
        zfar = np.float32(r.model.vis.map.zfar * extent)
        znear = np.float32(r.model.vis.map.znear * extent)
        c_coef = -(zfar + znear) / (zfar - znear)
        d_coef = -(np.float32(2) * zfar * znear) / (zfar - znear)
        c_coef = np.float32(-0.5) * c_coef - np.float32(0.5)
        d_coef = np.float32(-0.5) * d_coef
        return (d_coef / (z_buffer.astype(np.float64) + c_coef)).astype(np.float32)

    def objects(
        self, data: mujoco.MjData, camera: str | int | mujoco.MjvCamera
    ) -> tuple[np.ndarray, np.ndarray]:
        """(H, W) int32 object id and (H, W) int32 mjtObj type per pixel (-1, -1 where none)."""
        self._renderer.enable_segmentation_rendering()
        try:
            self._update(data, camera)
            seg = self._renderer.render()
        finally:
            self._renderer.disable_segmentation_rendering()
        return seg[..., 0].astype(np.int32), seg[..., 1].astype(np.int32)

    def segmentation(self, data: mujoco.MjData, camera: str | int | mujoco.MjvCamera) -> np.ndarray:
        """(H, W) int32 geom id per pixel, -1 where no geom (background, flex)."""
        obj_id, obj_type = self.objects(data, camera)
        obj_id[obj_type != int(mujoco.mjtObj.mjOBJ_GEOM)] = -1
        return obj_id

    def close(self) -> None:
        self._renderer.close()
