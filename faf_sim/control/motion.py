"""Smooth end-effector motions for scripted experts: min-jerk moves between poses.

An expert is a list of `Segment`s played one after the other. Each segment moves the grasp-site
target from where the previous one ended to its goal pose (given directly, or computed from the
privileged state when the segment starts) over its duration with a minimum-jerk profile, like a
teleoperator easing in and out, while the gripper command ramps to its value.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

PoseFn = Callable[[], np.ndarray]


def min_jerk(s: float) -> float:
    """Minimum-jerk time scaling of s in [0, 1]: zero velocity and acceleration at both ends."""
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def slerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    """Spherical interpolation of unit quaternions (wxyz), shortest way."""
    q0 = np.asarray(q0, dtype=float)
    q1 = np.asarray(q1, dtype=float)
    dot = float(np.dot(q0, q1))
    if dot < 0.0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + s * (q1 - q0)
        return q / np.linalg.norm(q)
    theta = np.arccos(dot)
    return (np.sin((1 - s) * theta) * q0 + np.sin(s * theta) * q1) / np.sin(theta)


def interpolate_pose(p0: np.ndarray, p1: np.ndarray, s: float) -> np.ndarray:
    """Pose (7,) a fraction s of the way from p0 to p1 (position lerp, orientation slerp)."""
    return np.concatenate([p0[:3] + s * (p1[:3] - p0[:3]), slerp(p0[3:], p1[3:], s)])


@dataclass
class Segment:
    """One move of a scripted expert.

    goal: the grasp-site pose (7,) at the end, or a function giving it when the segment starts
    (None keeps the pose where the previous segment ended: a pause or a pure gripper action).
    duration_s: how long the move takes [s].
    gripper: gripper command at the end (0 open, 1 closed); None keeps the current one.
    name: what the move does, for logs and debugging.
    """

    goal: np.ndarray | PoseFn | None
    duration_s: float
    gripper: float | None = None
    name: str = ""


class SegmentPlayer:
    """Plays segments at the control rate, producing ee_pose actions."""

    def __init__(self, start_pose: np.ndarray, start_gripper: float, control_dt: float):
        self.control_dt = control_dt
        self._pose = np.asarray(start_pose, dtype=float).copy()
        self._gripper = float(start_gripper)
        self._queue: list[Segment] = []
        self._active: Segment | None = None
        self._t = 0.0
        self._from_pose = self._pose
        self._to_pose = self._pose
        self._from_gripper = self._gripper

    def extend(self, segments: Sequence[Segment]) -> None:
        self._queue.extend(segments)

    @property
    def done(self) -> bool:
        return self._active is None and not self._queue

    @property
    def current_segment(self) -> str:
        return self._active.name if self._active else ""

    def next_action(self) -> np.ndarray:
        """The next (8,) ee_pose action; holds the last pose when the queue is empty."""
        if self._active is None and self._queue:
            self._start(self._queue.pop(0))
        if self._active is not None:
            seg = self._active
            self._t += self.control_dt
            s = min_jerk(self._t / max(seg.duration_s, 1e-9))
            self._pose = interpolate_pose(self._from_pose, self._to_pose, s)
            if seg.gripper is not None:
                self._gripper = self._from_gripper + s * (seg.gripper - self._from_gripper)
            if self._t >= seg.duration_s - 1e-9:
                self._active = None
        return np.concatenate([self._pose, [self._gripper]])

    def _start(self, seg: Segment) -> None:
        self._active = seg
        self._t = 0.0
        self._from_pose = self._pose.copy()
        self._from_gripper = self._gripper
        goal = seg.goal() if callable(seg.goal) else seg.goal
        self._to_pose = self._pose.copy() if goal is None else np.asarray(goal, dtype=float)
