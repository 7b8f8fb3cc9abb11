"""Scripted experts: the teleoperator of the paper, acting only through ee_pose actions."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from faf_sim.control.motion import Segment, SegmentPlayer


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
