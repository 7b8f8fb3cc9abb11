"""DiT trunk with adaLN-Zero (Peebles & Xie 2023), per-token conditioning and a KV cache.

The conditioning vector may differ per token, `(B, L, d)`: Flow as Flow modulates the token of
step j with c_j = emb(I) + emb(G) + emb(j), so that a token's keys and values never depend on
later steps and a KV cache reproduces the uncached computation exactly.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn


def sinusoidal_embedding(t: torch.Tensor, dim: int, max_period: float = 10_000.0) -> torch.Tensor:
    """Sinusoidal embedding of (possibly fractional) times `t (...)` -> `(..., dim)`."""
    half = dim // 2
    freqs = torch.exp(
        -math.log(max_period) * torch.arange(half, dtype=torch.float32, device=t.device) / half
    )
    args = t.float()[..., None] * freqs  # (..., half)
    emb = torch.cat([torch.cos(args), torch.sin(args)], dim=-1)
    if dim % 2:
        emb = F.pad(emb, (0, 1))
    return emb


class TimestepEmbedder(nn.Module):
    """Sinusoidal embedding followed by an MLP, as in DiT."""

    def __init__(self, hidden: int, freq_dim: int = 256):
        super().__init__()
        self.freq_dim = freq_dim
        self.mlp = nn.Sequential(nn.Linear(freq_dim, hidden), nn.SiLU(), nn.Linear(hidden, hidden))

    def forward(self, t: torch.Tensor) -> torch.Tensor:  # (...) -> (..., d)
        return self.mlp(sinusoidal_embedding(t, self.freq_dim))


def modulate(x: torch.Tensor, shift: torch.Tensor, scale: torch.Tensor) -> torch.Tensor:
    return x * (1 + scale) + shift


class KVCache:
    """Keys and values of every block for the tokens seen so far: `(B, heads, L, d_head)`."""

    def __init__(self, depth: int):
        self.keys: list[torch.Tensor | None] = [None] * depth
        self.values: list[torch.Tensor | None] = [None] * depth

    @property
    def length(self) -> int:
        return 0 if self.keys[0] is None else self.keys[0].shape[2]

    def append(self, layer: int, k: torch.Tensor, v: torch.Tensor):
        if self.keys[layer] is not None:
            k = torch.cat([self.keys[layer], k], dim=2)
            v = torch.cat([self.values[layer], v], dim=2)
        self.keys[layer], self.values[layer] = k, v
        return k, v


class Attention(nn.Module):
    def __init__(self, hidden: int, heads: int):
        super().__init__()
        if hidden % heads:
            raise ValueError(f"hidden {hidden} is not divisible by heads {heads}")
        self.heads = heads
        self.qkv = nn.Linear(hidden, 3 * hidden)
        self.proj = nn.Linear(hidden, hidden)

    def forward(self, x, mask=None, cache: KVCache | None = None, layer: int = 0):
        """x (B, L, d); mask (L, L_total) bool, True = may attend; L_total = cached + L."""
        b, n, d = x.shape
        qkv = self.qkv(x).view(b, n, 3, self.heads, d // self.heads).permute(2, 0, 3, 1, 4)
        q, k, v = qkv[0], qkv[1], qkv[2]  # (B, heads, L, d_head)
        if cache is not None:
            k, v = cache.append(layer, k, v)
        out = F.scaled_dot_product_attention(q, k, v, attn_mask=mask)
        return self.proj(out.transpose(1, 2).reshape(b, n, d))


class DiTBlock(nn.Module):
    """Pre-norm transformer block whose norms are modulated by adaLN-Zero."""

    def __init__(self, hidden: int, heads: int, mlp_ratio: float):
        super().__init__()
        self.norm1 = nn.LayerNorm(hidden, elementwise_affine=False, eps=1e-6)
        self.attn = Attention(hidden, heads)
        self.norm2 = nn.LayerNorm(hidden, elementwise_affine=False, eps=1e-6)
        mlp_hidden = int(hidden * mlp_ratio)
        self.mlp = nn.Sequential(
            nn.Linear(hidden, mlp_hidden),
            nn.GELU(approximate="tanh"),
            nn.Linear(mlp_hidden, hidden),
        )
        self.adaLN_modulation = nn.Sequential(nn.SiLU(), nn.Linear(hidden, 6 * hidden))
        nn.init.zeros_(self.adaLN_modulation[-1].weight)
        nn.init.zeros_(self.adaLN_modulation[-1].bias)

    def modulation(self, c: torch.Tensor) -> torch.Tensor:
        """c (..., d) -> (..., 6 d): the block's shifts, scales and gates for conditioning c."""
        return self.adaLN_modulation(c)

    def forward(self, x, modulation, mask=None, cache=None, layer=0):
        """x (B, L, d); modulation (B, L|1, 6 d), `self.modulation(c)` of the conditioning."""
        shift1, scale1, gate1, shift2, scale2, gate2 = modulation.chunk(6, dim=-1)
        x = x + gate1 * self.attn(modulate(self.norm1(x), shift1, scale1), mask, cache, layer)
        return x + gate2 * self.mlp(modulate(self.norm2(x), shift2, scale2))


class FinalLayer(nn.Module):
    def __init__(self, hidden: int, out_dim: int):
        super().__init__()
        self.norm = nn.LayerNorm(hidden, elementwise_affine=False, eps=1e-6)
        self.linear = nn.Linear(hidden, out_dim)
        self.adaLN_modulation = nn.Sequential(nn.SiLU(), nn.Linear(hidden, 2 * hidden))
        for layer in (self.linear, self.adaLN_modulation[-1]):
            nn.init.zeros_(layer.weight)
            nn.init.zeros_(layer.bias)

    def modulation(self, c: torch.Tensor) -> torch.Tensor:
        """c (..., d) -> (..., 2 d): the shift and scale for conditioning c."""
        return self.adaLN_modulation(c)

    def forward(self, x, modulation):
        """x (B, L, d); modulation (B, L|1, 2 d), `self.modulation(c)` of the conditioning."""
        shift, scale = modulation.chunk(2, dim=-1)
        return self.linear(modulate(self.norm(x), shift, scale))


class DiT(nn.Module):
    """Tokens `(B, L, in_dim)` + conditioning `(B, L|1, d)` -> outputs `(B, L, out_dim)`.

    `max_positions`: size of the learned position table (None: no positional embedding, as in
    the Track2Act-style baseline, whose tokens are an unordered set of points).
    """

    # Under autocast, run the trunk in float32 on float32 copies of its inputs (TrainConfig's
    # precision "bf16-encoders" sets it: agents/common/train.py's in_precision). Trained under
    # bfloat16 autocast throughout, the policy's trunk broke late in long runs; with the trunk
    # alone in float32 a replay of the same state and batches did not
    # (results/closed_loop/long_bf16/). No effect without autocast.
    float32_under_autocast = False

    def __init__(self, in_dim, out_dim, hidden, depth, heads, mlp_ratio=4.0, max_positions=None):
        super().__init__()
        self.depth = depth
        self.in_proj = nn.Linear(in_dim, hidden)
        self.pos_embed = None
        if max_positions is not None:
            self.pos_embed = nn.Parameter(torch.zeros(max_positions, hidden))
            nn.init.normal_(self.pos_embed, std=0.02)
        self.blocks = nn.ModuleList(DiTBlock(hidden, heads, mlp_ratio) for _ in range(depth))
        self.final = FinalLayer(hidden, out_dim)
        for module in self.modules():
            if isinstance(module, nn.Linear) and module not in self._zero_init_layers():
                nn.init.xavier_uniform_(module.weight)
                nn.init.zeros_(module.bias)

    def _zero_init_layers(self):
        layers = [self.final.linear, self.final.adaLN_modulation[-1]]
        return layers + [block.adaLN_modulation[-1] for block in self.blocks]

    def new_cache(self) -> KVCache:
        return KVCache(self.depth)

    def modulations(self, cond: torch.Tensor) -> list[torch.Tensor]:
        """Every block's adaLN-Zero modulation (and the final layer's, last) for `cond (..., d)`.

        For a sampler that calls the trunk many times with conditionings it knows in advance
        (the policy's ODE: one context, a fixed grid of times), computing them all at once, as
        `(B, steps, ·)` rows, takes depth + 1 small matrix products per call off every step;
        step i then passes `[m[:, i : i + 1] for m in modulations]` to `forward`."""
        return [block.modulation(cond) for block in self.blocks] + [self.final.modulation(cond)]

    def forward(
        self,
        tokens,
        cond=None,
        positions=None,
        mask=None,
        cache: KVCache | None = None,
        modulations: list[torch.Tensor] | None = None,
    ):
        """tokens (B, L, in_dim); cond (B, L, d) or (B, d), or in its place `modulations`
        (`self.modulations(cond)` with cond (B, L|1, d)); positions (L,) long step indices;
        mask (L, L_total) bool (True = may attend) or None (full attention over L_total)."""
        if self.float32_under_autocast and torch.is_autocast_enabled(tokens.device.type):
            with torch.autocast(tokens.device.type, enabled=False):
                if modulations is not None:
                    modulations = [m.float() for m in modulations]
                cond = None if cond is None else cond.float()
                return self._forward(tokens.float(), cond, positions, mask, cache, modulations)
        return self._forward(tokens, cond, positions, mask, cache, modulations)

    def _forward(self, tokens, cond, positions, mask, cache, modulations):
        x = self.in_proj(tokens)  # (B, L, d)
        if self.pos_embed is not None:
            if positions is None:
                raise ValueError("this trunk has a position table: pass positions")
            x = x + self.pos_embed[positions]
        if modulations is None:
            if cond.dim() == 2:
                cond = cond[:, None]  # (B, 1, d)
            modulations = self.modulations(cond)
        for layer, block in enumerate(self.blocks):
            x = block(x, modulations[layer], mask, cache, layer)
        return self.final(x, modulations[-1])
