"""MP4 writing for episode videos (imageio with its ffmpeg plugin), frame by frame or at once."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np


class Mp4Writer:
    """Streams (H, W, 3) uint8 frames into an H.264 mp4 at `fps`; use as a context manager.

    Frames go to ffmpeg as they come, so a long episode is never held in memory. Odd sizes are
    rounded up to even ones (yuv420p needs them); others are kept.
    """

    def __init__(self, path: str | Path, fps: float):
        import imageio.v2 as imageio

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.frames = 0
        self._writer = imageio.get_writer(
            str(self.path),
            format="FFMPEG",
            mode="I",
            fps=fps,
            codec="libx264",
            pixelformat="yuv420p",
            macro_block_size=2,
            ffmpeg_log_level="error",
        )

    def append(self, frame: np.ndarray) -> None:
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ValueError(
                f"frame has shape {frame.shape} {frame.dtype}, expected (H, W, 3) uint8"
            )
        self._writer.append_data(frame)
        self.frames += 1

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def __enter__(self) -> Mp4Writer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def write_mp4(path: str | Path, frames: Iterable[np.ndarray], fps: float) -> int:
    """Write `frames` to `path`; returns how many were written."""
    with Mp4Writer(path, fps) as writer:
        for frame in frames:
            writer.append(frame)
        return writer.frames
