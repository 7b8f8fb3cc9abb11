"""The renders that tracking needs from one camera: RGB, depth and per-pixel object ids.

A square-image view of `faf_sim.cameras.rendering.CameraRenderer`: tracking needs flex pixels
(cloth) as well as geoms, so it reads object ids with their types; one render gives both the
RGB and the depth of a frame.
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

    def rgb(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """(R, R, 3) uint8."""
        return self._camera_renderer.rgb(data, camera)

    def rgb_depth(self, data: mujoco.MjData, camera: str) -> tuple[np.ndarray, np.ndarray]:
        """(R, R, 3) uint8 and (R, R) float32 depth along the optical axis [m] of one scene."""
        return self._camera_renderer.rgb_depth(data, camera)

    def objects(self, data: mujoco.MjData, camera: str) -> tuple[np.ndarray, np.ndarray]:
        """(R, R) int32 object id and (R, R) int32 mjtObj type per pixel (-1, -1 where none)."""
        return self._camera_renderer.objects(data, camera)

    def close(self) -> None:
        self._camera_renderer.close()


def geom_mask(obj_id: np.ndarray, obj_type: np.ndarray, geom_ids: np.ndarray) -> np.ndarray:
    """(R, R) uint8: 1 on pixels showing one of `geom_ids`, else 0."""
    on_geom = (obj_type == OBJ_GEOM) & np.isin(obj_id, np.asarray(geom_ids, dtype=np.int64))
    return on_geom.astype(np.uint8)
