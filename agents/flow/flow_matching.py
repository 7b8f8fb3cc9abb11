"""Flow-matching baseline (paper Table 2): the whole flow is one sample of standard OT flow
matching from Gaussian noise, integrated with `fm_steps` Euler steps.

Same encoders and trunk as Flow as Flow; tokens are the H steps (2N coordinates each, step
position embedding), attention is bidirectional, c = emb(I) + emb(G) + emb(t) with the ODE
time t ∈ [0, 1]. The sample is the flow relative to its query, Ξ_h − Ξ_0 (displacements; the
static background is then exactly 0). Step 0 is known: its token carries the query points
(clean, absolute coordinates, as Flow as Flow's first token) at every t, it is left out of the
loss and of the sample, so generated flows start exactly at the query.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from .base import FlowModel
from .config import FlowGenConfig

TIME_SCALE = 1000.0  # t ∈ [0, 1] is embedded as t·1000, the range the sinusoid expects


class FlowMatching(FlowModel):
    def __init__(self, cfg: FlowGenConfig):
        n2 = 2 * cfg.flow.num_points
        super().__init__(cfg, in_dim=n2, out_dim=n2, max_positions=cfg.flow.horizon)

    def velocity(self, ctx, x_t, t, query):
        """x_t (B, H, N, 2) displacements (step 0 ignored); t (B,); query (B, N, 2)
        -> velocity (B, H, N, 2). The step-0 token is the query."""
        b, h, n, _ = x_t.shape
        cond = ctx + self.time_embed(t * TIME_SCALE)  # (B, d)
        positions = torch.arange(h, device=x_t.device)
        x_in = torch.cat([query[:, None], x_t[:, 1:]], dim=1).reshape(b, h, 2 * n)
        return self.trunk(x_in, cond, positions).reshape(b, h, n, 2)

    def loss(self, batch: dict) -> torch.Tensor:
        x1 = batch["tracks"] - batch["query"][:, None]  # (B, H, N, 2) displacements
        noise = torch.randn_like(x1)
        t = torch.rand(x1.shape[0], device=x1.device)  # (B,)
        tt = t.view(-1, 1, 1, 1)
        x_t = (1 - tt) * noise + tt * x1
        x_t[:, 0] = 0.0
        pred = self.velocity(self.context(batch), x_t, t, batch["query"])
        return F.mse_loss(pred[:, 1:], (x1 - noise)[:, 1:])

    @torch.no_grad()
    def generate(self, batch: dict, steps: int | None = None, generator=None, ctx=None):
        """Euler integration of the ODE from t = 0 (noise) to t = 1 in `steps` model calls."""
        steps = steps or self.cfg.flow.fm_steps
        query = batch["query"]  # (B, N, 2)
        b, n, _ = query.shape
        ctx = self.context(batch) if ctx is None else ctx
        x = torch.randn(
            b, self.horizon, n, 2, generator=generator, device=query.device, dtype=query.dtype
        )
        x[:, 0] = 0.0
        for i in range(steps):
            t = torch.full((b,), i / steps, device=query.device)
            x = x + self.velocity(ctx, x, t, query) / steps
            x[:, 0] = 0.0
        return x + query[:, None]

    def model_calls(self) -> int:
        return self.cfg.flow.fm_steps
