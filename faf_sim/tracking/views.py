"""The renders that tracking needs from one camera: RGB, depth and per-pixel object ids.

`CameraRenderer.segmentation` keeps geoms only; tracking also needs flex pixels (cloth), so it
reads MuJoCo's segmentation render (object id and type per pixel) itself. One scene update
gives both the RGB and the depth of a frame.
"""

from __future__ import annotations

import mujoco
import numpy as np

from faf_sim.cameras.rendering import CameraRenderer

OBJ_GEOM = int(mujoco.mjtObj.mjOBJ_GEOM)
OBJ_FLEX = int(mujoco.mjtObj.mjOBJ_FLEX)


class CameraViews:
    """Renders of a model's cameras at image_px x image_px (square images)."""

    def __init__(self, model: mujoco.MjModel, image_px: int):
        self.image_px = int(image_px)
        self._camera_renderer = CameraRenderer(model, image_px, image_px)
        self._renderer = self._camera_renderer.renderer

    def rgb(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """(R, R, 3) uint8."""
        return self._camera_renderer.rgb(data, camera)

    def rgb_depth(self, data: mujoco.MjData, camera: str) -> tuple[np.ndarray, np.ndarray]:
        """(R, R, 3) uint8 and (R, R) float32 depth along the optical axis [m] of one scene."""
        return self._camera_renderer.rgb_depth(data, camera)

    def objects(self, data: mujoco.MjData, camera: str) -> tuple[np.ndarray, np.ndarray]:
        """(R, R) int32 object id and (R, R) int32 mjtObj type per pixel (-1, -1 where none)."""
        self._renderer.enable_segmentation_rendering()
        try:
            self._renderer.update_scene(data, camera)
            seg = self._renderer.render()
        finally:
            self._renderer.disable_segmentation_rendering()
        return seg[..., 0].astype(np.int32), seg[..., 1].astype(np.int32)

    def close(self) -> None:
        self._camera_renderer.close()


def geom_mask(obj_id: np.ndarray, obj_type: np.ndarray, geom_ids: np.ndarray) -> np.ndarray:
    """(R, R) uint8: 1 on pixels showing one of `geom_ids`, else 0."""
    on_geom = (obj_type == OBJ_GEOM) & np.isin(obj_id, np.asarray(geom_ids, dtype=np.int64))
    return on_geom.astype(np.uint8)
