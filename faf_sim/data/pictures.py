"""Pictures of a demo: I, G and the tracks drawn over I (PNG), and the episode with its tracks.

Tracks are drawn at `scale` times the stored image size; end-effector points are highlighted
(magenta, thicker), the others coloured by index; only visible stretches of a track are
drawn, and a point invisible at the last drawn frame is a hollow circle.
"""

from __future__ import annotations

import cv2
import numpy as np

EE_COLOR = (255, 0, 255)


def _upscale(image: np.ndarray, scale: int) -> np.ndarray:
    return cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)


def point_colors(n: int, is_ee: np.ndarray) -> np.ndarray:
    """(N, 3) uint8 RGB: a hue ramp over the points, EE points magenta."""
    hue = (np.arange(n) * 150 // max(n - 1, 1)).astype(np.uint8)  # OpenCV hue 0..180
    hsv = np.stack([hue, np.full(n, 200, np.uint8), np.full(n, 255, np.uint8)], -1)[None]
    colors = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0]
    colors[np.asarray(is_ee, bool)] = EE_COLOR
    return colors


def draw_tracks(
    image: np.ndarray,
    tracks_px: np.ndarray,
    visible: np.ndarray,
    is_ee: np.ndarray,
    scale: int = 4,
    upto: int | None = None,
) -> np.ndarray:
    """`image` (R, R, 3) upscaled with tracks (T, N, 2) [px] drawn up to frame `upto`."""
    canvas = np.ascontiguousarray(_upscale(image, scale))
    T = len(tracks_px) if upto is None else upto + 1
    colors = point_colors(tracks_px.shape[1], is_ee)
    pts = np.nan_to_num(tracks_px[:T] * scale).round().astype(np.int32)  # (T, N, 2)
    for i in range(tracks_px.shape[1]):
        color = tuple(int(c) for c in colors[i])
        width = 2 if is_ee[i] else 1
        for t in range(1, T):
            if not (visible[t - 1, i] and visible[t, i]):
                continue  # occluded or out of the image: not drawn
            cv2.line(canvas, tuple(pts[t - 1, i]), tuple(pts[t, i]), color, width, cv2.LINE_AA)
        radius = 4 if is_ee[i] else 3
        cv2.circle(canvas, tuple(pts[T - 1, i]), radius, color, -1 if visible[T - 1, i] else 1)
    return canvas


def overview(demo: dict) -> np.ndarray:
    """One PNG row: I with the EE mask tinted, G, and the tracks over I (all upscaled 4x at
    128 px; 2x at 256 px)."""
    first = demo["obs/head_fixed_rgb"][0]
    scale = max(1, 512 // first.shape[0])
    mask = demo["ee_mask"].astype(bool)
    tinted = first.copy()
    tinted[mask] = (0.5 * tinted[mask] + 0.5 * np.array(EE_COLOR)).astype(np.uint8)
    tracks = draw_tracks(
        first, demo["flow/tracks"], demo["flow/visible"], demo["flow/point_is_ee"], scale
    )
    panels = [_upscale(tinted, scale), _upscale(demo["goal_rgb"], scale), tracks]
    labels = ("I (EE mask tinted)", f"G (frame {demo['success_step']})", "tracks over I")
    for panel, label in zip(panels, labels):
        cv2.putText(panel, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1)
    return np.concatenate(panels, axis=1)


def episode_frames(demo: dict):
    """Yield each frame of the episode, upscaled, with the tracks so far."""
    frames = demo["obs/head_fixed_rgb"]
    scale = max(1, 512 // frames.shape[1])
    for t in range(len(frames)):
        yield draw_tracks(
            frames[t],
            demo["flow/tracks"],
            demo["flow/visible"],
            demo["flow/point_is_ee"],
            scale,
            upto=t,
        )
