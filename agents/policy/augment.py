"""Training-time augmentation of policy samples: a random shift of each observation image
(agents/common/augment.py) and noise on the conditioning flow (config.FlowNoiseConfig)."""

from __future__ import annotations

import torch

from ..common.augment import random_offsets, shift_seed, translate
from .config import FlowNoiseConfig, PolicyConfig


def noisy_flow(flow: torch.Tensor, noise: FlowNoiseConfig, generator: torch.Generator):
    """`flow (B, H, N, 2)` with FlowNoiseConfig's offset, displacement scale and per-step noise
    on a random `noise.prob` of the samples; step 0 (the query grid) stays exact."""
    b, horizon = flow.shape[:2]
    draw = lambda *shape: torch.randn(*shape, generator=generator)  # noqa: E731
    hit = (torch.rand(b, generator=generator) < noise.prob).float().view(b, 1, 1, 1)
    offset = noise.offset_std * draw(b, 1, 1, 2)
    scale = 1.0 + noise.scale * (2 * torch.rand(b, 1, 1, 1, generator=generator) - 1)
    ramp = torch.linspace(0.0, 1.0, horizon).view(1, horizon, 1, 1)
    jitter = noise.point_std * ramp * draw(*flow.shape)
    query = flow[:, :1]
    moved = query + scale * (flow - query) + (offset + jitter) * (ramp > 0)
    out = hit * moved + (1 - hit) * flow
    out[:, 0] = flow[:, 0]
    return out


def make_augment(cfg: PolicyConfig):
    """`augment(batch, step, rank)` for the training loop, seeded by the step; None when the
    config asks for neither augmentation."""
    tc = cfg.train
    use_flow_noise = cfg.cond == "flow" and cfg.flow_noise.prob > 0
    if not tc.shift_px and not use_flow_noise:
        return None

    def augment(batch: dict, step: int, rank: int) -> dict:
        generator = torch.Generator().manual_seed(shift_seed(tc.seed, step, rank))
        out = dict(batch)
        if tc.shift_px:
            for camera in cfg.model.cameras:
                images = batch[camera]
                offsets = random_offsets(images.shape[0], tc.shift_px, generator)
                out[camera] = translate(images, offsets, tc.shift_px)
        if use_flow_noise:
            device = batch["flow"].device
            out["flow"] = noisy_flow(batch["flow"].cpu(), cfg.flow_noise, generator).to(device)
        return out

    return augment
