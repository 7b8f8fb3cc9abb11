"""The picture of `faf-sim show-loss`: training runs' loss logs (RUN/loss.csv) against the step,
on a log scale, one colour per run; drawn with OpenCV like the other plots.

A log scale because a healthy run's loss falls by two orders of magnitude and then moves by a
few per cent, which is where a divergence shows first (agents/common/divergence.py).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import cv2
import numpy as np

from .png import write_rgb_png
from .success_plots import (
    BLACK,
    LIGHT,
    OTHER_COLORS,
    _legend,
    _legend_margin,
    _nice_step,
    _step_ticks,
    _text,
    _text_width,
    _vertical_text,
)

WIDTH, HEIGHT = 960, 540  # [px]
RUN_COLORS = ((40, 40, 220), (200, 120, 30), (60, 160, 60), (150, 50, 140)) + OTHER_COLORS


def read_loss_log(path: str | Path) -> list[tuple[int, float]]:
    """`[(step, loss), ...]` of a loss.csv (agents/common/train.py's LOG_FIELDS); ValueError
    if it has no rows or no step/loss columns."""
    with Path(path).open() as f:
        reader = csv.DictReader(f)
        if not {"step", "loss"} <= set(reader.fieldnames or ()):
            raise ValueError(f"{path} has no step and loss columns: not a training loss log")
        rows = [(int(r["step"]), float(r["loss"])) for r in reader]
    if not rows:
        raise ValueError(f"{path} has no rows yet")
    return rows


def smooth(values: Sequence[float], window_rows: int) -> list[float]:
    """The running mean of the last `window_rows` values (each row is already a mean)."""
    out, total = [], 0.0
    for i, v in enumerate(values):
        total += v
        if i >= window_rows:
            total -= values[i - window_rows]
        out.append(total / min(i + 1, window_rows))
    return out


def loss_image(
    logs: Mapping[str, Sequence[tuple[int, float]]], smooth_rows: int = 10, from_step: int = 0
) -> np.ndarray:
    """(HEIGHT, WIDTH, 3) uint8 RGB: a line per run (label -> its `read_loss_log` rows) of
    its loss, the running mean of `smooth_rows` rows, on a log axis against the step, from
    `from_step` on."""
    logs = {label: [(s, v) for s, v in rows if s >= from_step] for label, rows in logs.items()}
    curves = {}
    for label, rows in logs.items():
        finite = [(s, v) for s, v in rows if math.isfinite(v) and v > 0]
        if finite:
            steps, losses = zip(*finite)
            curves[label] = (steps, smooth(losses, smooth_rows))
    if not curves:
        raise ValueError("no run has a positive, finite loss to draw")
    left, right = 80, _legend_margin(list(curves), 200, WIDTH)
    top, bottom = 64, 60
    plot_w, plot_h = WIDTH - left - right, HEIGHT - top - bottom
    x_lo = from_step
    x_hi = max(max(steps) for steps, _ in curves.values())
    x_hi += 0.02 * (x_hi - x_lo)
    every = [v for _, losses in curves.values() for v in losses]
    lo_dec = math.floor(math.log10(min(every)))
    hi_dec = max(math.ceil(math.log10(max(every))), lo_dec + 1)

    def to_px(step: float, loss: float) -> tuple[int, int]:
        frac = (math.log10(loss) - lo_dec) / (hi_dec - lo_dec)
        u = left + (step - x_lo) / (x_hi - x_lo) * plot_w
        return int(round(u)), int(round(top + plot_h * (1 - frac)))

    img = np.full((HEIGHT, WIDTH, 3), 255, np.uint8)
    _text(img, "Training loss against the step (loss.csv)", (left, 22), 0.5)
    _text(img, f"each line: the running mean of {smooth_rows} logged rows", (left, 44), 0.5)
    for dec in range(lo_dec, hi_dec + 1):
        for mult in range(1, 10):
            value = mult * 10.0**dec
            if dec == hi_dec and mult > 1:
                break
            v = to_px(0, value)[1]
            cv2.line(img, (left, v), (left + plot_w, v), LIGHT if mult == 1 else (245, 245, 245))
            if mult == 1:
                cv2.line(img, (left - 5, v), (left, v), BLACK, 1)
                tick = f"{value:g}"
                _text(img, tick, (left - 10 - _text_width(tick), v + 5))
    _vertical_text(img, "loss (log scale)", left - 58, top + plot_h // 2 - 60, 0.5)
    step_tick = _nice_step(x_hi - x_lo)
    _step_ticks(img, lambda step: to_px(step, 10.0**lo_dec)[0], x_lo, x_hi, step_tick, top + plot_h)
    axis = "training step"
    _text(img, axis, (left + plot_w // 2 - _text_width(axis, 0.5) // 2, HEIGHT - 14), 0.5)
    entries = []
    for i, (label, (steps, losses)) in enumerate(curves.items()):
        color = RUN_COLORS[i % len(RUN_COLORS)]
        pix = np.array([to_px(s, v) for s, v in zip(steps, losses)], np.int32)
        cv2.polylines(img, [pix], False, color, 2, cv2.LINE_AA)
        entries.append((label, color, "line"))
    cv2.rectangle(img, (left, top), (left + plot_w, top + plot_h), BLACK, 1)
    _legend(img, entries, WIDTH - right + 20, top + 10)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def save_loss(logs, path, smooth_rows: int = 10, from_step: int = 0) -> None:
    write_rgb_png(loss_image(logs, smooth_rows, from_step), path)
