"""Offscreen rendering of RGB, depth and segmentation at the control rate.

One `mujoco.Renderer` per image size is kept and reused. Shadows, reflections and multisample
anti-aliasing are off by default: on a CPU with Mesa, shadows cost ~75 ms a frame and 4x MSAA
triples the cost of a 128 px frame (measured: ~25 ms with it, ~7 ms without).
"""

from __future__ import annotations

import mujoco
import numpy as np


def make_fast(model: mujoco.MjModel) -> None:
    """Turn off the costly effects (shadows, reflections, MSAA, fine tessellation) in a compiled model."""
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

    def rgb(self, data: mujoco.MjData, camera: str | int | mujoco.MjvCamera) -> np.ndarray:
        """(H, W, 3) uint8."""
        self._renderer.update_scene(data, camera)
        return self._renderer.render()

    def depth(self, data: mujoco.MjData, camera: str | int | mujoco.MjvCamera) -> np.ndarray:
        """(H, W) float32 depth along the optical axis [m]."""
        self._renderer.enable_depth_rendering()
        try:
            self._renderer.update_scene(data, camera)
            return self._renderer.render().astype(np.float32)
        finally:
            self._renderer.disable_depth_rendering()

    def segmentation(self, data: mujoco.MjData, camera: str | int | mujoco.MjvCamera) -> np.ndarray:
        """(H, W) int32 geom id per pixel, -1 where no geom (background, skybox)."""
        self._renderer.enable_segmentation_rendering()
        try:
            self._renderer.update_scene(data, camera)
            seg = self._renderer.render()
        finally:
            self._renderer.disable_segmentation_rendering()
        geom_ids = seg[..., 0].astype(np.int32)
        geom_ids[seg[..., 1] != int(mujoco.mjtObj.mjOBJ_GEOM)] = -1
        return geom_ids

    def close(self) -> None:
        self._renderer.close()
