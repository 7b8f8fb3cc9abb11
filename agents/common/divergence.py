"""Stopping a training run whose loss has diverged, before its checkpoint is overwritten.

A run can go bad hours into its schedule: the cpu-preset flow policy trained in bfloat16
(results/closed_loop/long_bf16/) held a loss of ~0.015 until step 11,500 of 20,000, rose
over the next 1,100 steps and settled at ~1.0, where it had been in its first 50 steps, and
trained on like that. Every checkpoint and snapshot written after the rise holds the
broken weights.

The guard watches the loss of the loss log's rows (each the mean over `log_every` steps),
smoothed over `window` steps (an exponential moving average), against the lowest that smoothed
loss has been since the run's first `window` steps. When it is `factor` times that low the run
has diverged. Over the 86 committed runs of results/ (flow models and policies, 600 to 14,400
steps) the smoothed loss never rose above 1.07 times its lowest; the bfloat16 run reached
2 times at step 11,980 and 157 times later.

The guard reads only logged losses: it changes nothing in the training, so a run with it and
one without are the same bit for bit until it stops one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

DEFAULT_FACTOR = 2.0  # `train-flow` / `train-policy --divergence-factor`; 0 disables
DEFAULT_WINDOW = 200  # [steps] of the smoothing, and before which nothing is judged


class TrainingDiverged(RuntimeError):
    """The loss of a training run diverged (DivergenceGuard); the message says where, and
    which checkpoint still holds the run from before."""


@dataclass
class DivergenceGuard:
    """`update(step, loss)` for each logged row, in order; it returns a description of the
    divergence when the smoothed loss is `factor` times its lowest, else None. `factor` 0:
    never."""

    factor: float = DEFAULT_FACTOR
    window: int = DEFAULT_WINDOW

    def __post_init__(self):
        if self.factor < 0 or 0 < self.factor <= 1:
            raise ValueError(f"divergence factor must be 0 (off) or above 1, got {self.factor}")
        if self.window < 1:
            raise ValueError(f"divergence window must be >= 1 step, got {self.window}")
        self.smoothed: float | None = None
        self.lowest = math.inf
        self.lowest_step: int | None = None
        self._last_step = 0

    def update(self, step: int, loss: float) -> str | None:
        """Take the logged mean loss of the steps up to `step`."""
        if not math.isfinite(loss):
            return f"the training loss is {loss} at step {step}"
        weight = min(1.0, max(step - self._last_step, 1) / self.window)
        self._last_step = step
        if self.smoothed is None:
            self.smoothed = loss
        else:
            self.smoothed += weight * (loss - self.smoothed)
        if step < self.window:  # the smoothing has not seen a window yet
            return None
        if self.smoothed < self.lowest:
            self.lowest, self.lowest_step = self.smoothed, step
        if self.factor and self.smoothed > self.factor * self.lowest:
            return (
                f"the training loss diverged: smoothed over {self.window} steps it is "
                f"{self.smoothed:.4g} at step {step}, {self.smoothed / self.lowest:.1f} times "
                f"its lowest, {self.lowest:.4g} at step {self.lowest_step}"
            )
        return None
