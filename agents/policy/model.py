"""The Action Generation module (paper §4, Eq. 7): a DiT over an action chunk, conditioned
through adaLN-Zero on one vector c = emb(r) + Σ_cameras emb(O_t) + emb(s_t) + emb(condition).

The condition is the flow X_{0:H−1} (FaF, its baselines and the Oracle), the goal image G
(DP-Goal) or the instruction (DP-Lang: a learned embedding of its words, mean-pooled; no
pretrained text encoder can be downloaded here). Training: a^r = r a + (1 − r) ε on the
optimal-transport path, target velocity a − ε (Eq. 7). Inference: Euler integration of the
velocity from r = 0 (noise) to r = 1 in `ode_steps` steps; the observation and condition are
encoded once per call.

Batches are dicts of tensors (agents/policy/dataset.PolicyDataset): `<camera> (B, 3, S, S)` in
[0, 1], `state (B, cfg.state_dim)`, `actions (B, C, ACTION_DIM)` in physical units (the model
normalizes them with the training set's statistics, kept in its state dict), and `flow
(B, H, N, 2)` + `point_is_ee (B, N)` | `goal (B, 3, S, S)` | `words (B, MAX_WORDS)`.
"""

from __future__ import annotations

import torch
from torch import nn

from ..common.dit import DiT, TimestepEmbedder
from ..common.encoders import IMAGENET_MEAN, IMAGENET_STD, load_resnet_state_dict, resnet18_gn
from .actions import ACTION_DIM, GRIPPER
from .config import PolicyConfig
from .dataset import MAX_WORDS, PAD

# Sinusoidal embeddings are tuned for integer times up to ~1000 (DiT's diffusion steps): the
# flow-matching time r in [0, 1] is scaled onto that range.
TIME_SCALE = 1000.0


class Normalizer(nn.Module):
    """x -> (x − offset) / scale per dimension, fitted on the training set; kept as buffers so
    that a checkpoint carries the statistics it was trained with."""

    def __init__(self, dim: int):
        super().__init__()
        self.register_buffer("offset", torch.zeros(dim))
        self.register_buffer("scale", torch.ones(dim))

    def set(self, offset: torch.Tensor, scale: torch.Tensor) -> None:
        self.offset.copy_(offset)
        self.scale.copy_(torch.clamp(scale, min=1e-4))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.offset) / self.scale

    def inverse(self, y: torch.Tensor) -> torch.Tensor:
        return y * self.scale + self.offset


def action_statistics(actions: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(offset, scale) mapping each action dimension's training range onto [−1, 1] (Diffusion
    Policy's min-max normalization); the r6 columns are unit vectors already and keep
    offset 0, scale 1."""
    low, high = actions.min(0).values, actions.max(0).values
    offset, scale = (high + low) / 2, (high - low) / 2
    offset[3:9], scale[3:9] = 0.0, 1.0
    return offset, scale


def state_statistics(states: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(mean, std) of each state dimension over the training set."""
    return states.mean(0), states.std(0)


class SpatialSoftmax(nn.Module):
    """`(B, C, h, w)` features -> `(B, 2 K)`: K keypoints (a 1x1 convolution), each the expected
    (x, y) in [-1, 1] of a softmax over the map's positions (Levine et al. 2016; the pooling of
    robomimic's and Diffusion Policy's ResNets). Global averaging keeps what fires but not
    where; a grasp needs where."""

    def __init__(self, channels: int, keypoints: int):
        super().__init__()
        self.conv = nn.Conv2d(channels, keypoints, kernel_size=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h, w = x.shape[-2:]
        weights = self.conv(x).flatten(2).softmax(-1)  # (B, K, h w)
        ys, xs = torch.meshgrid(
            torch.linspace(-1.0, 1.0, h, device=x.device),
            torch.linspace(-1.0, 1.0, w, device=x.device),
            indexing="ij",
        )
        positions = torch.stack([xs.flatten(), ys.flatten()], dim=-1)  # (h w, 2)
        return (weights @ positions).flatten(1)  # (B, 2 K)


class ImageEncoder(nn.Module):
    """A GroupNorm ResNet-18 (as the flow models') and a projection: `(B, 3, S, S)` in [0, 1]
    -> `(B, d)`. `pool`: "avg" (torchvision's) or "spatial_softmax" over `keypoints`."""

    def __init__(
        self,
        hidden: int,
        group_size: int,
        weights_path: str | None,
        pool: str = "avg",
        keypoints: int = 32,
    ):
        super().__init__()
        self.net = resnet18_gn(3, group_size)
        if weights_path:
            load_resnet_state_dict(self.net, weights_path)
        features = 512
        if pool == "spatial_softmax":  # in the ResNet's avgpool slot: its state keys stay
            self.net.avgpool = SpatialSoftmax(512, keypoints)
            features = 2 * keypoints
        self.proj = nn.Linear(features, hidden)
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(IMAGENET_STD).view(1, 3, 1, 1), persistent=False)

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        x = (image - self.mean) / self.std
        if self.net.conv1.weight.is_contiguous(memory_format=torch.channels_last):
            x = x.contiguous(memory_format=torch.channels_last)  # see ChunkPolicy.for_inference
        return self.proj(self.net(x))


def mlp(in_dim: int, hidden: int, out_dim: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Linear(in_dim, hidden), nn.SiLU(), nn.Linear(hidden, hidden), nn.SiLU(),
        nn.Linear(hidden, out_dim),
    )  # fmt: skip


class FlowEncoder(nn.Module):
    """`flow (B, H, N, 2)` normalized + `point_is_ee (B, N)` -> `(B, d)`: the query grid, each
    step's displacement from it (×4: EE displacements are ~0.1-0.5 units) and the EE labels,
    flattened into an MLP (the grid's order is fixed, so position in the vector is the point)."""

    DISPLACEMENT_GAIN = 4.0

    def __init__(self, horizon: int, num_points: int, hidden: int, out_dim: int):
        super().__init__()
        self.net = mlp(horizon * num_points * 2 + num_points, hidden, out_dim)

    def forward(self, flow: torch.Tensor, point_is_ee: torch.Tensor) -> torch.Tensor:
        query = flow[:, :1]  # (B, 1, N, 2)
        moved = self.DISPLACEMENT_GAIN * (flow[:, 1:] - query)  # (B, H-1, N, 2)
        x = torch.cat([query.flatten(1), moved.flatten(1), point_is_ee.float()], dim=1)
        return self.net(x)


class PointFlowEncoder(nn.Module):
    """`flow (B, H, N, 2)` normalized + `point_is_ee (B, N)` -> `(B, d)`, as a set of tracks:
    each point's track (its query, its displacements ×4 and its EE label) through one shared
    MLP, pooled as the mean over the EE points (the hand's track: where the hand goes), and the
    mean and max over all points (what else moves: a carried object, a drawer's front); beside
    them the mean EE track itself, (H, 2) coordinates, so that where the hand goes reaches the
    output MLP directly.

    Why: the flat encoder must find the hand among 100 grid points whose indices change from
    episode to episode (the EE labels differ), from a few hundred demos. Here each point is
    seen by the same weights, and the hand's points are pooled by their labels. With no EE point
    (the hand out of head_fixed's view at reset) the EE pools are 0."""

    DISPLACEMENT_GAIN = 4.0

    def __init__(self, horizon: int, hidden: int, out_dim: int, point_dim: int = 128):
        super().__init__()
        self.point = mlp(2 + 2 * (horizon - 1) + 1, point_dim, point_dim)
        self.net = mlp(3 * point_dim + 2 * horizon + 1, hidden, out_dim)

    def forward(self, flow: torch.Tensor, point_is_ee: torch.Tensor) -> torch.Tensor:
        query = flow[:, :1]  # (B, 1, N, 2)
        moved = self.DISPLACEMENT_GAIN * (flow[:, 1:] - query)  # (B, H-1, N, 2)
        ee = point_is_ee.float().unsqueeze(-1)  # (B, N, 1)
        tracks = torch.cat(
            [query[:, 0], moved.permute(0, 2, 1, 3).flatten(2), ee], dim=-1
        )  # (B, N, 2 + 2 (H-1) + 1)
        feats = self.point(tracks)  # (B, N, P)
        count = ee.sum(1)  # (B, 1)
        ee_mean = (feats * ee).sum(1) / count.clamp(min=1.0)
        ee_track = (flow * ee.unsqueeze(1)).sum(2) / count.clamp(min=1.0).unsqueeze(1)  # (B, H, 2)
        x = torch.cat(
            [ee_mean, feats.mean(1), feats.amax(1), ee_track.flatten(1), (count > 0).float()],
            dim=1,
        )
        return self.net(x)


class WordEncoder(nn.Module):
    """`words (B, MAX_WORDS)` ids -> `(B, d)`: mean of learned word embeddings, then an MLP."""

    def __init__(self, vocabulary_size: int, dim: int, out_dim: int):
        super().__init__()
        self.embed = nn.Embedding(vocabulary_size + 2, dim, padding_idx=PAD)
        self.net = mlp(dim, dim, out_dim)

    def forward(self, words: torch.Tensor) -> torch.Tensor:
        present = (words != PAD).float().unsqueeze(-1)  # (B, L, 1)
        pooled = (self.embed(words) * present).sum(1) / present.sum(1).clamp(min=1.0)
        return self.net(pooled)


class ChunkPolicy(nn.Module):
    """Flow-matching DiT policy over a chunk of `cfg.chunk` actions."""

    def __init__(self, cfg: PolicyConfig):
        super().__init__()
        self.cfg = cfg
        m = cfg.model
        self.cameras = tuple(m.cameras)
        self.image_encoders = nn.ModuleDict(
            {
                c: ImageEncoder(
                    m.hidden, m.gn_group_size, m.resnet_weights, m.image_pool, m.keypoints
                )
                for c in self.cameras
            }
        )
        self.state_encoder = mlp(cfg.state_dim, m.hidden, m.hidden)
        if cfg.cond == "flow":
            if m.flow_encoder == "points":
                self.cond_encoder = PointFlowEncoder(cfg.horizon, m.flow_hidden, m.hidden)
            else:
                self.cond_encoder = FlowEncoder(
                    cfg.horizon, cfg.num_points, m.flow_hidden, m.hidden
                )
        elif cfg.cond == "goal":
            self.cond_encoder = ImageEncoder(
                m.hidden, m.gn_group_size, m.resnet_weights, m.image_pool, m.keypoints
            )
        else:
            self.cond_encoder = WordEncoder(len(cfg.vocabulary), m.lang_dim, m.hidden)
        self.time_embed = TimestepEmbedder(m.hidden)
        self.trunk = DiT(ACTION_DIM, ACTION_DIM, m.hidden, m.depth, m.heads, m.mlp_ratio, cfg.chunk)
        self.action_norm = Normalizer(ACTION_DIM)
        self.state_norm = Normalizer(cfg.state_dim)
        self.register_buffer("positions", torch.arange(cfg.chunk), persistent=False)

    def for_inference(self) -> ChunkPolicy:
        """Eval mode, with the ResNets' convolution weights in channels-last order: at batch 1
        on the CPU, PyTorch runs a small NCHW 3x3 convolution through its im2col kernel and a
        channels-last one through oneDNN, which encodes the two 64 px cameras in ~19 ms
        instead of ~22-27 (2 threads; `faf-sim bench-policy`, results/closed_loop/README.md).
        The features agree to ~1e-6, not bit for bit: episodes evaluated before this replay at
        their own commits. Training keeps NCHW (its batches already take oneDNN's path)."""
        self.eval()
        return self.to(memory_format=torch.channels_last)

    def set_statistics(self, actions: torch.Tensor, states: torch.Tensor) -> None:
        """Fit the normalizers on the training set's actions `(M, ACTION_DIM)` and states."""
        with torch.no_grad():
            self.action_norm.set(*action_statistics(actions))
            self.state_norm.set(*state_statistics(states))

    def condition(self, batch: dict) -> torch.Tensor:
        """`(B, d)`: emb(condition) of the flow, goal image or words in `batch`. It is the same
        at every call of an episode, so the closed loop computes it once and passes it as
        `batch["condition"]` (DP-Goal's goal image is a third ResNet-18 pass otherwise)."""
        if self.cfg.cond == "flow":
            return self.cond_encoder(batch["flow"], batch["point_is_ee"])
        if self.cfg.cond == "goal":
            return self.cond_encoder(batch["goal"])
        return self.cond_encoder(batch["words"])

    def context(self, batch: dict) -> torch.Tensor:
        """`(B, d)`: Σ emb(O_t) + emb(s_t) + emb(condition), computed once per call; the last
        is `batch["condition"]` where the batch has it, else `condition(batch)`."""
        c = self.state_encoder(self.state_norm(batch["state"]))
        for camera in self.cameras:
            c = c + self.image_encoders[camera](batch[camera])
        cond = batch["condition"] if "condition" in batch else self.condition(batch)
        return c + cond

    def velocity(self, a_r: torch.Tensor, r: torch.Tensor, context: torch.Tensor) -> torch.Tensor:
        """u(a^r, r | O, c) `(B, C, ACTION_DIM)` for normalized `a_r` and times `r (B,)`."""
        cond = context + self.time_embed(r * TIME_SCALE)
        return self.trunk(a_r, cond, positions=self.positions)

    def forward(self, batch: dict) -> torch.Tensor:
        return self.loss(batch)

    def loss(self, batch: dict) -> torch.Tensor:
        """Eq. 7: ‖u(a^r, r) − (a − ε)‖² with a^r = r a + (1 − r) ε, r ~ U[0, 1]."""
        a = self.action_norm(batch["actions"])  # (B, C, A)
        eps = torch.randn_like(a)
        r = torch.rand(a.shape[0], device=a.device)
        a_r = r.view(-1, 1, 1) * a + (1 - r.view(-1, 1, 1)) * eps
        pred = self.velocity(a_r, r, self.context(batch))
        return ((pred - (a - eps)) ** 2).mean()

    @torch.inference_mode()
    def predict(
        self,
        batch: dict,
        steps: int | None = None,
        generator: torch.Generator | None = None,
        noise_scale: float | None = None,
        gripper_draws: int | None = None,
    ) -> torch.Tensor:
        """A chunk `(B, C, ACTION_DIM)` in physical units: Euler steps of the velocity from
        noise (r = 0) to r = 1; `generator` seeds the noise, `noise_scale` (default: the
        config's) scales it (PolicyConfig.noise_scale). With `gripper_draws` N > 1 (default:
        the config's) N chunks are drawn in one batch: the first gives the pose, the median of
        all N the gripper command at each index (PolicyConfig.gripper_draws)."""
        steps = steps or self.cfg.ode_steps
        scale = self.cfg.noise_scale if noise_scale is None else float(noise_scale)
        draws = self.cfg.gripper_draws if gripper_draws is None else int(gripper_draws)
        if draws < 1:
            raise ValueError(f"gripper_draws must be >= 1, got {draws}")
        context = self.context(batch)
        b = context.shape[0]
        if draws > 1:  # draw n of batch row i is row i * draws + n; draw 0 takes the first noise
            context = context.repeat_interleave(draws, dim=0)
        shape = (b * draws, self.cfg.chunk, ACTION_DIM)
        # drawn at every scale, so that the generator's stream is the same whatever the scale
        a = scale * torch.randn(shape, generator=generator, device=context.device)
        # the conditionings of all `steps` times are known now: their adaLN modulations are
        # computed in one product per block, not one per block and step (`velocity` per step
        # gives the same chunk to float rounding)
        r = torch.arange(steps, device=context.device, dtype=torch.float32) / steps
        cond = context[:, None] + self.time_embed(r * TIME_SCALE)[None]  # (B, steps, d)
        modulations = self.trunk.modulations(cond)
        for i in range(steps):
            step = [m[:, i : i + 1] for m in modulations]
            a = a + self.trunk(a, positions=self.positions, modulations=step) / steps
        chunks = self.action_norm.inverse(a)
        if draws == 1:
            return chunks
        chunks = chunks.view(b, draws, self.cfg.chunk, ACTION_DIM)
        chunk = chunks[:, 0].clone()
        # the lower middle for an even N: a tie between open and closed stays open
        chunk[..., GRIPPER] = chunks[..., GRIPPER].median(dim=1).values
        return chunk


__all__ = ["ChunkPolicy", "MAX_WORDS"]
