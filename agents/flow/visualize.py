"""Flow pictures in the layout of the paper's Fig. 3: I, G, ground truth, each method's flow,
and Flow as Flow's intermediate steps, every flow drawn over I. numpy + OpenCV."""

from __future__ import annotations

import cv2
import numpy as np


def _color(frac: float) -> tuple[int, int, int]:
    """RGB along the flow: blue at step 0 to yellow at the last step."""
    return int(255 * frac), int(200 * frac + 40), int(255 * (1 - frac))


def draw_flow(image_rgb: np.ndarray, flow_px: np.ndarray, scale: int = 4, highlight=None):
    """`image_rgb (R, R, 3)` uint8 with `flow_px (H, N, 2)` [px of R] drawn on it, upscaled by
    `scale`. Points of `highlight (N,)` bool are drawn thicker."""
    size = image_rgb.shape[0] * scale
    canvas = cv2.resize(image_rgb, (size, size), interpolation=cv2.INTER_NEAREST).copy()
    canvas = (0.6 * canvas).astype(np.uint8)  # dim the image so the flow stands out
    steps = flow_px.shape[0]
    pts = np.round(np.asarray(flow_px) * scale).astype(int)  # (H, N, 2)
    for n in range(pts.shape[1]):
        thick = 2 if highlight is not None and highlight[n] else 1
        for h in range(steps - 1):
            color = _color((h + 1) / max(1, steps - 1))
            cv2.line(canvas, tuple(pts[h, n]), tuple(pts[h + 1, n]), color, thick, cv2.LINE_AA)
        cv2.circle(canvas, tuple(pts[-1, n]), thick + 1, _color(1.0), -1, cv2.LINE_AA)
    return canvas


def _label(panel: np.ndarray, text: str) -> np.ndarray:
    out = panel.copy()
    cv2.putText(out, text, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)
    return out


def figure(image_rgb, goal_rgb, gt_px, method_flows: dict, faf_steps=None, scale=4, ee=None):
    """The figure `(rows·S, cols·S, 3)` uint8 RGB, S = R·scale.

    Row 1: I, G, ground truth, then one panel per entry of `method_flows` {name: (H, N, 2)}.
    Row 2 (when `faf_steps (H, N, 2)` is given): Flow as Flow's flow up to step h = 1..H−1.
    """
    size = image_rgb.shape[0] * scale
    up = lambda im: cv2.resize(im, (size, size), interpolation=cv2.INTER_NEAREST)  # noqa: E731
    row1 = [_label(up(image_rgb), "I"), _label(up(goal_rgb), "G")]
    row1.append(_label(draw_flow(image_rgb, gt_px, scale, ee), "ground truth"))
    row1 += [_label(draw_flow(image_rgb, f, scale, ee), name) for name, f in method_flows.items()]
    rows = [row1]
    if faf_steps is not None:
        row2 = [
            _label(draw_flow(image_rgb, faf_steps[: h + 1], scale, ee), f"faf h={h}")
            for h in range(1, faf_steps.shape[0])
        ]
        rows.append(row2)
    cols = max(len(r) for r in rows)
    blank = np.zeros((size, size, 3), dtype=np.uint8)
    return np.concatenate(
        [np.concatenate(r + [blank] * (cols - len(r)), axis=1) for r in rows], axis=0
    )
