"""A row of evenly spaced frames of episode videos, one row per video, as one PNG: a look at
what a policy did without opening the mp4s (for READMEs). Each row is labelled with its file's
name.

python scripts/video_strip.py results/closed_loop/videos/*.mp4 --frames 6 --width 160 \
    --out results/closed_loop/episodes.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import imageio.v2 as imageio
import numpy as np

from faf_sim.eval.png import write_rgb_png


def read_frames(path: Path) -> list[np.ndarray]:
    reader = imageio.get_reader(str(path), format="FFMPEG")
    try:
        return [np.asarray(frame) for frame in reader]
    finally:
        reader.close()


def strip(
    frames: list[np.ndarray], count: int, width: int, label: str, span: tuple | None = None
) -> np.ndarray:
    """`count` frames from first to last (or from `span`'s first to its last index, clipped to
    the video), each resized to `width` px wide, side by side, with `label` and each frame's
    index written on it."""
    first, last = (0, len(frames) - 1) if span is None else span
    last = min(last, len(frames) - 1)
    picks = np.linspace(min(first, last), last, count).round().astype(int)
    tiles = []
    for index in picks:
        frame = frames[index]
        height = round(frame.shape[0] * width / frame.shape[1])
        tile = cv2.resize(frame, (width, height), interpolation=cv2.INTER_AREA)
        cv2.putText(tile, f"t={index}", (3, height - 4), cv2.FONT_HERSHEY_SIMPLEX, 0.35,
                    (255, 255, 0), 1, cv2.LINE_AA)  # fmt: skip
        tiles.append(tile)
    row = np.concatenate(tiles, axis=1)
    cv2.putText(row, label, (3, 11), cv2.FONT_HERSHEY_SIMPLEX, 0.38, (255, 255, 255), 1,
                cv2.LINE_AA)  # fmt: skip
    return row


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("videos", nargs="+", type=Path)
    parser.add_argument("--frames", type=int, default=6, help="frames per video")
    parser.add_argument("--width", type=int, default=160, help="px per frame")
    parser.add_argument(
        "--span", default=None, help="FIRST-LAST: the frames to pick from (default: all)"
    )
    parser.add_argument("--out", type=Path, required=True, help="PNG path")
    args = parser.parse_args(argv)
    if args.frames < 1 or args.width < 8:
        parser.error("--frames must be >= 1 and --width >= 8")
    span = None
    if args.span is not None:
        first, sep, last = args.span.partition("-")
        if not (sep and first.isdigit() and last.isdigit() and int(first) <= int(last)):
            parser.error(f"--span {args.span}: expected FIRST-LAST frame indices, FIRST <= LAST")
        span = (int(first), int(last))
    missing = [str(v) for v in args.videos if not v.is_file()]
    if missing:
        parser.error(f"no such video: {', '.join(missing)}")
    rows = [strip(read_frames(v), args.frames, args.width, v.stem, span) for v in args.videos]
    width = max(r.shape[1] for r in rows)
    rows = [np.pad(r, ((0, 0), (0, width - r.shape[1]), (0, 0))) for r in rows]
    write_rgb_png(np.concatenate(rows, axis=0), args.out)
    print(f"wrote {args.out} ({len(rows)} videos x {args.frames} frames)")


if __name__ == "__main__":
    main()
