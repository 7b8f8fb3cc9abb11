"""Image encoders: torchvision ResNet-18 with GroupNorm, one for I (RGB + EE mask) and one for G.

BatchNorm is replaced by GroupNorm with 16 channels per group, as in Diffusion Policy, so that
the encoders behave the same at batch 1 and under DDP. `weights=None` by default: no weights
can be downloaded here; `load_resnet_state_dict` takes a local (e.g. ImageNet) state dict.
"""

from __future__ import annotations

from pathlib import Path

import torch
import torchvision
from torch import nn

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


def resnet18_gn(in_channels: int, group_size: int = 16) -> nn.Module:
    """ResNet-18 trunk `(B, in_channels, S, S)` -> `(B, 512)` features, GroupNorm throughout."""
    net = torchvision.models.resnet18(
        weights=None, norm_layer=lambda channels: nn.GroupNorm(channels // group_size, channels)
    )
    if in_channels != 3:
        net.conv1 = nn.Conv2d(in_channels, 64, kernel_size=7, stride=2, padding=3, bias=False)
    net.fc = nn.Identity()
    return net


def load_resnet_state_dict(net: nn.Module, path: str | Path) -> None:
    """Load a torchvision ResNet-18 state dict (BatchNorm or GroupNorm) into `resnet18_gn`.

    BatchNorm running statistics and the classifier are dropped (GroupNorm has neither);
    norm weights and biases map one to one. For a 4-channel first convolution the RGB filters
    are copied and the mask channel's filter starts at zero.
    """
    state = torch.load(path, map_location="cpu", weights_only=True)
    state = {
        key: val
        for key, val in state.items()
        if not key.startswith("fc.")
        and not key.endswith(("running_mean", "running_var", "num_batches_tracked"))
    }
    conv = state.get("conv1.weight")  # (64, 3, 7, 7)
    target = net.conv1.weight
    if conv is not None and conv.shape[1] != target.shape[1]:
        adapted = torch.zeros_like(target)
        channels = min(conv.shape[1], target.shape[1])
        adapted[:, :channels] = conv[:, :channels]
        state["conv1.weight"] = adapted
    missing, unexpected = net.load_state_dict(state, strict=False)
    if missing or unexpected:
        raise ValueError(
            f"ResNet-18 state dict {path} does not fit: missing {missing}, unexpected {unexpected}"
        )


class ImageGoalEncoder(nn.Module):
    """emb(I) + emb(G): `image (B, 4, S, S)` in [0, 1] (RGB + EE mask), `goal (B, 3, S, S)`
    in [0, 1] -> `(B, d)`."""

    def __init__(self, hidden: int, group_size: int = 16, weights_path: str | None = None):
        super().__init__()
        self.image_net = resnet18_gn(4, group_size)
        self.goal_net = resnet18_gn(3, group_size)
        if weights_path:
            load_resnet_state_dict(self.image_net, weights_path)
            load_resnet_state_dict(self.goal_net, weights_path)
        self.image_proj = nn.Linear(512, hidden)
        self.goal_proj = nn.Linear(512, hidden)
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(IMAGENET_STD).view(1, 3, 1, 1), persistent=False)

    def _rgb(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean) / self.std

    def forward(self, image: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        if image.shape[1] != 4 or goal.shape[1] != 3:
            raise ValueError(
                f"image has {image.shape[1]} channels and goal {goal.shape[1]}; expected 4 and 3"
            )
        image_in = torch.cat([self._rgb(image[:, :3]), 2 * image[:, 3:] - 1], dim=1)
        emb_i = self.image_proj(self.image_net(image_in))  # (B, d)
        emb_g = self.goal_proj(self.goal_net(self._rgb(goal)))  # (B, d)
        return emb_i + emb_g
