"""Training-time augmentation of flow samples: a random translation of the whole sample.

`random_shift` moves I (RGB and EE mask), G and the flow by the same integer offset of up to
`max_px` pixels of the model image, a different offset for each sample (the random-crop
augmentation of DrQ and Diffusion Policy, done as replicate-pad + crop so that the image size is
unchanged). The flow moves with the images, so the sample stays exact: the pixel under a
track point is the same before and after. The query grid moves too, so the model also sees
queries off the canonical grid.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F


def shift_seed(seed: int, step: int, rank: int = 0) -> int:
    """Seed of the offsets drawn at optimizer `step` on DDP `rank`.

    Seeded by the step (not a running generator) so that a resumed run draws the same offsets;
    the rank term gives every rank's shard its own offsets (rank 0 keeps the single-process
    seeds, so single-process runs are unchanged). The rank stride exceeds any run's steps, and
    stays within 32 bits for hundreds of ranks: torch's CPU generator keeps only the low 32
    bits of a seed (seeds 2**40 apart give the same numbers)."""
    return seed * 1_000_003 + step + rank * 10_000_019


def random_shift(batch: dict, max_px: int, generator: torch.Generator | None = None) -> dict:
    """A copy of `batch` (the format of agents/base) translated by a random (dx, dy) in
    [−max_px, max_px]² per sample: content at pixel (u, v) moves to (u + dx, v + dy)."""
    if max_px < 0:
        raise ValueError(f"max_px must be >= 0, got {max_px}")
    if max_px == 0:
        return batch
    image, goal = batch["image"], batch["goal"]
    b, _, size, _ = image.shape
    offsets = torch.randint(-max_px, max_px + 1, (b, 2), generator=generator)  # (dx, dy) [px]
    pad = (max_px,) * 4
    padded_image = F.pad(image, pad, mode="replicate")
    padded_goal = F.pad(goal, pad, mode="replicate")
    images, goals = [], []
    for i, (dx, dy) in enumerate(offsets.tolist()):
        rows = slice(max_px - dy, max_px - dy + size)
        cols = slice(max_px - dx, max_px - dx + size)
        images.append(padded_image[i, :, rows, cols])
        goals.append(padded_goal[i, :, rows, cols])
    # normalized coordinates span [−1, 1] over `size` pixels: one pixel is 2 / size
    delta = (2.0 / size) * offsets.to(batch["tracks"].dtype).to(batch["tracks"].device)
    out = dict(batch)
    out["image"] = torch.stack(images)
    out["goal"] = torch.stack(goals)
    out["tracks"] = batch["tracks"] + delta[:, None, None, :]
    out["query"] = batch["query"] + delta[:, None, :]
    return out
