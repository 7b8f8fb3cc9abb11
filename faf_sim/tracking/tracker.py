"""Exact point tracks (DESIGN §7): grid points attached to what they lie on, moved with it.

Attaching (frame 0): the segmentation render names the object under each query point's pixel
and the depth render gives its depth; the query is unprojected along its own ray, so that at
frame 0 every track is exactly its query point.
- on a geom: the 3D point is stored in the frame of the geom's body and moves with the body
  (points on the world body and on other static bodies stay put);
- on a flex (cloth): the point follows the flex vertex nearest to it, keeping its frame-0
  offset from that vertex in the world frame (nearest-vertex attachment; the offset is at most
  half the vertex spacing);
- on nothing (sky, background): a static point at the far plane of the depth render.

Tracking (every control step): attached points go to the world, are projected into
`head_fixed`, and are visible when they lie in the image, in front of the camera, and pass the
depth test against the depth render at the pixel containing them:
    depth_point <= depth_render + depth_tol_m + depth_tol_rel * depth_point
(default 1 cm + 2 %: a surface point's depth differs from the render's, which samples the
pixel centre, by the surface slope over half a pixel).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from faf_sim.cameras import projection
from faf_sim.tracking.grid import COTRACKER_MARGIN_FRACTION, pixel_of
from faf_sim.tracking.views import OBJ_FLEX, OBJ_GEOM

# What a point is attached to (`kind`).
BACKGROUND, BODY, FLEX = 0, 1, 2


@dataclass(frozen=True)
class TrackConfig:
    """How points are placed and judged visible.

    grid_size: points per side of the query grid (N = grid_size²).
    margin_fraction: grid margin as a fraction of the image side (CoTracker: 1/64).
    depth_tol_m: absolute depth-test tolerance [m].
    depth_tol_rel: depth-test tolerance per metre of depth [m/m].
    """

    grid_size: int = 10
    margin_fraction: float = COTRACKER_MARGIN_FRACTION
    depth_tol_m: float = 0.01
    depth_tol_rel: float = 0.02


class PointTracker:
    """N points attached at frame 0; `track(data, depth)` gives their pixels and visibility."""

    def __init__(
        self,
        query_uv: np.ndarray,
        kind: np.ndarray,
        body: np.ndarray,
        flex_vertex: np.ndarray,
        local: np.ndarray,
        K: np.ndarray,
        T_world_cam: np.ndarray,
        image_px: int,
        config: TrackConfig = TrackConfig(),
    ):
        self.query_uv = np.asarray(query_uv, dtype=np.float32)  # (N, 2) [px]
        self.kind = np.asarray(kind, dtype=np.int8)  # (N,) BACKGROUND / BODY / FLEX
        self.body = np.asarray(body, dtype=np.int32)  # (N,) body id, -1 on background
        self.flex_vertex = np.asarray(flex_vertex, dtype=np.int32)  # (N,) -1 unless FLEX
        self.local = np.asarray(local, dtype=float)  # (N, 3) body frame / vertex offset / world
        self.K = np.asarray(K, dtype=float)
        self.T_world_cam = np.asarray(T_world_cam, dtype=float)
        self.image_px = int(image_px)
        self.config = config

    @classmethod
    def attach(
        cls,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        query_uv: np.ndarray,
        depth: np.ndarray,
        obj_id: np.ndarray,
        obj_type: np.ndarray,
        K: np.ndarray,
        T_world_cam: np.ndarray,
        config: TrackConfig = TrackConfig(),
    ) -> PointTracker:
        """Attach each query point (N, 2) [px] to the object under it in frame 0's renders."""
        image_px = depth.shape[0]
        row, col = pixel_of(query_uv, image_px)
        z = depth[row, col].astype(float)
        p_world = projection.unproject(query_uv, z, K, T_world_cam)  # (N, 3)
        types, ids = obj_type[row, col], obj_id[row, col]
        n = len(query_uv)
        kind = np.full(n, BACKGROUND, dtype=np.int8)
        body = np.full(n, -1, dtype=np.int32)
        flex_vertex = np.full(n, -1, dtype=np.int32)
        local = p_world.copy()
        for i in range(n):
            if types[i] == OBJ_GEOM and ids[i] >= 0:
                b = int(model.geom_bodyid[ids[i]])
                R = data.xmat[b].reshape(3, 3)
                kind[i], body[i] = BODY, b
                local[i] = R.T @ (p_world[i] - data.xpos[b])
            elif types[i] == OBJ_FLEX and ids[i] >= 0:
                start, count = model.flex_vertadr[ids[i]], model.flex_vertnum[ids[i]]
                verts = data.flexvert_xpos[start : start + count]
                v = start + int(np.argmin(np.linalg.norm(verts - p_world[i], axis=1)))
                kind[i], flex_vertex[i] = FLEX, v
                body[i] = int(model.flex_vertbodyid[v])
                local[i] = p_world[i] - data.flexvert_xpos[v]
        return cls(query_uv, kind, body, flex_vertex, local, K, T_world_cam, image_px, config)

    def world_points(self, data: mujoco.MjData) -> np.ndarray:
        """(N, 3) current world positions [m] of the attached points."""
        points = self.local.copy()
        on_body = self.kind == BODY
        if on_body.any():
            b = self.body[on_body]
            R = data.xmat[b].reshape(-1, 3, 3)
            points[on_body] = np.einsum("nij,nj->ni", R, self.local[on_body]) + data.xpos[b]
        on_flex = self.kind == FLEX
        if on_flex.any():
            points[on_flex] = data.flexvert_xpos[self.flex_vertex[on_flex]] + self.local[on_flex]
        return points

    def track(self, data: mujoco.MjData, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels (N, 2) float32 and visibility (N,) bool now, `depth` the (R, R) render [m]."""
        uv, z = projection.project(self.world_points(data), self.K, self.T_world_cam)
        return uv.astype(np.float32), self.visibility(uv, z, depth)

    def visibility(self, uv: np.ndarray, z: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """In the image, in front of the camera and passing the depth test (module docstring)."""
        R = self.image_px
        with np.errstate(invalid="ignore"):
            inside = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < R) & (uv[:, 1] >= 0) & (uv[:, 1] < R)
        row, col = pixel_of(np.nan_to_num(uv), R)
        tol = self.config.depth_tol_m + self.config.depth_tol_rel * z
        return inside & (z <= depth[row, col] + tol)
