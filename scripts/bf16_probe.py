"""`faf-sim train-policy` with one part of the bfloat16 forward pass kept in float32: which part
makes a long bf16 policy run break late? (results/closed_loop/long_bf16/: both 20,000-step bf16
runs rose from step ~10,000-11,500; a float32 replay from the same state did not.)

    python scripts/bf16_probe.py --fp32 norms|resnets|conditioning|trunk -- \
        train-policy ... --precision bf16

`norms`: GroupNorm and LayerNorm take float32 input and return float32, as CUDA's autocast
runs them (the CPU's runs them in bfloat16 after a bfloat16 convolution or linear layer).
`resnets`: the cameras' ResNet-18s run in float32 (channels-last, as in bf16); their
projections and the DiT trunk stay under autocast. `conditioning`: everything that makes the
adaLN conditioning c and its modulations runs in float32 (the cameras' projections after
their bfloat16 ResNet-18s, the state, flow, goal or word encoder, the time embedding, the sum,
and every block's adaLN linear); the ResNet-18 bodies and the DiT's token path (attention,
MLP) stay bfloat16. `trunk`: the DiT (its token path and its adaLN modulations) runs in
float32 on the bfloat16 conditioning; the encoders stay under autocast. A probe, not a
training option: the patch lives in this process only.
"""

from __future__ import annotations

import argparse
import sys

import torch
import torch.nn.functional as F
from torch import nn
from torchvision.models.resnet import ResNet


def _group_norm(self, x):
    with torch.autocast(x.device.type, enabled=False):
        return F.group_norm(x.float(), self.num_groups, self.weight, self.bias, self.eps)


def _layer_norm(self, x):
    with torch.autocast(x.device.type, enabled=False):
        return F.layer_norm(x.float(), self.normalized_shape, self.weight, self.bias, self.eps)


def _float32(forward):
    """`forward` with autocast off and its floating-point tensor arguments cast to float32."""

    def cast(a):
        return a.float() if torch.is_tensor(a) and a.is_floating_point() else a

    def wrapped(self, *args, **kwargs):
        args = [cast(a) for a in args]
        kwargs = {k: cast(a) for k, a in kwargs.items()}
        with torch.autocast("cpu", enabled=False):
            return forward(self, *args, **kwargs)

    return wrapped


def _projection_in_float32(self, image):
    x = (image - self.mean) / self.std
    if self.net.conv1.weight.is_contiguous(memory_format=torch.channels_last):
        x = x.contiguous(memory_format=torch.channels_last)
    features = self.net(x)  # bfloat16 under autocast
    with torch.autocast(x.device.type, enabled=False):
        return self.proj(features.float())


def _context_in_float32(self, batch):
    with torch.autocast("cpu", enabled=False):
        c = self.state_encoder(self.state_norm(batch["state"]).float())
    for camera in self.cameras:
        c = c + self.image_encoders[camera](batch[camera]).float()
    if "condition" in batch:
        cond = batch["condition"].float()
    elif self.cfg.cond == "goal":
        cond = self.cond_encoder(batch["goal"]).float()  # its projection patched as a camera's
    else:
        with torch.autocast("cpu", enabled=False):
            cond = self.condition(batch).float()
    return c + cond


def patch(part: str) -> None:
    from faf_sim.agents.common import dit
    from faf_sim.agents.policy import model

    if part == "norms":
        nn.GroupNorm.forward = _group_norm
        nn.LayerNorm.forward = _layer_norm
    elif part == "resnets":  # the cameras' ResNet-18s (torchvision's class; train-policy only)
        ResNet.forward = _float32(ResNet.forward)
    elif part == "trunk":  # as --precision bf16-encoders runs it (the same losses)
        dit.DiT.forward = _float32(dit.DiT.forward)
    else:
        model.ImageEncoder.forward = _projection_in_float32
        model.ChunkPolicy.context = _context_in_float32
        for module in (model.TimestepEmbedder, dit.DiTBlock, dit.FinalLayer):
            name = "forward" if module is model.TimestepEmbedder else "modulation"
            setattr(module, name, _float32(getattr(module, name)))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parts = ("norms", "resnets", "conditioning", "trunk")
    parser.add_argument("--fp32", choices=parts, required=True)
    parser.add_argument("cli", nargs=argparse.REMAINDER, help="-- then faf-sim's arguments")
    args = parser.parse_args()
    cli = args.cli[1:] if args.cli[:1] == ["--"] else args.cli
    if not cli or cli[0] != "train-policy":
        parser.error("give `-- train-policy ...` after the options")
    patch(args.fp32)
    from faf_sim.cli import main as faf_sim

    return faf_sim(cli)


if __name__ == "__main__":
    sys.exit(main())
