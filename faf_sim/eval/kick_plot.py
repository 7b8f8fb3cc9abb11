"""The kick picture of scripts/flow_drift.py --kicks: the part of a kick left at each step.

One panel per kick size; in each, one line per run: residual |X'_h − X_h| / δ against the
flow step h, from 1 at the kicked step. A dashed line at 1 marks "the kick is kept"; Eq. 4's
field with k = 1 would drop to 0 one step after the kick. Drawn with OpenCV, like the
speed-quality picture (`speed_quality_plot`), whose colours it shares.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from .png import write_rgb_png
from .speed_quality_plot import COLORS

PANEL_W, PANEL_H = 300, 260
MARGIN_L, MARGIN_T, MARGIN_B, LEGEND_H = 45, 30, 44, 24
EXTRA = [(0, 0, 0), (60, 160, 60), (200, 120, 30), (120, 120, 120)]  # BGR, for other names


def _run_colors(methods: dict) -> dict:
    """A colour per run: its method's (as in the speed-quality picture), else a spare one."""
    colors, used = {}, set()
    for run, method in methods.items():
        color = COLORS.get(method)
        if color is None or color in used:
            color = next((c for c in EXTRA if c not in used), EXTRA[len(used) % len(EXTRA)])
        colors[run] = color
        used.add(color)
    return colors


def kick_image(drift: dict, split: str = "in_domain") -> np.ndarray:
    """(H, W, 3) uint8 RGB from a flow_drift JSON with kick reports (`runs[...]["kick"]`)."""
    runs = {run: entry["kick"][split] for run, entry in drift["runs"].items() if "kick" in entry}
    if not runs:
        raise ValueError("no kick reports in these results (run flow_drift.py with --kicks)")
    first = next(iter(runs.values()))
    kicks, steps = list(first["residual"]), first["steps"]
    y_hi = max(1.2, max(max(r["residual"][d]) for r in runs.values() for d in kicks) * 1.05)
    width = len(kicks) * PANEL_W
    height = MARGIN_T + PANEL_H + MARGIN_B + LEGEND_H * (len(runs) + 1)
    img = np.full((height, width, 3), 255, np.uint8)
    font, black = cv2.FONT_HERSHEY_SIMPLEX, (0, 0, 0)
    plot_w, plot_h = PANEL_W - MARGIN_L - 15, PANEL_H

    colors = _run_colors({run: drift["runs"][run].get("method") for run in runs})

    for panel, d in enumerate(kicks):
        x0 = panel * PANEL_W + MARGIN_L

        def to_px(step, value, x0=x0):
            u = x0 + (step - steps[0]) / max(steps[-1] - steps[0], 1) * plot_w
            v = MARGIN_T + (1 - value / y_hi) * plot_h
            return int(round(u)), int(round(v))

        cv2.rectangle(img, (x0, MARGIN_T), (x0 + plot_w, MARGIN_T + plot_h), black, 1)
        for step in steps:
            u, _ = to_px(step, 0)
            cv2.putText(img, str(step), (u - 4, MARGIN_T + plot_h + 16), font, 0.4, black, 1)
        for value in np.arange(0, y_hi + 1e-9, 0.5):
            _, v = to_px(steps[0], value)
            cv2.putText(img, f"{value:.1f}", (x0 - 32, v + 4), font, 0.4, black, 1)
        _, one = to_px(steps[0], 1.0)
        for u in range(x0, x0 + plot_w, 10):
            cv2.line(img, (u, one), (min(u + 5, x0 + plot_w), one), (150, 150, 150), 1)
        cv2.putText(img, f"kick {float(d):g} px", (x0 + 5, MARGIN_T - 10), font, 0.5, black, 1)
        cv2.putText(img, "flow step h", (x0 + plot_w // 2 - 40, MARGIN_T + plot_h + 34), font,
                    0.45, black, 1)  # fmt: skip
        for run, report in runs.items():
            pix = [to_px(s, r) for s, r in zip(steps, report["residual"][d])]
            cv2.polylines(img, [np.array(pix, np.int32)], False, colors[run], 2, cv2.LINE_AA)
            for p in pix:
                cv2.circle(img, p, 3, colors[run], -1, cv2.LINE_AA)
    top = MARGIN_T + PANEL_H + MARGIN_B + 8
    header = (f"part of the kick left at step h (1 = kept, 0 = removed); {split}, "
              f"{first['samples']} samples")  # fmt: skip
    cv2.putText(img, header, (MARGIN_L, top + 2), font, 0.45, black, 1)
    for i, run in enumerate(runs):
        v = top + LEGEND_H * (i + 1)
        entry = drift["runs"][run]
        cv2.line(img, (MARGIN_L, v), (MARGIN_L + 25, v), colors[run], 3)
        label = f"{Path(run).name}: k {entry.get('k', float('nan')):g}, sigma0 "
        label += f"{entry.get('sigma0', float('nan')):g}"
        cv2.putText(img, label, (MARGIN_L + 33, v + 5), font, 0.45, black, 1)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def save_kick_image(drift: dict, path, **kwargs) -> None:
    write_rgb_png(kick_image(drift, **kwargs), path)
