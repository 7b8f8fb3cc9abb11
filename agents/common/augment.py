"""Random translation of images (the random-crop augmentation of DrQ and Diffusion Policy),
done as replicate-pad + crop so that the image size is unchanged, and the seed of each step's
draws (so that a resumed run draws what an uninterrupted one would)."""

from __future__ import annotations

import torch
import torch.nn.functional as F


def random_offsets(batch: int, max_px: int, generator: torch.Generator | None) -> torch.Tensor:
    """(batch, 2) integer (dx, dy) offsets in [-max_px, max_px] [px]."""
    return torch.randint(-max_px, max_px + 1, (batch, 2), generator=generator)


def translate(images: torch.Tensor, offsets: torch.Tensor, max_px: int) -> torch.Tensor:
    """`images (B, C, S, S)` moved by `offsets (B, 2)` (|offset| <= max_px): content at pixel
    (u, v) moves to (u + dx, v + dy); the border is replicated into the uncovered strip."""
    size = images.shape[-1]
    padded = F.pad(images, (max_px,) * 4, mode="replicate")
    out = []
    for i, (dx, dy) in enumerate(offsets.tolist()):
        out.append(padded[i, :, max_px - dy : max_px - dy + size, max_px - dx : max_px - dx + size])
    return torch.stack(out)


def shift_seed(seed: int, step: int, rank: int = 0) -> int:
    """Seed of the offsets drawn at optimizer `step` on DDP `rank`.

    Seeded by the step (not a running generator) so that a resumed run draws the same offsets;
    the rank term gives every rank's shard its own offsets (rank 0 keeps the single-process
    seeds, so single-process runs are unchanged). The rank stride exceeds any run's steps, and
    stays within 32 bits for hundreds of ranks: torch's CPU generator keeps only the low 32
    bits of a seed (seeds 2**40 apart give the same numbers)."""
    return seed * 1_000_003 + step + rank * 10_000_019
