"""Query grids of tracked points on the first `head_fixed` frame, placed like CoTracker's grid.

CoTracker's `get_points_on_a_grid(n, (H, W))` spaces n points per side evenly from a margin
`W / 64` to `W - W / 64` (both ends included). Here, on an R x R image in the pixel-edge
convention of faf_sim/cameras/projection.py (u right, v down, (0, 0) the top-left corner,
pixel centres at +0.5):

    margin = margin_fraction * R          (margin_fraction = 1/64, as CoTracker)
    u_j = margin + j * (R - 2 * margin) / (n - 1),   j = 0 .. n-1   (v alike)

Points are ordered row-major (v outer, u inner): point k = (row k // n, column k % n).
"""

from __future__ import annotations

import numpy as np

COTRACKER_MARGIN_FRACTION = 1.0 / 64.0


def query_grid(
    image_px: int, grid_size: int = 10, margin_fraction: float = COTRACKER_MARGIN_FRACTION
) -> np.ndarray:
    """(grid_size², 2) float32 query points (u, v) [px] on an image_px x image_px image."""
    if grid_size < 1:
        raise ValueError(f"grid_size must be >= 1, got {grid_size}")
    if not 0.0 <= margin_fraction < 0.5:
        raise ValueError(f"margin_fraction must be in [0, 0.5), got {margin_fraction}")
    margin = margin_fraction * image_px
    if grid_size == 1:
        ticks = np.array([0.5 * image_px])
    else:
        ticks = np.linspace(margin, image_px - margin, grid_size)
    v, u = np.meshgrid(ticks, ticks, indexing="ij")
    return np.stack([u.ravel(), v.ravel()], axis=-1).astype(np.float32)


def pixel_of(uv_px: np.ndarray, image_px: int) -> tuple[np.ndarray, np.ndarray]:
    """Row and column (int arrays) of the pixel containing each point (..., 2), clamped."""
    uv = np.asarray(uv_px, dtype=float)
    col = np.clip(np.floor(uv[..., 0]), 0, image_px - 1).astype(np.int64)
    row = np.clip(np.floor(uv[..., 1]), 0, image_px - 1).astype(np.int64)
    return row, col
