"""Action spaces: their bounds, field names, and the validation every step applies."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from faf_sim.robot import constants as C

# ee_pose targets live in the world frame; this box bounds a room around the origin [m].
WORKSPACE_LOW_M = (-3.0, -3.0, 0.0)
WORKSPACE_HIGH_M = (3.0, 3.0, 1.6)
# Unlimited joints get a bound for the joint action space: base x/y [m], base yaw [rad].
UNLIMITED_JOINT_BOUND = {"base_x": 3.0, "base_y": 3.0, "base_yaw": 2.0 * np.pi}


@dataclass(frozen=True)
class ActionSpec:
    """A Box action space with named fields and the checks of one step's action."""

    fields: tuple[str, ...]
    low: np.ndarray
    high: np.ndarray

    @property
    def space(self) -> spaces.Box:
        return spaces.Box(
            self.low.astype(np.float32), self.high.astype(np.float32), dtype=np.float32
        )

    def validate(self, action) -> tuple[np.ndarray, bool]:
        """Return the action as float64, clipped to the bounds, and whether it was clipped.

        Raises ValueError, changing nothing, on a wrong shape, NaN or inf, or (for ee_pose) a
        quaternion of zero norm.
        """
        try:
            array = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise ValueError(f"action must be numeric, got {type(action).__name__}: {err}") from err
        expected = (len(self.fields),)
        if array.shape != expected:
            raise ValueError(
                f"action has shape {array.shape}, expected {expected} = {list(self.fields)}"
            )
        bad = ~np.isfinite(array)
        if bad.any():
            names = ", ".join(f"{self.fields[i]}={array[i]}" for i in np.flatnonzero(bad))
            raise ValueError(f"action has non-finite fields: {names}")
        clipped = np.clip(array, self.low, self.high)
        if "qw" in self.fields:
            quat = clipped[3:7]
            if np.linalg.norm(quat) < 1e-6:
                raise ValueError(f"action quaternion (qw, qx, qy, qz) = {quat} has zero norm")
        return clipped, bool(np.any(clipped != array))


def make_action_spec(control_mode: str) -> ActionSpec:
    if control_mode == "ee_pose":
        fields = ("x", "y", "z", "qw", "qx", "qy", "qz", "gripper")
        low = np.array([*WORKSPACE_LOW_M, -1, -1, -1, -1, 0.0])
        high = np.array([*WORKSPACE_HIGH_M, 1, 1, 1, 1, 1.0])
        return ActionSpec(fields, low, high)
    if control_mode == "joint":
        low, high = [], []
        for name in C.JOINTS:
            bounds = C.JOINT_RANGES[name]
            if bounds is None:
                bound = UNLIMITED_JOINT_BOUND[name]
                bounds = (-bound, bound)
            low.append(bounds[0])
            high.append(bounds[1])
        return ActionSpec(C.JOINTS, np.array(low), np.array(high))
    raise ValueError(f"unknown control_mode {control_mode!r}")
