"""Flow as Flow (paper §4): the robot flow as a probability flow, generated step by step.

Time is counted in flow steps: step h has the ground-truth points Ξ_h `(N, 2)` and the
velocity Ξ̇_h = Ξ_{h+1} − Ξ_h [normalized units / step], so that Euler integration with a unit
step, X_{h+1} = X_h + v, reproduces Ξ exactly (Eq. 6 on the step grid). Training target (Eq. 4):

    v(Ξ_h, X, h) = Ξ̇_h − k (X − Ξ_h),   X ~ N(Ξ_h, σ0² e^{−2kh} I),

for h = 0..H−2, learned with the CFM loss (Eq. 5) given the teacher-forced history Ξ_{0:h−1}.
(With k = 1 and a unit step, X + v = Ξ_{h+1}: the feedback removes the whole tracking error.)

Generation starts at the query grid X_0 and makes H − 1 trunk calls, one per new step; with
the KV cache each call feeds one new token (the step's 2N coordinates), not the whole prefix.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from .base import FlowModel
from .config import FlowGenConfig


def stabilized_target(xi: torch.Tensor, k: float, sigma0: float, noise: torch.Tensor | None = None):
    """Eq. 4 for every step h = 0..H−2 of `xi (B, H, N, 2)`.

    Returns `X (B, H−1, N, 2)`, sampled around Ξ_h with std σ0 e^{−kh}, and the target
    velocity `v (B, H−1, N, 2)`. `noise` (standard normal, same shape as X) fixes the sample.
    """
    xi_h = xi[:, :-1]  # (B, H-1, N, 2)
    xi_dot = xi[:, 1:] - xi[:, :-1]  # (B, H-1, N, 2) [per step]
    h = torch.arange(xi_h.shape[1], dtype=xi.dtype, device=xi.device)
    std = (sigma0 * torch.exp(-k * h)).view(1, -1, 1, 1)  # (1, H-1, 1, 1)
    if noise is None:
        noise = torch.randn_like(xi_h)
    x = xi_h + std * noise
    return x, xi_dot - k * (x - xi_h)


def teacher_forcing_mask(steps: int, device=None) -> torch.Tensor:
    """Attention mask `(2·steps − 1, 2·steps − 1)` for one-pass teacher-forced training.

    The sequence is clean tokens Ξ_0..Ξ_{steps−2} followed by noisy tokens X_0..X_{steps−1}.
    A clean token of step j sees clean tokens ≤ j; the noisy token of step h sees clean tokens
    < h and itself: each noisy token's output equals a causal run on [Ξ_0..Ξ_{h−1}, X_h].
    """
    clean = steps - 1
    total = clean + steps
    step = torch.cat([torch.arange(clean), torch.arange(steps)]).to(device)
    is_noisy = torch.arange(total, device=device) >= clean
    q_step, k_step = step[:, None], step[None, :]
    clean_keys = ~is_noisy[None, :]
    sees_clean = clean_keys & torch.where(is_noisy[:, None], k_step < q_step, k_step <= q_step)
    sees_self = torch.eye(total, dtype=torch.bool, device=device)
    return sees_clean | (sees_self & is_noisy[:, None])


class FlowAsFlow(FlowModel):
    """v_θ(X_h, h | I, G, X_{<h}): causal DiT over per-step tokens of 2N coordinates."""

    def __init__(self, cfg: FlowGenConfig):
        n2 = 2 * cfg.flow.num_points
        super().__init__(cfg, in_dim=n2, out_dim=n2, max_positions=cfg.flow.horizon)

    def step_condition(self, ctx: torch.Tensor, steps: torch.Tensor) -> torch.Tensor:
        """c_j = emb(I) + emb(G) + emb(j) per token: ctx (B, d), steps (L,) -> (B, L, d)."""
        return ctx[:, None] + self.time_embed(steps.float())[None]

    def teacher_forced_velocities(self, ctx, xi, x):
        """Predicted velocities `(B, H−1, N, 2)` at the noisy points `x (B, H−1, N, 2)` with the
        clean history of `xi (B, H, N, 2)`, all steps in one trunk pass."""
        b, steps, n, _ = x.shape
        clean = xi[:, : steps - 1].reshape(b, steps - 1, 2 * n)
        tokens = torch.cat([clean, x.reshape(b, steps, 2 * n)], dim=1)  # (B, 2·steps−1, 2N)
        positions = torch.cat([torch.arange(steps - 1), torch.arange(steps)]).to(x.device)
        mask = teacher_forcing_mask(steps, x.device)
        out = self.trunk(tokens, self.step_condition(ctx, positions), positions, mask)
        return out[:, steps - 1 :].reshape(b, steps, n, 2)

    def loss(self, batch: dict) -> torch.Tensor:
        xi = batch["tracks"]  # (B, H, N, 2)
        x, target = stabilized_target(xi, self.cfg.flow.k, self.cfg.flow.sigma0)
        pred = self.teacher_forced_velocities(self.context(batch), xi, x)
        return F.mse_loss(pred, target)

    @torch.no_grad()
    def generate(self, batch: dict, use_cache: bool = True, ctx=None, generator=None, offsets=None):
        """Eq. 6 from X_0 = query: `(B, H, N, 2)`. `use_cache=False` re-runs the prefix.

        `offsets (B, H, N, 2)`, if given, are added to each step X_h (h ≥ 1) as soon as it is
        generated, so that every later step sees the displaced history: a kick, for measuring
        how much of a disturbance the learned feedback removes (agents/drift.py).
        Deterministic: `generator` is accepted for a common interface and unused."""
        x = batch["query"]  # (B, N, 2)
        b, n, _ = x.shape
        ctx = self.context(batch) if ctx is None else ctx  # (B, d), once per flow
        steps = torch.arange(self.horizon, device=x.device)
        cache = self.trunk.new_cache() if use_cache else None
        flow = [x]
        for h in range(self.horizon - 1):
            if use_cache:
                tokens, pos = flow[-1].reshape(b, 1, 2 * n), steps[h : h + 1]
                mask = None  # the new token sees every cached step and itself
            else:
                tokens, pos = torch.stack(flow, 1).reshape(b, h + 1, 2 * n), steps[: h + 1]
                mask = torch.ones(h + 1, h + 1, dtype=torch.bool, device=x.device).tril()
            out = self.trunk(tokens, self.step_condition(ctx, pos), pos, mask, cache)
            velocity = out[:, -1].reshape(b, n, 2)  # (B, N, 2) [per step]
            step = flow[-1] + velocity
            flow.append(step if offsets is None else step + offsets[:, h + 1])
        return torch.stack(flow, dim=1)

    def model_calls(self) -> int:
        return self.horizon - 1
