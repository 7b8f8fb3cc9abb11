"""Flow-generation models: Eq. 4, teacher forcing, KV cache, call counts, encoders."""

from __future__ import annotations

import functools
import math
from dataclasses import replace

import numpy as np
import pytest
import torch
import torchvision

from faf_sim.agents.common.dit import KVCache
from faf_sim.agents.common.encoders import load_resnet_state_dict, resnet18_gn
from faf_sim.agents.flow.config import FlowConfig, from_dict, method_name, preset, with_method
from faf_sim.agents.flow.faf import stabilized_target, teacher_forcing_mask
from faf_sim.agents.flow.models import build_model

torch.set_num_threads(1)
H, N, S = 8, 100, 32


@functools.cache
def _model(method: str):
    """One randomized tiny model per method for the whole module (building one is slow)."""
    torch.manual_seed(0)
    model = build_model(with_method(preset("tiny"), method))
    # adaLN-Zero starts at exactly zero output; random weights make the checks meaningful
    with torch.no_grad():
        for p in model.trunk.parameters():
            p.add_(0.05 * torch.randn_like(p))
    return model.eval()


def _batch(b: int = 2, seed: int = 0) -> dict:
    g = torch.Generator().manual_seed(seed)
    tracks = (torch.rand(b, H, N, 2, generator=g) * 2 - 1) * 0.9
    return {
        "image": torch.rand(b, 4, S, S, generator=g),
        "goal": torch.rand(b, 3, S, S, generator=g),
        "tracks": tracks,
        "query": tracks[:, 0].clone(),
    }


class _CountCalls:
    """Counts forward calls of a module inside a `with` block."""

    def __init__(self, module: torch.nn.Module):
        self.module, self.calls = module, 0

    def __enter__(self):
        self.hook = self.module.register_forward_hook(
            lambda *_: setattr(self, "calls", self.calls + 1)
        )
        return self

    def __exit__(self, *exc):
        self.hook.remove()


def test_target_velocity_matches_eq4():
    xi = torch.randn(3, H, 5, 2, dtype=torch.float64)
    noise = torch.randn(3, H - 1, 5, 2, dtype=torch.float64)
    k, sigma0 = 0.7, 0.05
    x, v = stabilized_target(xi, k, sigma0, noise)
    for h in range(H - 1):
        x_ref = xi[:, h] + sigma0 * math.exp(-k * h) * noise[:, h]
        v_ref = (xi[:, h + 1] - xi[:, h]) - k * (x_ref - xi[:, h])
        torch.testing.assert_close(x[:, h], x_ref, rtol=0, atol=1e-12)
        torch.testing.assert_close(v[:, h], v_ref, rtol=0, atol=1e-12)


def test_target_noise_has_the_stated_std():
    xi = torch.zeros(20_000, H, 1, 2)
    x, _ = stabilized_target(xi, 1.0, 0.05)
    std = x.std(dim=(0, 2, 3))  # (H-1,)
    expected = 0.05 * torch.exp(-torch.arange(H - 1.0))
    torch.testing.assert_close(std, expected, rtol=0.05, atol=0)


def test_sigma0_zero_samples_the_ground_truth():
    xi = torch.randn(2, H, 4, 2)
    x, v = stabilized_target(xi, 1.0, 0.0)
    assert torch.equal(x, xi[:, :-1])
    assert torch.equal(v, xi[:, 1:] - xi[:, :-1])


def test_unit_step_with_k1_lands_on_next_point():
    xi = torch.randn(2, H, 4, 2)
    x, v = stabilized_target(xi, 1.0, 0.3)
    torch.testing.assert_close(x + v, xi[:, 1:])


def test_teacher_forcing_mask_structure():
    mask = teacher_forcing_mask(3)  # clean c0 c1, noisy n0 n1 n2
    expected = torch.tensor(
        [
            [1, 0, 0, 0, 0],
            [1, 1, 0, 0, 0],
            [0, 0, 1, 0, 0],
            [1, 0, 0, 1, 0],
            [1, 1, 0, 0, 1],
        ],
        dtype=torch.bool,
    )
    assert torch.equal(mask, expected)


def test_one_pass_teacher_forcing_equals_prefix_runs():
    model = _model("faf")
    batch = _batch()
    ctx = model.context(batch)
    xi = batch["tracks"]
    x, _ = stabilized_target(xi, 1.0, 0.05)
    packed = model.teacher_forced_velocities(ctx, xi, x)  # (B, H-1, N, 2)
    for h in range(H - 1):
        tokens = torch.cat([xi[:, :h], x[:, h : h + 1]], 1).reshape(2, h + 1, 2 * N)
        pos = torch.arange(h + 1)
        causal = torch.ones(h + 1, h + 1, dtype=torch.bool).tril()
        out = model.trunk(tokens, model.step_condition(ctx, pos), pos, causal)
        torch.testing.assert_close(packed[:, h], out[:, -1].reshape(2, N, 2), atol=1e-5, rtol=0)


def test_faf_calls_trunk_once_per_step_and_encoders_once():
    model = _model("faf")
    with _CountCalls(model.trunk) as trunk, _CountCalls(model.encoder) as encoder:
        flow = model.generate(_batch())
    assert trunk.calls == H - 1 == model.model_calls()
    assert encoder.calls == 1
    assert flow.shape == (2, H, N, 2)


def test_faf_kv_cache_feeds_one_token_per_step():
    model = _model("faf")
    lengths = []
    hook = model.trunk.register_forward_pre_hook(lambda _m, a: lengths.append(a[0].shape[1]))
    model.generate(_batch(), use_cache=True)
    hook.remove()
    assert lengths == [1] * (H - 1)


def test_faf_cached_equals_uncached():
    model = _model("faf")
    batch = _batch()
    cached = model.generate(batch, use_cache=True)
    uncached = model.generate(batch, use_cache=False)
    torch.testing.assert_close(cached, uncached, atol=1e-5, rtol=0)
    assert torch.equal(cached[:, 0], batch["query"])
    assert (cached[:, -1] - batch["query"]).abs().max() > 1e-3  # the flow does move


def test_kv_cache_accumulates_every_layer():
    cache = KVCache(depth=2)
    for _ in range(3):
        for layer in range(2):
            cache.append(layer, torch.zeros(1, 2, 1, 4), torch.zeros(1, 2, 1, 4))
    assert cache.length == 3
    assert cache.values[1].shape == (1, 2, 3, 4)


def test_diffusion_step0_is_exactly_the_query():
    model = _model("diffusion")
    batch = _batch()
    with _CountCalls(model.trunk) as trunk:
        flow = model.generate(batch, steps=10, generator=torch.Generator().manual_seed(0))
    assert trunk.calls == 10
    assert torch.equal(flow[:, 0], batch["query"])
    assert model.model_calls() == 250
    assert model.trunk.pos_embed is None  # a set of point tokens: no positional embedding


def test_diffusion_tokens_know_their_query_and_form_a_set():
    """Each point token carries its query: the same noisy trajectory at two query points gives
    two predictions; permuting the points permutes the predictions (no positional embedding)."""
    model = _model("diffusion")
    batch = _batch(b=1)
    ctx = model.context(batch)
    x_t = torch.randn(1, H, N, 2, generator=torch.Generator().manual_seed(1))
    x_t[:, :, 1] = x_t[:, :, 0]  # points 0 and 1: the same noisy trajectory
    t = torch.tensor([500])
    with torch.no_grad():
        eps = model.eps(ctx, x_t, t, batch["query"])
        perm = torch.randperm(N, generator=torch.Generator().manual_seed(2))
        eps_perm = model.eps(ctx, x_t[:, :, perm], t, batch["query"][:, perm])
    assert (eps[:, 1:, 0] - eps[:, 1:, 1]).abs().max() > 1e-4  # different queries
    torch.testing.assert_close(eps_perm, eps[:, :, perm], atol=1e-5, rtol=1e-5)


def test_fm_integrates_with_configured_steps():
    model = _model("fm")
    batch = _batch()
    with _CountCalls(model.trunk) as trunk:
        flow = model.generate(batch, steps=7, generator=torch.Generator().manual_seed(0))
    assert trunk.calls == 7
    assert torch.equal(flow[:, 0], batch["query"])
    assert model.model_calls() == 200


@pytest.mark.parametrize("method", ["faf", "fm", "diffusion"])
def test_losses_are_finite_and_have_gradients(method):
    model = _model(method)
    loss = model(_batch())
    loss.backward()
    assert torch.isfinite(loss) and loss > 0
    grads = [p.grad for p in model.encoder.parameters() if p.grad is not None]
    assert grads and any(g.abs().sum() > 0 for g in grads)
    model.zero_grad(set_to_none=True)


def test_resnet18_groupnorm_four_channels():
    net = resnet18_gn(4)
    assert net.conv1.in_channels == 4
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in net.modules())
    assert any(isinstance(m, torch.nn.GroupNorm) for m in net.modules())
    assert net(torch.rand(2, 4, 32, 32)).shape == (2, 512)


def test_load_local_resnet_state_dict(tmp_path):
    torch.manual_seed(1)
    reference = torchvision.models.resnet18(weights=None)  # BatchNorm, 3 channels
    path = tmp_path / "resnet18.pt"
    torch.save(reference.state_dict(), path)
    net = resnet18_gn(4)
    load_resnet_state_dict(net, path)
    torch.testing.assert_close(net.conv1.weight[:, :3], reference.conv1.weight)
    assert torch.equal(net.conv1.weight[:, 3], torch.zeros_like(net.conv1.weight[:, 3]))
    torch.testing.assert_close(net.layer2[0].bn1.weight, reference.layer2[0].bn1.weight)
    torch.save({"conv1.weight": reference.conv1.weight}, path)  # everything else missing
    with pytest.raises(ValueError, match="does not fit"):
        load_resnet_state_dict(net, path)


def test_config_round_trip_and_method_names():
    cfg = with_method(preset("cpu"), "faf", k=0.0)
    assert from_dict(cfg.to_dict()) == cfg
    assert method_name(cfg) == "faf_k0"
    assert method_name(with_method(cfg, "faf", k=1.0, sigma0=0.0)) == "faf_sigma0"
    assert method_name(with_method(cfg, "diffusion")) == "diffusion"
    with pytest.raises(ValueError, match="unknown method"):
        with_method(cfg, "gan")
    with pytest.raises(ValueError, match="unknown FlowConfig fields"):
        from_dict({"flow": {"horizn": 8}})


def test_paper_preset_has_about_480m_parameters():
    with torch.device("meta"):
        model = build_model(preset("paper"))
    params = sum(p.numel() for p in model.parameters())
    assert 440e6 < params < 520e6, params
    cfg = preset("paper")
    assert (cfg.train.batch_size, cfg.train.lr, cfg.train.warmup_steps) == (512, 1e-4, 9000)
    assert (cfg.train.steps, cfg.train.weight_decay, cfg.train.ema_decay) == (100_000, 0.01, 0.9999)
    assert (cfg.flow.horizon, cfg.flow.sigma0, cfg.flow.k) == (8, 0.05, 1.0)


def test_generation_is_independent_of_batch_composition():
    model = _model("faf")
    batch = _batch(b=3)
    full = model.generate(batch)
    single = model.generate({key: val[1:2] for key, val in batch.items()})
    np.testing.assert_allclose(full[1:2].numpy(), single.numpy(), atol=1e-4)  # kernels vary


def test_tiny_preset_is_small():
    cfg = replace(preset("tiny"))
    assert cfg.model.image_size == 16 and cfg.model.hidden >= 2 * N


def test_diffusion_with_query_fourier_bands_keeps_step0_and_the_set():
    torch.manual_seed(0)
    model = build_model(with_method(preset("tiny"), "diffusion", query_fourier_bands=6)).eval()
    assert model.trunk.in_proj.in_features == 2 * H + 24
    batch = _batch(b=1)
    flow = model.generate(batch, steps=3, generator=torch.Generator().manual_seed(0))
    assert torch.equal(flow[:, 0], batch["query"])


def test_fourier_features_of_the_query():
    from faf_sim.agents.flow.diffusion import fourier_features

    q = torch.tensor([[0.0, 0.5]])  # (1, 2)
    f = fourier_features(q, 3)  # sin of (u, v) x bands, then cos
    assert f.shape == (1, 12)
    sin, cos = f[0, :6].view(2, 3), f[0, 6:].view(2, 3)
    torch.testing.assert_close(sin[0], torch.zeros(3))  # u = 0
    torch.testing.assert_close(cos[0], torch.ones(3))
    # v = 0.5: sin(pi/2), sin(pi), sin(2 pi)
    torch.testing.assert_close(sin[1], torch.tensor([1.0, 0.0, 0.0]), atol=1e-6, rtol=0)
    assert FlowConfig().query_fourier_bands == 0  # runs saved without the field load as trained
