"""Inference speed of the policy at batch 1: ms per call (a chunk: the observation encoded
once, then `ode_steps` trunk calls), beside Flow as Flow's ms per flow in the same process as
the baseline (the machines are shared and noisy: compare within one run)."""

from __future__ import annotations

import statistics
import time
from dataclasses import replace

import torch

from .actions import ACTION_DIM
from .config import preset
from .model import ChunkPolicy


def random_batch(model: ChunkPolicy, generator: torch.Generator) -> dict:
    """A batch-1 input of the policy's format (random images, state and flow)."""
    cfg = model.cfg
    size = cfg.model.image_size
    batch = {c: torch.rand(1, 3, size, size, generator=generator) for c in cfg.model.cameras}
    batch["state"] = torch.randn(1, cfg.state_dim, generator=generator)
    batch["flow"] = torch.rand(1, cfg.horizon, cfg.num_points, 2, generator=generator) * 2 - 1
    batch["point_is_ee"] = torch.rand(1, cfg.num_points, generator=generator) < 0.1
    return batch


def _median_ms(fn, repeats: int, warmup: int) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(1000.0 * (time.perf_counter() - start))
    return statistics.median(times)


@torch.inference_mode()
def benchmark(preset_name: str = "cpu", repeats: int = 20, warmup: int = 3, ode_steps=None):
    """`{"policy_ms", "observation_ms", "trunk_call_ms", "ode_steps", "faf_flow_ms"}`: medians
    at batch 1 on the CPU, untrained weights (the speed does not depend on them)."""
    from ..flow.config import preset as flow_preset
    from ..flow.evaluate import random_batch as flow_batch
    from ..flow.models import build_model

    cfg = replace(preset(preset_name, "flow"), tasks=("ReachTarget",), data_image_size=128)
    if ode_steps:
        cfg = replace(cfg, ode_steps=int(ode_steps))
    model = ChunkPolicy(cfg).for_inference()  # as agents/policy/actor.load_policy has it
    generator = torch.Generator().manual_seed(0)
    batch = random_batch(model, generator)
    context = model.context(batch)
    chunk = torch.randn(1, cfg.chunk, ACTION_DIM, generator=generator)
    step = model.trunk.modulations(context[:, None])  # one ODE step's, as predict has them
    flow_cfg = flow_preset(preset_name)
    flow_model = build_model(flow_cfg).eval()
    flow_input = flow_batch(flow_cfg)
    return {
        "policy_ms": _median_ms(lambda: model.predict(batch), repeats, warmup),
        "observation_ms": _median_ms(lambda: model.context(batch), repeats, warmup),
        "trunk_call_ms": _median_ms(
            lambda: model.trunk(chunk, positions=model.positions, modulations=step),
            repeats,
            warmup,
        ),
        "ode_steps": cfg.ode_steps,
        "cameras": list(cfg.model.cameras),
        "image_px": cfg.model.image_size,
        "faf_flow_ms": _median_ms(lambda: flow_model.generate(flow_input), repeats, warmup),
        "threads": torch.get_num_threads(),
    }
