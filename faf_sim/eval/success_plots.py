"""The pictures of eval-table: success per task, success against the flow's ADE, and success
against the training step.

Drawn with OpenCV (already a dependency) like speed_quality_plot.py, so that no plotting
library is needed. Every row keeps one colour in all three pictures: its policy's, lighter for
an earlier training snapshot of the same policy (row_colors).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import cv2
import numpy as np

from .png import write_rgb_png

BGR = tuple[int, int, int]
BARS_WIDTH, BARS_HEIGHT = 1280, 640  # success_bars_image [px]
ADE_WIDTH, ADE_HEIGHT = 1000, 560  # ade_image [px]
CURVE_WIDTH, CURVE_HEIGHT = 960, 540  # curve_image [px]

POLICY_COLORS: dict[str, BGR] = {  # BGR; faf, fm and diffusion as in speed_quality_plot
    "faf": (40, 40, 220),
    "fm": (200, 120, 30),
    "diffusion": (60, 160, 60),
    "oracle": (150, 50, 140),
    "static": (120, 120, 120),
    "dp-goal": (0, 140, 250),
    "dp-lang": (30, 80, 130),
    "expert": (50, 50, 50),
    "random": (150, 150, 150),
}
OTHER_COLORS: tuple[BGR, ...] = ((170, 160, 0), (180, 100, 220), (90, 200, 200), (120, 60, 20))
BLACK, GREY, LIGHT = (0, 0, 0), (110, 110, 110), (225, 225, 225)
FONT = cv2.FONT_HERSHEY_SIMPLEX
LIGHTEST_SNAPSHOT = 0.6  # the earliest snapshot's mix with white (0: the policy's colour)


def row_colors(rows: Mapping[str, Mapping[str, Any]]) -> dict[str, BGR]:
    """A colour per row (name -> report with "policy" and, for a learned policy, "runs"): the
    policy's, mixed with white for all but the last of its rows in training-step order."""
    from .success_stats import policy_step

    by_policy: dict[str, list[str]] = {}
    for name, row in rows.items():
        by_policy.setdefault(row["policy"], []).append(name)
    others = iter(OTHER_COLORS * (1 + len(by_policy) // len(OTHER_COLORS)))
    colors = {}
    for policy, names in by_policy.items():
        base = POLICY_COLORS.get(policy) or next(others)
        order = sorted(names, key=lambda n: (policy_step(rows[n]) or 0, names.index(n)))
        for i, name in enumerate(order):
            mix = LIGHTEST_SNAPSHOT * (len(order) - 1 - i) / max(len(order) - 1, 1)
            colors[name] = tuple(int(round(c + (255 - c) * mix)) for c in base)
    return colors


def _text(img, text: str, org, scale: float = 0.45, color=BLACK, thickness: int = 1) -> None:
    cv2.putText(img, text, (int(org[0]), int(org[1])), FONT, scale, color, thickness, cv2.LINE_AA)


def _text_width(text: str, scale: float = 0.45, thickness: int = 1) -> int:
    return cv2.getTextSize(text, FONT, scale, thickness)[0][0]


def _vertical_text(img, text: str, x_centre: int, y_top: int, scale=0.45, thickness=1) -> None:
    """`text` reading upwards, its last letter at `y_top`, centred on column `x_centre`."""
    (w, h), base = cv2.getTextSize(text, FONT, scale, thickness)
    canvas = np.full((h + base + 4, w + 4, 3), 255, np.uint8)
    cv2.putText(canvas, text, (2, h + 2), FONT, scale, BLACK, thickness, cv2.LINE_AA)
    rotated = cv2.rotate(canvas, cv2.ROTATE_90_COUNTERCLOCKWISE)  # (w + 4, h + base + 4)
    rh, rw = rotated.shape[:2]
    x0, y0 = x_centre - rw // 2, y_top
    x1, y1 = min(x0 + rw, img.shape[1]), min(y0 + rh, img.shape[0])
    x0c, y0c = max(x0, 0), max(y0, 0)
    if x1 > x0c and y1 > y0c:
        patch = rotated[y0c - y0 : y1 - y0, x0c - x0 : x1 - x0]
        img[y0c:y1, x0c:x1] = np.minimum(img[y0c:y1, x0c:x1], patch)


def _whisker(img, u: int, v_lo: int, v_hi: int, half: int, color=BLACK) -> None:
    """An error bar from v_lo to v_hi, its caps on a white halo so they show on any bar. The
    vertical line has none: a 3 px white line down a bar's middle reads as two bars."""
    cv2.line(img, (u, v_lo), (u, v_hi), color, 1)
    for c, width in (((255, 255, 255), 3), (color, 1)):
        for v in (v_lo, v_hi):
            cv2.line(img, (u - half, v), (u + half, v), c, width)


def _percent_axis(img, left: int, top: int, width: int, height: int, label: str) -> None:
    """Grid lines and ticks at 0, 20, ..., 100 % on the y axis of a plot box."""
    for pct in range(0, 101, 20):
        v = top + height - int(round(pct / 100 * height))
        cv2.line(img, (left, v), (left + width, v), LIGHT, 1)
        cv2.line(img, (left - 5, v), (left, v), BLACK, 1)
        _text(img, f"{pct}", (left - 10 - _text_width(f"{pct}"), v + 5))
    _vertical_text(img, label, left - 52, top + height // 2 - _text_width(label) // 2, 0.5)


def _legend(img, entries: Sequence[tuple[str, BGR, str]], left: int, top: int) -> None:
    """One line per (text, colour, kind) from (left, top); kind 'bar', 'line' or 'marker'."""
    room = (img.shape[0] - top - 10) // 22
    shown = list(entries[:room])
    if len(entries) > room:
        shown[-1] = (f"... {len(entries) - room + 1} more", (255, 255, 255), "none")
    for i, (text, color, kind) in enumerate(shown):
        v = top + 22 * i
        if kind == "bar":
            cv2.rectangle(img, (left, v - 7), (left + 22, v + 5), color, -1)
        elif kind == "line":
            cv2.line(img, (left, v), (left + 22, v), color, 3, cv2.LINE_AA)
        elif kind == "marker":
            _marker(img, (left + 11, v), color)
        _text(img, text, (left + 30, v + 5))


def _legend_margin(texts: Sequence[str], floor: int, image_width: int) -> int:
    """The right margin [px] that holds a _legend of `texts`: at least `floor`, grown with the
    longest text (a run's label can be 30 characters), up to a third of the image's width."""
    need = 20 + 30 + max((_text_width(t) for t in texts), default=0) + 10
    return min(max(floor, need), image_width // 3)


def _marker(img, centre: tuple[int, int], color: BGR) -> None:
    cv2.circle(img, centre, 6, color, -1, cv2.LINE_AA)
    cv2.circle(img, centre, 6, BLACK, 1, cv2.LINE_AA)


def success_bars_image(
    rows: Mapping[str, Mapping[str, Any]],
    tasks: Sequence[str],
    colors: Mapping[str, BGR] | None = None,
) -> np.ndarray:
    """(BARS_HEIGHT, BARS_WIDTH, 3) uint8 RGB: a bar per row in a group per task (in `tasks`'
    order) and a last group for the Avg.; whiskers the Wilson 95% intervals, the Avg.'s that
    of the row's pooled episodes (row["pooled"]). rows: name -> merged report."""
    colors = colors or row_colors(rows)
    left, right, top, bottom = 80, _legend_margin(list(rows), 230, BARS_WIDTH), 64, 160
    plot_w, plot_h = BARS_WIDTH - left - right, BARS_HEIGHT - top - bottom
    img = np.full((BARS_HEIGHT, BARS_WIDTH, 3), 255, np.uint8)
    _text(img, "Success rate per task [%]: bars the rate, whiskers the Wilson 95% interval "
          "(no bar: task not evaluated)", (left, 22), 0.5)  # fmt: skip
    _text(img, "Avg.: mean of the task rates (the table's Avg.); its whisker: the Wilson 95% "
          "interval of all the row's episodes pooled", (left, 44), 0.5)  # fmt: skip
    _percent_axis(img, left, top, plot_w, plot_h, "success [%]")
    groups = [*tasks, "Avg."]
    group_w = plot_w / len(groups)
    bar_w = max(2, min(36, int(group_w * 0.8 / max(len(rows), 1))))

    def to_v(rate: float) -> int:
        return top + plot_h - int(round(rate * plot_h))

    for g, task in enumerate(groups):
        centre = left + (g + 0.5) * group_w
        if task == "Avg.":
            x_sep = int(left + g * group_w)
            for v in range(top, top + plot_h, 8):
                cv2.line(img, (x_sep, v), (x_sep, v + 4), GREY, 1)
        for r, (name, row) in enumerate(rows.items()):
            if task == "Avg.":
                rate, ci = row["average_success_rate"], row["pooled"]["ci95"]
            else:
                entry = row["tasks"].get(task)
                if entry is None:
                    continue
                rate, ci = entry["success_rate"], entry["ci95"]
            if rate is None or math.isnan(rate):
                continue
            x0 = int(round(centre - len(rows) * bar_w / 2 + r * bar_w))
            cv2.rectangle(img, (x0, to_v(rate)), (x0 + bar_w - 1, to_v(0)), colors[name], -1)
            if rate == 0:  # a 0% bar is a line on the axis, unlike a task not evaluated
                cv2.line(img, (x0, to_v(0) - 1), (x0 + bar_w - 1, to_v(0) - 1), colors[name], 2)
            u = x0 + bar_w // 2
            _whisker(img, u, to_v(ci[0]), to_v(ci[1]), max(1, min(bar_w // 2 - 1, 4)))
        thickness = 2 if task == "Avg." else 1
        _vertical_text(img, task, int(centre), top + plot_h + 8, 0.5, thickness)
    cv2.rectangle(img, (left, top), (left + plot_w, top + plot_h), BLACK, 1)
    _legend(img, [(n, colors[n], "bar") for n in rows], BARS_WIDTH - right + 20, top + 10)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def ade_image(ade: Mapping[str, Any], colors: Mapping[str, BGR]) -> np.ndarray:
    """(ADE_HEIGHT, ADE_WIDTH, 3) uint8 RGB of success_stats.ade_bins: a grey bar per ADE bin
    (every flow-conditioned row's episodes pooled; its Wilson 95% whisker and its episode
    count), and a marker per row at its mean ADE and its success. The x axis gives every bin
    the same width, linear inside it; the open last bin reaches the largest mean ADE."""
    # a row's legend entry: its name, and under it its mean ADE and success
    entries = [("ADE bin, all rows pooled", (200, 200, 200), "bar")]
    for n, r in ade["rows"].items():
        entries.append((n, colors[n], "marker"))
        entries.append(
            (f"  {r['mean_ade_px']:.1f} px, {100 * r['success_rate']:.0f}%", LIGHT, "none")
        )
    texts = [text for text, _, _ in entries] + ["markers: a row's mean ADE"]
    left, right, top, bottom = 80, _legend_margin(texts, 260, ADE_WIDTH), 64, 84
    plot_w, plot_h = ADE_WIDTH - left - right, ADE_HEIGHT - top - bottom
    bins = ade["bins"]
    slot = plot_w / len(bins)
    last_lo = bins[-1]["lo_px"]
    means = [r["mean_ade_px"] for r in ade["rows"].values()]
    last_hi = bins[-1]["hi_px"] or max([2 * last_lo, *means]) * 1.05 or 1.0

    def to_u(ade_px: float) -> int:
        for i, b in enumerate(bins):
            hi = b["hi_px"] if b["hi_px"] is not None else last_hi
            if ade_px < hi or i == len(bins) - 1:
                frac = min(1.0, (ade_px - b["lo_px"]) / max(hi - b["lo_px"], 1e-9))
                return int(round(left + (i + frac) * slot))
        raise AssertionError  # the last bin takes any value

    def to_v(rate: float) -> int:
        return top + plot_h - int(round(rate * plot_h))

    img = np.full((ADE_HEIGHT, ADE_WIDTH, 3), 255, np.uint8)
    _text(img, "How good must a flow be? Success against the conditioning flow's ADE "
          "(exact EE region)", (left, 22), 0.5)  # fmt: skip
    _text(img, f"bars: the {ade['episodes']} episodes of every flow-conditioned row pooled per "
          "bin, Wilson 95%; n: episodes per bin", (left, 44), 0.5)  # fmt: skip
    _percent_axis(img, left, top, plot_w, plot_h, "success [%]")
    for i, b in enumerate(bins):
        x0 = left + i * slot
        u = int(round(left + i * slot))
        cv2.line(img, (u, top + plot_h), (u, top + plot_h + 5), BLACK, 1)
        tick = f"{b['lo_px']:g}"
        _text(img, tick, (u - _text_width(tick) // 2, top + plot_h + 22))
        count = f"n={b['episodes']}"
        _text(img, count, (x0 + slot / 2 - _text_width(count) / 2, top + plot_h + 42), 0.45, GREY)
        if not b["episodes"]:
            continue
        b0, b1 = int(round(x0 + 0.2 * slot)), int(round(x0 + 0.8 * slot))
        cv2.rectangle(img, (b0, to_v(b["success_rate"])), (b1, to_v(0)), (200, 200, 200), -1)
        centre = (b0 + b1) // 2
        _whisker(img, centre, to_v(b["ci95"][0]), to_v(b["ci95"][1]), 6, BLACK)
    axis = "conditioning flow ADE [px of a 256 px image]; every bin the same width"
    _text(img, axis, (left + plot_w // 2 - _text_width(axis, 0.5) // 2, ADE_HEIGHT - 18), 0.5)
    for name, r in ade["rows"].items():
        _marker(img, (to_u(r["mean_ade_px"]), to_v(r["success_rate"])), colors[name])
    cv2.rectangle(img, (left, top), (left + plot_w, top + plot_h), BLACK, 1)
    _legend(img, entries, ADE_WIDTH - right + 20, top + 10)
    _text(img, "markers: a row's mean ADE", (ADE_WIDTH - right + 20, ADE_HEIGHT - 40), 0.45, GREY)
    _text(img, "and its success", (ADE_WIDTH - right + 20, ADE_HEIGHT - 20), 0.45, GREY)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def _nice_step(span: float, ticks: int = 5) -> float:
    raw = span / ticks
    magnitude = 10 ** math.floor(math.log10(raw))
    return next(m * magnitude for m in (1, 2, 2.5, 5, 10) if m * magnitude >= raw)


def _step_ticks(img, u_of, x_lo: float, x_hi: float, step_tick: float, v_axis: int) -> None:
    """Ticks and labels on a step axis at row `v_axis`: every multiple of `step_tick` in
    [x_lo, x_hi], at column `u_of(step)`."""
    k = math.ceil(x_lo / step_tick)
    while k * step_tick <= x_hi:
        u = u_of(k * step_tick)
        cv2.line(img, (u, v_axis), (u, v_axis + 5), BLACK, 1)
        tick = f"{k * step_tick:g}"
        _text(img, tick, (u - _text_width(tick) // 2, v_axis + 22))
        k += 1


def curve_image(
    curves: Mapping[str, Sequence[Mapping[str, Any]]], colors: Mapping[str, BGR]
) -> np.ndarray:
    """(CURVE_HEIGHT, CURVE_WIDTH, 3) uint8 RGB of success_stats.training_curves: a line per
    policy through its rows' Avg. against their training step; whiskers the Wilson 95%
    interval of each row's pooled episodes, points in the rows' colours."""
    texts = list(curves) + [f"  {p['label']}" for points in curves.values() for p in points]
    left, right, top, bottom = 80, _legend_margin(texts, 230, CURVE_WIDTH), 64, 60
    plot_w, plot_h = CURVE_WIDTH - left - right, CURVE_HEIGHT - top - bottom
    max_step = max(p["step"] for points in curves.values() for p in points)
    step_tick = _nice_step(max(max_step, 1))
    x_hi = max(max_step * 1.05, step_tick)

    def to_px(step: float, rate: float) -> tuple[int, int]:
        u = left + step / x_hi * plot_w
        return int(round(u)), top + plot_h - int(round(rate * plot_h))

    img = np.full((CURVE_HEIGHT, CURVE_WIDTH, 3), 255, np.uint8)
    _text(img, "Does more training still help? Success (mean over tasks) against the policy "
          "run's step", (left, 22), 0.5)  # fmt: skip
    _text(img, "whiskers: Wilson 95% interval of the row's pooled episodes", (left, 44), 0.5)
    _percent_axis(img, left, top, plot_w, plot_h, "success [%]")
    _step_ticks(img, lambda step: to_px(step, 0)[0], 0, x_hi, step_tick, top + plot_h)
    axis = "training step of the policy run"
    _text(img, axis, (left + plot_w // 2 - _text_width(axis, 0.5) // 2, CURVE_HEIGHT - 14), 0.5)
    entries = []
    for policy, points in curves.items():
        line_color = POLICY_COLORS.get(policy) or colors[points[-1]["label"]]
        pix = [to_px(p["step"], p["average_success_rate"]) for p in points]
        cv2.polylines(img, [np.array(pix, np.int32)], False, line_color, 2, cv2.LINE_AA)
        for p, (u, v) in zip(points, pix):
            lo, hi = p["pooled"]["ci95"]
            _whisker(img, u, to_px(0, lo)[1], to_px(0, hi)[1], 5, line_color)
            _marker(img, (u, v), colors[p["label"]])
        entries.append((policy, line_color, "line"))
        entries += [(f"  {p['label']}", colors[p["label"]], "marker") for p in points]
    cv2.rectangle(img, (left, top), (left + plot_w, top + plot_h), BLACK, 1)
    _legend(img, entries, CURVE_WIDTH - right + 20, top + 10)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def save_success_bars(rows, tasks, path, colors=None) -> None:
    write_rgb_png(success_bars_image(rows, tasks, colors), path)


def save_ade(ade, colors, path) -> None:
    write_rgb_png(ade_image(ade, colors), path)


def save_curve(curves, colors, path) -> None:
    write_rgb_png(curve_image(curves, colors), path)
