"""Torch Datasets over the demo files (DESIGN §8), read lazily through faf_sim.data.reader.

`DemoFlowDataset`: flow-generation samples (I + EE mask as alpha, G, Ξ at H frames evenly
spaced from the clip start to the success step), in the batch format of agents/base.py and
with the coordinate normalization of agents/flow_dataset.py (x = 2 uv / R - 1).
`DemoPolicyDataset`: policy samples (O_t, s_t, flow, action chunk) for every step t of every
demo. Both keep no data in memory; each worker process opens the files on first use.
(agents/flow_dataset.load_demos is the eager, all-in-memory loader the flow trainer uses; both
read the same layout, these through the torch-free `DemoReader`.)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from faf_sim.data.reader import DemoReader

from .dataset import to_normalized


def _files(data: str | Path | list) -> list[Path]:
    if isinstance(data, (list, tuple)):
        return [Path(p) for p in data]
    path = Path(data)
    files = [path] if path.is_file() else sorted(path.glob("*.hdf5"))
    if not files:
        raise FileNotFoundError(f"no <Task>.hdf5 files at {data}")
    return files


def _image(rgb: np.ndarray, size: int | None, nearest: bool = False) -> torch.Tensor:
    """(R, R, C) uint8 -> (C, S, S) float in [0, 1]."""
    x = torch.from_numpy(np.ascontiguousarray(rgb)).permute(2, 0, 1).float() / 255.0
    if size is not None and size != x.shape[-1]:
        mode = {"mode": "nearest"} if nearest else {"mode": "bilinear", "antialias": True}
        x = F.interpolate(x[None], size=(size, size), **mode)[0]
    return x


class _DemoFiles(torch.utils.data.Dataset):
    def __init__(self, data, split: str | None):
        self.paths = _files(data)
        self.split = split
        self._readers: dict[int, DemoReader] = {}
        self.demos: list[tuple[int, str]] = []  # (file index, demo name)
        for k, path in enumerate(self.paths):
            with DemoReader(path) as reader:
                self.demos += [(k, name) for name in reader.demo_names(split)]

    def reader(self, k: int) -> DemoReader:
        if k not in self._readers:  # opened lazily: h5py handles must not cross a fork
            self._readers[k] = DemoReader(self.paths[k])
        return self._readers[k]

    def __getstate__(self):
        return {**self.__dict__, "_readers": {}}


class DemoFlowDataset(_DemoFiles):
    """Samples `image (4, S, S)`, `goal (3, S, S)` in [0, 1], `tracks (H, N, 2)` and `query
    (N, 2)` normalized, `visible (H, N)`, `point_is_ee (N,)`; S = `image_size` (None: R)."""

    def __init__(self, data, split: str | None = "train", horizon: int = 8, image_size=None):
        super().__init__(data, split)
        self.horizon = horizon
        self.image_size = image_size

    def __len__(self) -> int:
        return len(self.demos)

    def __getitem__(self, i: int) -> dict:
        k, name = self.demos[i]
        clip = self.reader(k).flow_clip(name, self.horizon)
        R = float(clip["image"].shape[0])
        rgb = _image(clip["image"], self.image_size)
        alpha = (clip["ee_mask"] > 0)[..., None].astype(np.uint8) * 255  # (R, R, 1)
        mask = _image(alpha, self.image_size, nearest=True)
        tracks = to_normalized(torch.from_numpy(clip["tracks"]), R)
        return {
            "image": torch.cat([rgb, mask], dim=0),  # (4, S, S)
            "goal": _image(clip["goal"], self.image_size),  # (3, S, S)
            "tracks": tracks,  # (H, N, 2)
            "query": tracks[0].clone(),  # (N, 2)
            "visible": torch.from_numpy(clip["visible"]),  # (H, N)
            "point_is_ee": torch.from_numpy(clip["point_is_ee"]),  # (N,)
        }


class DemoPolicyDataset(_DemoFiles):
    """Samples `obs (3, S, S)` in [0, 1], `state (D,)`, `flow (H, N, 2)` normalized (the
    episode's Ξ), `flow_visible (H, N)`, `actions (chunk, 8)`, `action_valid (chunk,)`."""

    def __init__(
        self,
        data,
        split: str | None = "train",
        chunk: int = 16,
        horizon: int = 8,
        image_size=None,
        state_keys: tuple[str, ...] = ("ee_pose", "gripper"),
    ):
        super().__init__(data, split)
        self.chunk, self.horizon, self.image_size = chunk, horizon, image_size
        self.state_keys = state_keys
        self.index: list[tuple[int, str, int]] = []
        for k, name in self.demos:
            steps = int(self.reader(k).attrs(name)["num_samples"])
            self.index += [(k, name, t) for t in range(steps)]

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, i: int) -> dict:
        k, name, t = self.index[i]
        reader = self.reader(k)
        s = reader.policy_sample(name, t, self.chunk, self.horizon, self.state_keys)
        R = float(s["obs"].shape[0])
        return {
            "obs": _image(s["obs"], self.image_size),  # (3, S, S)
            "state": torch.from_numpy(s["state"]),  # (D,)
            "flow": to_normalized(torch.from_numpy(s["flow"]), R),  # (H, N, 2)
            "flow_visible": torch.from_numpy(s["flow_visible"]),  # (H, N)
            "actions": torch.from_numpy(s["actions"]),  # (chunk, 8)
            "action_valid": torch.from_numpy(s["action_valid"]),  # (chunk,)
        }
