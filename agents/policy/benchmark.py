"""Speed of the policy. Inference at batch 1: ms per call (a chunk: the observation encoded
once, then `ode_steps` trunk calls), beside Flow as Flow's ms per flow in the same process as
the baseline. Training: s per optimizer step in each precision (float32, bfloat16 autocast,
and bfloat16 with the trunk in float32), alternating (the machines are shared and noisy:
compare within one run)."""

from __future__ import annotations

import statistics
import time
from dataclasses import replace

import torch

from ..common.device import cpu_has_avx512_bf16, peak_memory, synchronize
from ..common.train import forward_precision, in_precision
from ..common.train_config import PRECISIONS, check_precision
from .actions import ACTION_DIM
from .config import preset
from .dataset import MAX_WORDS
from .model import ChunkPolicy


def random_batch(model: ChunkPolicy, generator: torch.Generator) -> dict:
    """A batch-1 input of the policy's format (random images, state and flow)."""
    return random_inputs(model.cfg, generator)


def random_inputs(cfg, generator: torch.Generator, batch_size: int = 1) -> dict:
    """An input of the policy of `cfg` (random camera images, state and flow)."""
    b = batch_size
    size = cfg.model.image_size
    batch = {c: torch.rand(b, 3, size, size, generator=generator) for c in cfg.model.cameras}
    batch["state"] = torch.randn(b, cfg.state_dim, generator=generator)
    batch["flow"] = torch.rand(b, cfg.horizon, cfg.num_points, 2, generator=generator) * 2 - 1
    batch["point_is_ee"] = torch.rand(b, cfg.num_points, generator=generator) < 0.1
    return batch


def _median_ms(fn, repeats: int, warmup: int, device: torch.device) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        synchronize(device)
        start = time.perf_counter()
        fn()
        synchronize(device)
        times.append(1000.0 * (time.perf_counter() - start))
    return statistics.median(times)


def _to(batch: dict, device: torch.device) -> dict:
    return {k: v.to(device) for k, v in batch.items()}


@torch.inference_mode()
def benchmark(
    preset_name: str = "cpu", repeats: int = 20, warmup: int = 3, ode_steps=None, device="cpu"
):
    """`{"policy_ms", "observation_ms", "trunk_call_ms", "ode_steps", "faf_flow_ms"}`: medians
    at batch 1 on `device` (the CPU, or a GPU: `cuda`), untrained weights (the speed does not
    depend on them)."""
    from ..flow.config import preset as flow_preset
    from ..flow.evaluate import random_batch as flow_batch
    from ..flow.models import build_model

    cfg = replace(preset(preset_name, "flow"), tasks=("ReachTarget",), data_image_size=128)
    if ode_steps:
        cfg = replace(cfg, ode_steps=int(ode_steps))
    device = torch.device(device)
    # as agents/policy/actor.load_policy has it
    model = ChunkPolicy(cfg).for_inference().to(device)
    generator = torch.Generator().manual_seed(0)
    batch = _to(random_batch(model, generator), device)
    context = model.context(batch)
    chunk = torch.randn(1, cfg.chunk, ACTION_DIM, generator=generator).to(device)
    step = model.trunk.modulations(context[:, None])  # one ODE step's, as predict has them
    flow_cfg = flow_preset(preset_name)
    flow_model = build_model(flow_cfg).eval().to(device)
    flow_input = flow_batch(flow_cfg, device=device)
    return {
        "policy_ms": _median_ms(lambda: model.predict(batch), repeats, warmup, device),
        "observation_ms": _median_ms(lambda: model.context(batch), repeats, warmup, device),
        "trunk_call_ms": _median_ms(
            lambda: model.trunk(chunk, positions=model.positions, modulations=step),
            repeats,
            warmup,
            device,
        ),
        "ode_steps": cfg.ode_steps,
        "cameras": list(cfg.model.cameras),
        "image_px": cfg.model.image_size,
        "faf_flow_ms": _median_ms(lambda: flow_model.generate(flow_input), repeats, warmup, device),
        "device": str(device),
        "threads": torch.get_num_threads(),
    }


def training_batch(cfg, batch_size: int, generator: torch.Generator) -> dict:
    """A training batch of the policy of `cfg`: `random_inputs`' and the chunk of actions, and
    the goal image or instruction words of its conditioning."""
    batch = random_inputs(cfg, generator, batch_size)
    batch["actions"] = torch.randn(batch_size, cfg.chunk, ACTION_DIM, generator=generator)
    if cfg.cond == "goal":
        size = cfg.model.image_size
        batch["goal"] = torch.rand(batch_size, 3, size, size, generator=generator)
    if cfg.cond == "lang":
        batch["words"] = torch.randint(2, 4, (batch_size, MAX_WORDS), generator=generator)
    return batch


def train_step_benchmark(
    preset_name: str = "cpu",
    cond: str = "flow",
    repeats: int = 10,
    warmup: int = 2,
    image_size: int | None = None,
    batch_size: int | None = None,
    device: str = "cpu",
) -> dict:
    """Seconds per optimizer step (forward, backward, clipping, fused AdamW) of the preset's
    policy at its batch on `device` in each TrainConfig.precision (float32, bfloat16 autocast,
    and bfloat16 autocast with the DiT trunk in float32, as agents/common/train.py runs them),
    alternating step by step so that all see the same load: `{"fp32_step_s", "bf16_step_s",
    "bf16_encoders_step_s", "bf16_over_fp32", "bf16_encoders_over_fp32",
    "hours_for_preset_steps", ...}`, medians; on a GPU also the peak memory of all models."""
    cfg = preset(preset_name, cond)
    cfg = replace(cfg, tasks=("ReachTarget",), data_image_size=512, vocabulary=("a", "b"))
    if image_size:
        cfg = replace(cfg, model=replace(cfg.model, image_size=int(image_size)))
    batch_size = batch_size or cfg.train.batch_size
    device = torch.device(device)
    batch = _to(training_batch(cfg, batch_size, torch.Generator().manual_seed(0)), device)
    steps = {}
    for precision in PRECISIONS:
        check_precision(replace(cfg.train, precision=precision), cfg.model.image_size)
        torch.manual_seed(0)
        # as the training loop has it
        model = in_precision(ChunkPolicy(cfg).train().to(device), precision)
        optimizer = torch.optim.AdamW(model.parameters(), lr=1e-4, fused=True)

        def step(model=model, optimizer=optimizer, precision=precision):
            with forward_precision(device.type, precision):
                loss = model.loss(batch)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            optimizer.step()

        steps[precision] = step
    times = {precision: [] for precision in steps}
    for i in range(warmup + repeats):
        for precision, step in steps.items():
            synchronize(device)
            start = time.perf_counter()
            step()
            synchronize(device)
            if i >= warmup:
                times[precision].append(time.perf_counter() - start)
    median = {p.replace("-", "_"): statistics.median(times[p]) for p in PRECISIONS}
    return {
        **{f"{p}_step_s": s for p, s in median.items()},
        **{f"{p}_over_fp32": s / median["fp32"] for p, s in median.items() if p != "fp32"},
        # the preset's whole schedule at the fastest precision: what a full run would take here
        "preset_steps": cfg.train.steps,
        "hours_for_preset_steps": min(median.values()) * cfg.train.steps / 3600,
        "cond": cond,
        "batch": batch_size,
        "image_px": cfg.model.image_size,
        "repeats": repeats,
        "device": str(device),
        "threads": torch.get_num_threads(),
        "cpu_avx512_bf16": cpu_has_avx512_bf16(),
        **peak_memory(device),
    }
