"""Scripted experts: the teleoperator of the paper, acting only through ee_pose actions."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from faf_sim.control.motion import PoseFn, Segment, SegmentPlayer


class SegmentExpert:
    """An expert that plays a list of segments (faf_sim.control.motion) on its env.

    `act(obs)` returns the next ee_pose action; `done` is True once every segment has played.
    Segments may be added while it runs (`plan`), e.g. once a grasp has been observed.
    """

    def __init__(self, env, segments: Sequence[Segment] = ()):
        self.env = env
        self.player = SegmentPlayer(env.ee_pose(), env.gripper_state(), env.control_dt)
        self.player.extend(segments)

    def plan(self, segments: Sequence[Segment]) -> None:
        self.player.extend(segments)

    @property
    def done(self) -> bool:
        return self.player.done

    def act(self, obs: dict | None = None) -> np.ndarray:
        return self.player.next_action().astype(np.float32)


def grasp_and_lift(
    raised: np.ndarray | PoseFn,
    above: np.ndarray | PoseFn,
    at: np.ndarray | PoseFn,
    lifted: np.ndarray | PoseFn,
    speed: float,
    rng: np.random.Generator,
) -> list[Segment]:
    """The segments that open a teleoperator's grasp of a held object (StackCup, WaterPlant):
    raise the hand with the gripper open, go above the grasp point, descend, close, settle for
    0.2-0.5 s (drawn from `rng`), lift. Targets are poses or callables as in `Segment`;
    durations scale with 1 / `speed`."""
    return [
        Segment(raised, 2.0 / speed, gripper=0.0, name="raise"),
        Segment(above, 2.5 / speed, name="approach"),
        Segment(at, 1.5 / speed, name="descend"),
        Segment(None, 1.0, gripper=1.0, name="grasp"),
        Segment(None, rng.uniform(0.2, 0.5), name="settle"),
        Segment(lifted, 1.5 / speed, name="lift"),
    ]
