"""The speed-quality picture of eval-flow: EE-region ADE against model calls (log scale).

Drawn with OpenCV (already a dependency) so that no plotting library is needed. One line per
multi-step method (flow matching, diffusion) from the eval-flow JSON's `speed_quality`, and a
marker for every single-curve method (Flow as Flow and its ablations, at their H − 1 calls)
and a dashed line for the static prediction.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from .png import write_rgb_png

WIDTH, HEIGHT = 720, 480
MARGIN_L, MARGIN_R, MARGIN_T, MARGIN_B = 70, 180, 30, 50
COLORS = {  # BGR
    "faf": (40, 40, 220),
    "faf_k0": (40, 140, 240),
    "faf_sigma0": (160, 80, 200),
    "fm": (200, 120, 30),
    "diffusion": (60, 160, 60),
    "static": (120, 120, 120),
}


def _color(name: str) -> tuple[int, int, int]:
    base = name.split("@")[0]
    return COLORS.get(base, (0, 0, 0))


def speed_quality_image(results: dict, split: str = "in_domain", region: str = "ee_exact"):
    """(HEIGHT, WIDTH, 3) uint8 RGB: ADE [px] against model calls per flow (log x)."""
    series: dict[str, list[tuple[float, float]]] = {}
    for name, points in results.get("speed_quality", {}).items():
        series[name] = [(p["model_calls"], p[f"ade_{region}"]) for p in points]
    markers = {}
    for name, entry in results["methods"].items():
        if name in series or name == "static" or split not in entry:
            continue
        markers[name] = (entry.get("model_calls", 1), entry[split][region]["ade"])
    static = results["methods"].get("static", {}).get(split, {}).get(region, {}).get("ade")

    xs = [x for pts in series.values() for x, _ in pts] + [x for x, _ in markers.values()]
    ys = [y for pts in series.values() for _, y in pts] + [y for _, y in markers.values()]
    if static is not None:
        ys.append(static)
    if not xs:
        raise ValueError("no methods with model calls to plot")
    x_lo, x_hi = math.log10(max(1, min(xs))), math.log10(max(xs)) + 0.1
    y_lo, y_hi = 0.0, max(ys) * 1.1
    plot_w = WIDTH - MARGIN_L - MARGIN_R
    plot_h = HEIGHT - MARGIN_T - MARGIN_B

    def to_px(calls: float, ade: float) -> tuple[int, int]:
        u = MARGIN_L + (math.log10(max(calls, 1)) - x_lo) / max(x_hi - x_lo, 1e-9) * plot_w
        v = MARGIN_T + (1 - (ade - y_lo) / max(y_hi - y_lo, 1e-9)) * plot_h
        return int(round(u)), int(round(v))

    img = np.full((HEIGHT, WIDTH, 3), 255, np.uint8)
    font, black = cv2.FONT_HERSHEY_SIMPLEX, (0, 0, 0)
    cv2.rectangle(img, (MARGIN_L, MARGIN_T), (MARGIN_L + plot_w, MARGIN_T + plot_h), black, 1)
    for decade in range(int(math.floor(x_lo)), int(math.ceil(x_hi)) + 1):
        calls = 10**decade
        if x_lo <= decade <= x_hi:
            u, _ = to_px(calls, y_lo)
            cv2.line(img, (u, MARGIN_T + plot_h), (u, MARGIN_T + plot_h + 5), black, 1)
            cv2.putText(img, str(calls), (u - 10, HEIGHT - MARGIN_B + 22), font, 0.45, black, 1)
    for k in range(5):
        ade = y_lo + k * (y_hi - y_lo) / 4
        _, v = to_px(1, ade)
        cv2.line(img, (MARGIN_L - 5, v), (MARGIN_L, v), black, 1)
        cv2.putText(img, f"{ade:.0f}", (MARGIN_L - 45, v + 5), font, 0.45, black, 1)
    cv2.putText(img, "model calls per flow", (MARGIN_L + plot_w // 2 - 80, HEIGHT - 8), font,
                0.5, black, 1)  # fmt: skip
    cv2.putText(img, f"ADE {region} [px], {split}", (MARGIN_L, 20), font, 0.5, black, 1)

    legend = []
    if static is not None:
        _, v = to_px(1, static)
        for u in range(MARGIN_L, MARGIN_L + plot_w, 12):
            cv2.line(img, (u, v), (min(u + 6, MARGIN_L + plot_w), v), _color("static"), 1)
        legend.append(("static", _color("static")))
    for name, pts in series.items():
        color = _color(name)
        pix = [to_px(x, y) for x, y in sorted(pts)]
        cv2.polylines(img, [np.array(pix, np.int32)], False, color, 2, cv2.LINE_AA)
        for p in pix:
            cv2.circle(img, p, 4, color, -1, cv2.LINE_AA)
        legend.append((name, color))
    for name, (x, y) in markers.items():
        color = _color(name)
        cv2.drawMarker(img, to_px(x, y), color, cv2.MARKER_STAR, 16, 2, cv2.LINE_AA)
        legend.append((name, color))
    for i, (name, color) in enumerate(legend):
        v = MARGIN_T + 20 + 22 * i
        cv2.line(img, (WIDTH - MARGIN_R + 15, v), (WIDTH - MARGIN_R + 40, v), color, 3)
        cv2.putText(img, name, (WIDTH - MARGIN_R + 48, v + 5), font, 0.5, black, 1)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def save_speed_quality(results: dict, path, **kwargs) -> None:
    write_rgb_png(speed_quality_image(results, **kwargs), path)
