"""Random-shift augmentation (agents/augment.py): images and flow move together."""

import pytest
import torch

from faf_sim.agents.common.augment import shift_seed
from faf_sim.agents.flow.augment import random_shift
from faf_sim.agents.flow.dataset import to_pixels

S = 16


def _batch(b=6):
    image = torch.zeros(b, 4, S, S)
    goal = torch.zeros(b, 3, S, S)
    u, v = 7, 5  # one bright pixel in I (RGB and mask) and one in G, tracked by point 0
    image[:, :, v, u] = 1.0
    goal[:, :, v + 2, u + 1] = 1.0
    centre = torch.tensor([(u + 0.5) * 2 / S - 1, (v + 0.5) * 2 / S - 1])
    tracks = torch.zeros(b, 3, 2, 2)
    tracks[:, :, 0] = centre
    tracks[:, -1, 0] = centre + torch.tensor([1.0, 2.0]) * 2 / S  # ends on G's bright pixel
    return {"image": image, "goal": goal, "tracks": tracks, "query": tracks[:, 0].clone()}


def _bright(img):  # (C, S, S) -> (u, v) of the brightest pixel of channel 0
    idx = int(torch.argmax(img[0]))
    return idx % S, idx // S


def test_shift_moves_images_and_flow_together():
    batch = _batch()
    out = random_shift(batch, 3, torch.Generator().manual_seed(0))
    moved = 0
    for i in range(len(batch["image"])):
        u, v = (to_pixels(out["tracks"][i, 0, 0], S) - 0.5).round().int().tolist()
        assert _bright(out["image"][i]) == (u, v)  # I's pixel is under the shifted query
        assert out["image"][i, 3, v, u] == 1.0  # the EE mask moved with the RGB
        ug, vg = (to_pixels(out["tracks"][i, -1, 0], S) - 0.5).round().int().tolist()
        assert _bright(out["goal"][i]) == (ug, vg)  # the last step still ends on G's pixel
        moved += (u, v) != (7, 5)
    assert moved > 0, "some sample should have moved"
    torch.testing.assert_close(out["query"], out["tracks"][:, 0])
    assert out["image"].shape == batch["image"].shape
    # the input batch is not modified
    assert _bright(batch["image"][0]) == (7, 5)


def test_shift_is_seeded_and_zero_is_identity():
    batch = _batch()
    a = random_shift(batch, 2, torch.Generator().manual_seed(4))
    b = random_shift(batch, 2, torch.Generator().manual_seed(4))
    torch.testing.assert_close(a["tracks"], b["tracks"])
    assert random_shift(batch, 0) is batch
    with pytest.raises(ValueError, match="max_px"):
        random_shift(batch, -1)


def test_shift_seed_differs_across_ranks_and_keeps_single_process_seeds():
    # rank 0 keeps the seeds the committed single-process runs were trained with
    assert shift_seed(0, 17) == shift_seed(0, 17, rank=0) == 17
    assert shift_seed(3, 5) == 3 * 1_000_003 + 5
    # every DDP rank draws its own offsets for its own shard at the same step
    batch = _batch()
    per_rank = [
        random_shift(batch, 4, torch.Generator().manual_seed(shift_seed(0, 9, rank)))["query"]
        for rank in range(4)
    ]
    assert all(not torch.equal(per_rank[0], other) for other in per_rank[1:])
    # distinct in the 32 bits that torch's CPU generator keeps, for a paper-length run
    steps = range(0, 100_000, 7)
    seeds = {shift_seed(0, step, rank) % 2**32 for step in steps for rank in range(8)}
    assert len(seeds) == 8 * len(steps)
