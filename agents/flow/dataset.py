"""Flow training samples from the demo HDF5 files (DESIGN §8).

A sample is (I + EE mask, G, Ξ): I = `obs/head_fixed_rgb[0]` with `ee_mask` as a 4th channel,
G = `goal_rgb`, and Ξ = `flow/tracks` at H frames evenly spaced from the clip start (frame 0)
to `success_step`: frames `np.round(np.linspace(0, success_step, H))` (numpy rounds halves to
even). Images are resized to the model's size; coordinates are normalized by the data's image
size R: x_norm = 2·uv_px / R − 1 (pixel-edge convention: [0, R] px -> [−1, 1]).

Splits: `train` = `mask/train` of the training tasks; `in_domain` = `mask/test` (held-out
seeds) of the training tasks; `zero_shot` = every demo of the held-out tasks. A separately
collected test set (`test_set=True`, e.g. `faf-sim collect --seed-start 1000`) has no training
demos: there `in_domain` is every demo of a training task; `check_disjoint_seeds` makes sure
that none of its seeds was used for training.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
import torch
import torch.nn.functional as F

SPLITS = ("train", "valid", "in_domain", "zero_shot")


def frame_indices(success_step: int, horizon: int) -> np.ndarray:
    """H frame indices evenly spaced from 0 to `success_step` (rounded to the nearest)."""
    return np.round(np.linspace(0, success_step, horizon)).astype(np.int64)


def to_normalized(uv_px, image_px: float):
    return 2.0 * uv_px / image_px - 1.0


def to_pixels(x_norm, image_px: float):
    return (x_norm + 1.0) * image_px / 2.0


@dataclass
class FlowDemos:
    """Arrays of M samples (numpy, images uint8 at the model size)."""

    image: np.ndarray  # (M, 4, S, S) uint8: RGB + EE mask (0/255)
    goal: np.ndarray  # (M, 3, S, S) uint8
    tracks_px: np.ndarray  # (M, H, N, 2) float32 [px of the data image]
    visible: np.ndarray  # (M, H, N) bool
    point_is_ee: np.ndarray  # (M, N) bool
    image_px: np.ndarray  # (M,) data image size R [px]
    task: list[str]  # (M,)
    demo: list[str]  # (M,)
    seed: np.ndarray  # (M,) int64: the episode seed of each sample's demo

    def __len__(self) -> int:
        return len(self.task)

    def subset(self, index: slice) -> FlowDemos:
        """The samples of `index` (a slice), as a FlowDemos."""
        return FlowDemos(**{key: val[index] for key, val in vars(self).items()})


def _resize(images: np.ndarray, size: int, mode: str) -> np.ndarray:
    """(M, C, R, R) uint8 -> (M, C, S, S) uint8."""
    if images.shape[-1] == size:
        return images
    x = torch.from_numpy(images).float()
    if mode == "nearest":
        out = F.interpolate(x, size=(size, size), mode="nearest")
    else:
        out = F.interpolate(x, size=(size, size), mode="bilinear", antialias=True)
    return out.round().clamp(0, 255).to(torch.uint8).numpy()


def task_files(data_dir: str | Path) -> dict[str, Path]:
    files = {p.stem: p for p in sorted(Path(data_dir).glob("*.hdf5"))}
    if not files:
        raise FileNotFoundError(f"no <Task>.hdf5 files in {data_dir}")
    return files


def split_demo_names(
    f: h5py.File, split: str, zero_shot: bool, test_set: bool = False
) -> list[str]:
    """Demo names of `split` in one task file (`test_set`: a file of test demos only)."""
    # every demo of a held-out task is zero-shot; every demo of a test set's task is in-domain
    every = "zero_shot" if zero_shot else ("in_domain" if test_set else None)
    if every:
        if split != every:
            return []
        return sorted(f["data"].keys(), key=lambda name: int(name.split("_")[-1]))
    key = {"train": "train", "valid": "valid", "in_domain": "test"}.get(split)
    if key is None or key not in f["mask"]:
        return []
    return [name.decode() if isinstance(name, bytes) else str(name) for name in f["mask"][key][()]]


def demo_seeds(data_dir) -> dict[str, set[int]]:
    """`{task: seeds of its demos}` of every task file under `data_dir`."""
    seeds = {}
    for task, path in task_files(data_dir).items():
        with h5py.File(path, "r") as f:
            seeds[task] = {int(g.attrs["seed"]) for g in f["data"].values()}
    return seeds


def check_disjoint_seeds(train_dir, test_dir) -> None:
    """Raise ValueError if a demo of `test_dir` has the seed of a demo of `train_dir` (same
    task): the same seed is the same scene, so it would not be a held-out demo."""
    train = demo_seeds(train_dir)
    shared = {
        task: sorted(seeds & train.get(task, set())) for task, seeds in demo_seeds(test_dir).items()
    }
    shared = {task: seeds for task, seeds in shared.items() if seeds}
    if shared:
        first = ", ".join(f"{task}: {seeds[:5]}" for task, seeds in sorted(shared.items()))
        raise ValueError(
            f"test set {test_dir} repeats seeds of {train_dir} ({first}); collect it with a "
            "--seed-start past the training seeds"
        )


def load_demos(
    data_dir,
    split: str,
    horizon: int,
    image_size: int,
    zero_shot_tasks=(),
    max_demos=None,
    test_set: bool = False,
) -> FlowDemos:
    """Every sample of `split` under `data_dir`, images resized to `image_size` [px].
    `test_set`: `data_dir` holds test demos only (see the module docstring)."""
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r}; expected one of {SPLITS}")
    keys = ("image", "goal", "tracks", "visible", "ee", "px", "task", "demo", "seed")
    cols = {k: [] for k in keys}
    for task, path in task_files(data_dir).items():
        with h5py.File(path, "r") as f:
            for name in split_demo_names(f, split, task in zero_shot_tasks, test_set):
                g = f["data"][name]
                idx = frame_indices(int(g.attrs["success_step"]), horizon)
                rgb = g["obs/head_fixed_rgb"][0]  # (R, R, 3) uint8
                mask = (g["ee_mask"][()] > 0).astype(np.uint8) * 255  # (R, R)
                cols["image"].append(np.concatenate([rgb, mask[..., None]], -1).transpose(2, 0, 1))
                cols["goal"].append(g["goal_rgb"][()].transpose(2, 0, 1))
                cols["tracks"].append(g["flow/tracks"][idx].astype(np.float32))
                cols["visible"].append(g["flow/visible"][idx].astype(bool))
                cols["ee"].append(g["flow/point_is_ee"][()].astype(bool))
                cols["px"].append(rgb.shape[0])
                cols["task"].append(task)
                cols["demo"].append(name)
                cols["seed"].append(int(g.attrs["seed"]))
                if max_demos and len(cols["task"]) >= max_demos:
                    break
        if max_demos and len(cols["task"]) >= max_demos:
            break
    if not cols["task"]:
        raise ValueError(f"split {split!r} of {data_dir} has no demos")
    image = np.stack(cols["image"])
    rgb = _resize(image[:, :3], image_size, "bilinear")
    mask = _resize(image[:, 3:], image_size, "nearest")
    return FlowDemos(
        image=np.concatenate([rgb, mask], axis=1),
        goal=_resize(np.stack(cols["goal"]), image_size, "bilinear"),
        tracks_px=np.stack(cols["tracks"]),
        visible=np.stack(cols["visible"]),
        point_is_ee=np.stack(cols["ee"]),
        image_px=np.asarray(cols["px"], dtype=np.float32),
        task=cols["task"],
        demo=cols["demo"],
        seed=np.asarray(cols["seed"], dtype=np.int64),
    )


def flow_inputs(
    rgb: np.ndarray, ee_mask: np.ndarray, goal: np.ndarray, query_px: np.ndarray, image_size: int
) -> dict:
    """One flow-generation input as training sees it (load_demos + FlowDataset), batch 1:
    `rgb (R, R, 3)` uint8 (I), `ee_mask (R, R)`, `goal (R, R, 3)` uint8 (G) and the query
    grid `query_px (N, 2)` [px of R] -> `image (1, 4, S, S)`, `goal (1, 3, S, S)`, `query
    (1, N, 2)` normalized; e.g. for a flow generated at the start of a closed-loop episode."""
    R = float(rgb.shape[0])
    mask = (np.asarray(ee_mask) > 0).astype(np.uint8)[None, None] * 255  # (1, 1, R, R)
    image = np.concatenate(
        [
            _resize(np.asarray(rgb).transpose(2, 0, 1)[None], image_size, "bilinear"),
            _resize(mask, image_size, "nearest"),
        ],
        axis=1,
    )
    goal_chw = _resize(np.asarray(goal).transpose(2, 0, 1)[None], image_size, "bilinear")
    query = to_normalized(torch.from_numpy(np.asarray(query_px, dtype=np.float32)), R)
    return {
        "image": torch.from_numpy(image).float() / 255.0,
        "goal": torch.from_numpy(goal_chw).float() / 255.0,
        "query": query[None],
    }


class FlowDataset(torch.utils.data.Dataset):
    """Torch view of `FlowDemos`: dict samples in the model's batch format (see agents/base)."""

    def __init__(self, demos: FlowDemos):
        self.demos = demos

    def __len__(self) -> int:
        return len(self.demos)

    def __getitem__(self, i: int) -> dict:
        d = self.demos
        tracks = to_normalized(torch.from_numpy(d.tracks_px[i]), float(d.image_px[i]))
        return {
            "image": torch.from_numpy(d.image[i]).float() / 255.0,  # (4, S, S)
            "goal": torch.from_numpy(d.goal[i]).float() / 255.0,  # (3, S, S)
            "tracks": tracks,  # (H, N, 2) normalized
            "query": tracks[0].clone(),  # (N, 2) normalized
            "point_is_ee": torch.from_numpy(d.point_is_ee[i]),  # (N,)
        }


def collate(samples: list[dict]) -> dict:
    return {key: torch.stack([s[key] for s in samples]) for key in samples[0]}
