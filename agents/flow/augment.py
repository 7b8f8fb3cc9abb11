"""Training-time augmentation of flow samples: a random translation of the whole sample.

`random_shift` moves I (RGB and EE mask), G and the flow by the same integer offset of up to
`max_px` pixels of the model image, a different offset for each sample
(agents/common/augment.py). The flow moves with the images, so the sample stays exact: the
pixel under a track point is the same before and after. The query grid moves too, so the
model also sees queries off the canonical grid.
"""

from __future__ import annotations

import torch

from ..common.augment import random_offsets, translate


def random_shift(batch: dict, max_px: int, generator: torch.Generator | None = None) -> dict:
    """A copy of `batch` (the format of agents/base) translated by a random (dx, dy) in
    [−max_px, max_px]² per sample: content at pixel (u, v) moves to (u + dx, v + dy)."""
    if max_px < 0:
        raise ValueError(f"max_px must be >= 0, got {max_px}")
    if max_px == 0:
        return batch
    image, goal = batch["image"], batch["goal"]
    b, _, size, _ = image.shape
    offsets = random_offsets(b, max_px, generator)  # (dx, dy) [px]
    # normalized coordinates span [−1, 1] over `size` pixels: one pixel is 2 / size
    delta = (2.0 / size) * offsets.to(batch["tracks"].dtype).to(batch["tracks"].device)
    out = dict(batch)
    out["image"] = translate(image, offsets, max_px)
    out["goal"] = translate(goal, offsets, max_px)
    out["tracks"] = batch["tracks"] + delta[:, None, None, :]
    out["query"] = batch["query"] + delta[:, None, :]
    return out
