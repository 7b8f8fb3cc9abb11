"""Track2Act-style baseline: goal-conditioned DiT diffusion over the whole flow.

One token per point with H×2 channels (its trajectory), no positional embedding (the points
are a set), c = emb(t) + y(I, G). DDPM with a linear beta schedule over
`diffusion_train_steps` (1000) steps, epsilon prediction, sampled with
`diffusion_sample_steps` (250) evenly respaced steps (ancestral sampling with the posterior
variance of the respaced chain). The sample is the flow relative to its query, Ξ_h − Ξ_0.
Step 0 is the query grid: the model is fed the query points themselves in each token's step-0
channels at every timestep (clean, absolute coordinates), and those channels are left out of
the loss and of the sample, so the generated step 0 equals the query exactly. (Without
positional embeddings the step-0 channels are the only thing that tells a token which point
it is; with zero displacement there, every point would get the same trajectory.) With
`query_fourier_bands` F > 0 each token also carries sin/cos(2^f π q), f < F, of its query q:
a linear token embedding of the raw coordinates alone can only make smooth functions of the
point's position, and the moving region (the gripper) is a small blob of the grid.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

from .base import FlowModel
from .config import FlowGenConfig


def linear_alphas_cumprod(steps: int, beta_start: float, beta_end: float) -> np.ndarray:
    """ᾱ_t for t = 0..steps−1 of the DDPM linear schedule, float64 `(steps,)`."""
    return np.cumprod(1.0 - np.linspace(beta_start, beta_end, steps, dtype=np.float64))


def respaced_timesteps(train_steps: int, sample_steps: int) -> np.ndarray:
    """`sample_steps` training timesteps evenly spaced over 0..train_steps−1, ascending."""
    if not 1 <= sample_steps <= train_steps:
        raise ValueError(f"sample_steps {sample_steps} must be in 1..{train_steps}")
    return np.unique(np.round(np.linspace(0, train_steps - 1, sample_steps)).astype(np.int64))


def fourier_features(q: torch.Tensor, bands: int) -> torch.Tensor:
    """`q (..., 2)` -> `(..., 4·bands)`: sin and cos of 2^f π q for f = 0..bands−1."""
    freqs = torch.pi * 2.0 ** torch.arange(bands, dtype=q.dtype, device=q.device)  # (F,)
    args = (q[..., None] * freqs).flatten(-2)  # (..., 2F)
    return torch.cat([torch.sin(args), torch.cos(args)], dim=-1)


class Track2ActDiffusion(FlowModel):
    def __init__(self, cfg: FlowGenConfig):
        channels = 2 * cfg.flow.horizon
        in_dim = channels + 4 * cfg.flow.query_fourier_bands
        super().__init__(cfg, in_dim=in_dim, out_dim=channels, max_positions=None)
        flow = cfg.flow
        abar = linear_alphas_cumprod(flow.diffusion_train_steps, flow.beta_start, flow.beta_end)
        self.register_buffer("alphas_cumprod", torch.tensor(abar, dtype=torch.float32))

    @staticmethod
    def to_tokens(flow: torch.Tensor) -> torch.Tensor:
        """(B, H, N, 2) -> (B, N, 2H): one token per point, its whole trajectory."""
        b, h, n, _ = flow.shape
        return flow.permute(0, 2, 1, 3).reshape(b, n, 2 * h)

    def from_tokens(self, tokens: torch.Tensor) -> torch.Tensor:
        b, n, _ = tokens.shape
        return tokens.reshape(b, n, self.horizon, 2).permute(0, 2, 1, 3)

    def eps(self, ctx, x_t, t, query):
        """x_t (B, H, N, 2) displacements (step 0 ignored); t (B,) timesteps; query (B, N, 2)
        -> ε̂ (B, H, N, 2). Each token's step-0 channels carry its query point."""
        cond = ctx + self.time_embed(t.float())  # (B, d)
        x_in = torch.cat([query[:, None], x_t[:, 1:]], dim=1)
        tokens = self.to_tokens(x_in)  # (B, N, 2H)
        bands = self.cfg.flow.query_fourier_bands
        if bands:
            tokens = torch.cat([tokens, fourier_features(query, bands)], dim=-1)
        return self.from_tokens(self.trunk(tokens, cond))

    def loss(self, batch: dict) -> torch.Tensor:
        scale = self.cfg.flow.diffusion_scale  # displacements -> about unit size
        x0 = scale * (batch["tracks"] - batch["query"][:, None])  # (B, H, N, 2)
        b = x0.shape[0]
        t = torch.randint(0, self.cfg.flow.diffusion_train_steps, (b,), device=x0.device)
        abar = self.alphas_cumprod[t].view(b, 1, 1, 1)
        noise = torch.randn_like(x0)
        x_t = abar.sqrt() * x0 + (1 - abar).sqrt() * noise
        x_t[:, 0] = 0.0
        pred = self.eps(self.context(batch), x_t, t, batch["query"])
        return F.mse_loss(pred[:, 1:], noise[:, 1:])

    @torch.no_grad()
    def generate(self, batch: dict, steps: int | None = None, generator=None, ctx=None):
        """Ancestral sampling over `steps` respaced timesteps; step 0 equals the query exactly."""
        flow_cfg = self.cfg.flow
        steps = steps or flow_cfg.diffusion_sample_steps
        query = batch["query"]  # (B, N, 2)
        b, n, _ = query.shape
        device = query.device
        ctx = self.context(batch) if ctx is None else ctx
        timesteps = respaced_timesteps(flow_cfg.diffusion_train_steps, steps)
        abar_all = self.alphas_cumprod.double().cpu().numpy()
        abar = abar_all[timesteps]  # (S,)
        abar_prev = np.concatenate([[1.0], abar[:-1]])
        x = torch.randn(b, self.horizon, n, 2, generator=generator, device=device)
        x[:, 0] = 0.0
        for i in reversed(range(len(timesteps))):
            t = torch.full((b,), int(timesteps[i]), device=device, dtype=torch.long)
            eps = self.eps(ctx, x, t, query)
            a_t, a_prev = float(abar[i]), float(abar_prev[i])
            beta = 1.0 - a_t / a_prev
            x0_hat = ((x - (1 - a_t) ** 0.5 * eps) / a_t**0.5).clamp(
                -flow_cfg.clip_x0, flow_cfg.clip_x0
            )
            mean = (beta * a_prev**0.5 / (1 - a_t)) * x0_hat + (
                (1 - a_prev) * (1 - beta) ** 0.5 / (1 - a_t)
            ) * x
            if i > 0:
                var = beta * (1 - a_prev) / (1 - a_t)
                noise = torch.randn(x.shape, generator=generator, device=device)
                x = mean + var**0.5 * noise
            else:
                x = mean
            x[:, 0] = 0.0
        return x / flow_cfg.diffusion_scale + query[:, None]

    def model_calls(self) -> int:
        return self.cfg.flow.diffusion_sample_steps
