"""Cameras: intrinsics and poses (projection) and offscreen rendering (rendering)."""
