"""What every flow-generation model shares: the encoders, the step embedder and the interface.

A model is trained through `loss(batch)` (also its `forward`, so DistributedDataParallel sees
the call) and used through `generate(batch)`. Batches are dicts of tensors:
`image (B, 4, S, S)` RGB + EE mask in [0, 1], `goal (B, 3, S, S)` in [0, 1],
`query (B, N, 2)` and `tracks (B, H, N, 2)` in normalized coordinates ([-1, 1] over the image).
"""

from __future__ import annotations

import torch
from torch import nn

from ..common.dit import DiT, TimestepEmbedder
from ..common.encoders import ImageGoalEncoder
from .config import FlowGenConfig


class FlowModel(nn.Module):
    """Base class: `context(batch) -> (B, d)` = emb(I) + emb(G), computed once per flow."""

    def __init__(self, cfg: FlowGenConfig, in_dim: int, out_dim: int, max_positions: int | None):
        super().__init__()
        self.cfg = cfg
        model = cfg.model
        self.encoder = ImageGoalEncoder(model.hidden, model.gn_group_size, model.resnet_weights)
        self.time_embed = TimestepEmbedder(model.hidden)
        self.trunk = DiT(
            in_dim, out_dim, model.hidden, model.depth, model.heads, model.mlp_ratio, max_positions
        )

    @property
    def horizon(self) -> int:
        return self.cfg.flow.horizon

    @property
    def num_points(self) -> int:
        return self.cfg.flow.num_points

    def context(self, batch: dict) -> torch.Tensor:
        return self.encoder(batch["image"], batch["goal"])  # (B, d)

    def forward(self, batch: dict) -> torch.Tensor:
        return self.loss(batch)

    def loss(self, batch: dict) -> torch.Tensor:
        raise NotImplementedError

    def generate(self, batch: dict, **kwargs) -> torch.Tensor:
        """A flow `(B, H, N, 2)` in normalized coordinates; step 0 is the query grid."""
        raise NotImplementedError

    def model_calls(self) -> int:
        """Trunk calls per generated flow at the default settings."""
        raise NotImplementedError
