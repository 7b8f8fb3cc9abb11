"""Evaluation of trained flow models: metrics on held-out demos, inference time, speed–quality.

Metrics come from `faf_sim.eval.flow_metrics` in pixels of a `metric_image_size` image
(256 px by default, the paper's resolution): data pixels are rescaled by metric_size / R.
Inference time = median wall time [ms] of one flow at batch 1 (encoders included) after
warm-up, every method timed in the same process.
"""

from __future__ import annotations

import csv
import statistics
import time
from pathlib import Path

import numpy as np
import torch

from faf_sim.eval.flow_metrics import evaluate_flows, static_flow
from faf_sim.eval.provenance import git_commit

from .checkpoint import LOSS_LOG_NAME, load_run
from .config import FlowGenConfig, method_name, with_method
from .flow_dataset import FlowDataset, FlowDemos, collate, load_demos, to_pixels
from .models import build_model

EVAL_SPLITS = ("in_domain", "zero_shot")
FM_CURVE_STEPS = (1, 2, 5, 10, 20, 50, 100, 200)
DIFFUSION_CURVE_STEPS = (10, 25, 50, 100, 250)


def batches(demos: FlowDemos, batch_size: int, device):
    dataset = FlowDataset(demos)
    for start in range(0, len(dataset), batch_size):
        items = [dataset[i] for i in range(start, min(start + batch_size, len(dataset)))]
        yield {key: val.to(device) for key, val in collate(items).items()}


@torch.no_grad()
def predict(model, demos: FlowDemos, batch_size=32, device="cpu", seed=0, **gen_kwargs):
    """Flows of every sample `(M, H, N, 2)` [px of each sample's data image]."""
    generator = torch.Generator(device).manual_seed(seed)
    outs = [
        model.generate(batch, generator=generator, **gen_kwargs).cpu()
        for batch in batches(demos, batch_size, device)
    ]
    pred = torch.cat(outs).double().numpy()
    return to_pixels(pred, demos.image_px[:, None, None, None].astype(np.float64))


def score(pred_px: np.ndarray, demos: FlowDemos, cfg: FlowGenConfig) -> dict:
    """`{region: {ade, fde, ltdr, samples}}` in pixels of the metric image size."""
    scale = cfg.data.metric_image_size / demos.image_px[:, None, None, None]
    return evaluate_flows(
        pred_px * scale,
        demos.tracks_px * scale,
        demos.point_is_ee,
        max_threshold_px=cfg.data.ltdr_max_px,
    )


@torch.no_grad()
def time_generation(model, batch: dict, device="cpu", repeats=20, warmup=3, **gen_kwargs):
    """Median ms of one flow for `batch` (batch 1) after `warmup` untimed calls."""
    times = []
    for i in range(warmup + repeats):
        if device != "cpu" and torch.cuda.is_available():
            torch.cuda.synchronize()
        t0 = time.perf_counter()
        model.generate(batch, **gen_kwargs)
        if device != "cpu" and torch.cuda.is_available():
            torch.cuda.synchronize()
        if i >= warmup:
            times.append(1000.0 * (time.perf_counter() - t0))
    return statistics.median(times)


@torch.no_grad()
def time_round_robin(models: dict, device="cpu", repeats=20, warmup=3) -> dict:
    """Median ms of one flow per model, `models = {name: (model, batch)}`: every model is
    warmed up, then each round times one call of every model in turn."""
    for model, batch in models.values():
        for _ in range(warmup):
            model.generate(batch)
    times = {name: [] for name in models}
    for _ in range(repeats):
        for name, (model, batch) in models.items():
            times[name].append(time_generation(model, batch, device, repeats=1, warmup=0))
    return {name: statistics.median(values) for name, values in times.items()}


class _DemoCache:
    """Splits loaded once per (horizon, image size, zero-shot tasks)."""

    def __init__(self, data_dir, max_demos=None):
        self.data_dir, self.max_demos, self._cache = data_dir, max_demos, {}

    def get(self, cfg: FlowGenConfig, split: str) -> FlowDemos:
        key = (cfg.flow.horizon, cfg.model.image_size, cfg.data.zero_shot_tasks, split)
        if key not in self._cache:
            self._cache[key] = load_demos(self.data_dir, split, *key[:3], max_demos=self.max_demos)
        return self._cache[key]


def evaluate_runs(
    run_dirs,
    data_dir,
    device="cpu",
    batch_size=32,
    timing_repeats=20,
    curve=True,
    max_demos=None,
    seed=0,
    log=print,
) -> dict:
    """The eval-flow JSON: `{"methods": {name: {"ms", split: {region: {ade, fde, ltdr}}}},
    "speed_quality": {...}, "meta": {...}}`; `static` is always included."""
    commit = git_commit(mark_dirty=True)  # read before the (long) evaluation, like `faf-sim eval`
    cache = _DemoCache(data_dir, max_demos)
    results: dict = {"methods": {}, "speed_quality": {}}
    cfg0 = None
    loaded = {}  # name -> (model, cfg, batch-1 input)
    for run in run_dirs:
        model, cfg = load_run(run, device)
        cfg0 = cfg0 or cfg
        name = method_name(cfg)
        if name in results["methods"]:
            name = f"{name}@{Path(run).name}"
        entry = {
            "run": str(run),
            "model_calls": model.model_calls(),
            "train": run_summary(run, cfg),
        }
        for split in EVAL_SPLITS:
            demos = cache.get(cfg, split)
            entry[split] = score(predict(model, demos, batch_size, device, seed), demos, cfg)
            log(f"{name} {split}: ADE(ee_exact) {entry[split]['ee_exact']['ade']:.2f} px")
        results["methods"][name] = entry
        loaded[name] = (model, cfg, next(batches(cache.get(cfg, "in_domain"), 1, device)))
    # Timed together, round-robin: a load spike or a one-time warm-up cost of the process
    # then falls on every method alike instead of on whichever was timed first.
    timings = time_round_robin(
        {name: (model, one) for name, (model, _, one) in loaded.items()}, device, timing_repeats
    )
    for name, ms in timings.items():
        results["methods"][name]["ms"] = ms
        log(f"{name}: {ms:.1f} ms per flow at batch 1")
    for name, (model, cfg, _) in loaded.items():
        if curve and cfg.flow.method in ("fm", "diffusion"):
            entry = results["methods"][name]
            steps = FM_CURVE_STEPS if cfg.flow.method == "fm" else DIFFUSION_CURVE_STEPS
            known = {model.model_calls(): (entry["in_domain"], entry["ms"])}
            results["speed_quality"][name] = _curve(
                model, cfg, cache, steps, device, batch_size, timing_repeats, seed, known
            )
    cfg0 = cfg0 or FlowGenConfig()
    static = {"ms": 0.0, "model_calls": 0}
    for split in EVAL_SPLITS:
        demos = cache.get(cfg0, split)
        query = demos.tracks_px[:, 0]
        static[split] = score(static_flow(query, cfg0.flow.horizon), demos, cfg0)
    results["methods"]["static"] = static
    results["meta"] = {
        "data": str(data_dir),
        "metric_image_px": cfg0.data.metric_image_size,
        "ltdr": f"fraction in [0, 1], thresholds 1..{cfg0.data.ltdr_max_px} px, dist < m",
        "table_region": "ee_exact",
        "device": str(device),
        "torch_threads": torch.get_num_threads(),
        "samples": {split: len(cache.get(cfg0, split)) for split in EVAL_SPLITS},
        "zero_shot_tasks": list(cfg0.data.zero_shot_tasks),
        "commit": commit,
    }
    return results


def run_summary(run_dir, cfg: FlowGenConfig) -> dict:
    """What a results table should say of a run: preset, steps, batch, last loss, train time."""
    out = {"preset": cfg.preset, "steps": cfg.train.steps, "batch_size": cfg.train.batch_size}
    log = Path(run_dir) / LOSS_LOG_NAME
    if log.exists():
        with log.open() as f:
            rows = list(csv.DictReader(f))
        if rows:
            out["trained_steps"] = int(rows[-1]["step"])
            out["last_loss"] = float(rows[-1]["loss"])
            out["train_s"] = float(rows[-1]["elapsed_s"])  # of the last (resumed) session
    return out


def _curve(model, cfg, cache, steps_list, device, batch_size, repeats, seed, known=None):
    """ADE (in-domain, EE exact and all points) and ms against the number of model calls.

    `known` maps a number of calls to its already measured (in-domain scores, ms): the
    method's default, scored and timed above, is not generated again."""
    demos = cache.get(cfg, "in_domain")
    one = next(batches(demos, 1, device))
    known = known or {}
    points = []
    for steps in steps_list:
        if steps in known:
            scores, ms = known[steps]
        else:
            scores = score(
                predict(model, demos, batch_size, device, seed, steps=steps), demos, cfg
            )
            ms = time_generation(model, one, device, max(3, repeats // 4), 1, steps=steps)
        points.append(
            {
                "model_calls": steps,
                "ms": ms,
                "ade_ee_exact": scores["ee_exact"]["ade"],
                "ade_all": scores["all"]["ade"],
            }
        )
    return points


def random_batch(cfg: FlowGenConfig, batch_size: int = 1, device="cpu", seed: int = 0) -> dict:
    """A batch of random images and a random flow in the model's format (for benchmarks)."""
    g = torch.Generator().manual_seed(seed)
    size, h, n = cfg.model.image_size, cfg.flow.horizon, cfg.flow.num_points
    tracks = torch.rand(batch_size, h, n, 2, generator=g) * 2 - 1
    batch = {
        "image": torch.rand(batch_size, 4, size, size, generator=g),
        "goal": torch.rand(batch_size, 3, size, size, generator=g),
        "tracks": tracks,
        "query": tracks[:, 0].clone(),
    }
    return {key: val.to(device) for key, val in batch.items()}


def benchmark(cfg: FlowGenConfig, device="cpu", repeats=20, warmup=3, seed=0) -> dict:
    """`{"faf_ms", "fm_ms", "diffusion_ms"}`: median ms per flow at batch 1, untrained weights
    (speed does not depend on them), all in this process on the same input."""
    batch = random_batch(cfg, 1, device, seed)
    models = {}
    for method in ("faf", "fm", "diffusion"):
        torch.manual_seed(seed)
        models[f"{method}_ms"] = (build_model(with_method(cfg, method)).to(device).eval(), batch)
    return time_round_robin(models, device, repeats, warmup)
