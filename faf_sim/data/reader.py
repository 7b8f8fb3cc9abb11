"""Torch-free reader of the demo files: episodes, flow clips and policy samples.

A flow sample (DESIGN §8) is (I + EE mask, G, Ξ): I = the head_fixed frame at the clip
start, G = `goal_rgb` (the frame at `success_step`), and Ξ = the tracks at H frames evenly
spaced from the clip start to `success_step`, `frame_indices` (rounded to the nearest, numpy
rounds halves to even, as agents/flow_dataset.py). The grid is the one placed on frame 0 and
the EE mask is frame 0's, so clips start at frame 0 unless a caller asks otherwise.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np


def frame_indices(start: int, success_step: int, horizon: int) -> np.ndarray:
    """H frame indices evenly spaced from `start` to `success_step` (rounded to the nearest)."""
    return np.round(np.linspace(start, success_step, horizon)).astype(np.int64)


def demo_sort_key(name: str) -> int:
    return int(name.rsplit("_", 1)[-1])


class DemoReader:
    """One task file `DIR/<Name>.hdf5`, opened read-only (use as a context manager)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.file = h5py.File(self.path, "r")
        self.data = self.file["data"]

    def __enter__(self) -> DemoReader:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self.file.close()

    # ------------------------------------------------------------------ metadata
    @property
    def env_args(self) -> dict:
        return json.loads(self.data.attrs["env_args"])

    @property
    def config(self) -> dict:
        return json.loads(self.data.attrs["config"])

    @property
    def image_size(self) -> int:
        return int(self.env_args["image_size"])

    def demo_names(self, split: str | None = None) -> list[str]:
        """Every demo (in seed order), or those of `mask/<split>` (train, valid, test)."""
        if split is None:
            return sorted(self.data.keys(), key=demo_sort_key)
        if split not in self.file.get("mask", {}):
            raise KeyError(f"{self.path} has no split {split!r}")
        return [n.decode() if isinstance(n, bytes) else str(n) for n in self.file["mask"][split]]

    def __len__(self) -> int:
        return len(self.data)

    def attrs(self, demo: str | int) -> dict:
        g = self._group(demo)
        return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in g.attrs.items()}

    def _group(self, demo: str | int) -> h5py.Group:
        return self.data[demo if isinstance(demo, str) else f"demo_{demo}"]

    # ------------------------------------------------------------------ content
    def episode(self, demo: str | int, keys: list[str] | None = None) -> dict:
        """Every dataset of a demo (paths like "obs/head_fixed_rgb") and its attributes."""
        g = self._group(demo)
        out = self.attrs(demo)
        if keys is None:
            keys = []
            g.visit(lambda name: keys.append(name) if isinstance(g[name], h5py.Dataset) else None)
        for key in keys:
            out[key] = g[key][()]
        return out

    def flow_clip(self, demo: str | int, horizon: int = 8, start: int = 0) -> dict:
        """(I, EE mask, G, Ξ) of a clip from `start` to the success step.

        Returns image (R, R, 3) uint8, ee_mask (R, R) uint8 (frame 0's), goal (R, R, 3) uint8,
        tracks (H, N, 2) float32 [px], visible (H, N) bool, point_is_ee (N,) bool, frames (H,).
        """
        g = self._group(demo)
        success = int(g.attrs["success_step"])
        if not 0 <= start <= success:
            raise ValueError(f"clip start {start} outside [0, success_step={success}]")
        idx = frame_indices(start, success, horizon)
        return {
            "image": g["obs/head_fixed_rgb"][start],
            "ee_mask": g["ee_mask"][()],
            "goal": g["goal_rgb"][()],
            "tracks": g["flow/tracks"][idx].astype(np.float32),
            "visible": g["flow/visible"][idx].astype(bool),
            "point_is_ee": g["flow/point_is_ee"][()].astype(bool),
            "frames": idx,
        }

    def policy_sample(
        self,
        demo: str | int,
        t: int,
        chunk: int = 16,
        horizon: int = 8,
        state_keys: tuple[str, ...] = ("ee_pose", "gripper"),
        camera: str = "head_fixed",
    ) -> dict:
        """(O_t, s_t, flow, action chunk) at step t; the chunk repeats the last action past T.

        Returns obs (R, R, 3) uint8, state (S,) float32 (the `state_keys` observations),
        flow (H, N, 2) float32 [px] (the episode's Ξ from frame 0), flow_visible (H, N),
        actions (chunk, 8) float32, action_valid (chunk,) bool.
        """
        g = self._group(demo)
        T = int(g.attrs["num_samples"])
        if not 0 <= t < T:
            raise ValueError(f"step {t} outside [0, {T})")
        idx = np.minimum(np.arange(t, t + chunk), T - 1)
        flow_idx = frame_indices(0, int(g.attrs["success_step"]), horizon)
        state = np.concatenate([np.ravel(g[f"obs/{k}"][t]) for k in state_keys])
        return {
            "obs": g[f"obs/{camera}_rgb"][t],
            "state": state.astype(np.float32),
            "flow": g["flow/tracks"][flow_idx].astype(np.float32),
            "flow_visible": g["flow/visible"][flow_idx].astype(bool),
            "actions": g["actions"][()][idx].astype(np.float32),
            "action_valid": np.arange(t, t + chunk) < T,
        }
