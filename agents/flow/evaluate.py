"""Evaluation of trained flow models: metrics on held-out demos, inference time, speed–quality.

Metrics come from `faf_sim.eval.flow_metrics` in pixels of a `metric_image_size` image
(256 px by default, the paper's resolution): data pixels are rescaled by metric_size / R.
Inference time = median wall time [ms] of one flow at batch 1 (encoders included) after
warm-up, every method timed in the same process. Beside the means, the JSON has each method's
per-task ADE and, for every method against Flow as Flow, the paired bootstrap interval of the
ADE difference on the same samples (`faf_sim.eval.bootstrap`): with a few dozen samples the
means alone cannot say whether two methods differ.
"""

from __future__ import annotations

import csv
import dataclasses
import statistics
import time
from pathlib import Path

import numpy as np
import torch

from faf_sim.data.writer import file_mujoco_versions
from faf_sim.eval.bootstrap import paired_bootstrap
from faf_sim.eval.flow_metrics import (
    EVAL_SPLITS,
    REGIONS,
    mean_scores,
    per_sample_scores,
    scored_splits,
    static_flow,
)
from faf_sim.eval.provenance import check_one_mujoco, git_commit, software_versions
from faf_sim.eval.seed_means import seed_summary

from ..common import data_record
from ..common.checkpoint import CONFIG_NAME, LOSS_LOG_NAME
from ..common.device import synchronize
from .config import FlowGenConfig, check_comparable, load_config, method_name, with_method
from .dataset import (
    FlowDataset,
    FlowDemos,
    check_disjoint_seeds,
    collate,
    load_demos,
    task_files,
    to_pixels,
)
from .models import build_model, load_run

FM_CURVE_STEPS = (1, 2, 5, 10, 20, 50, 100, 200)
DIFFUSION_CURVE_STEPS = (10, 25, 50, 100, 250)
REFERENCE_METHOD = "faf"  # the paired differences are taken against this method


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


def score_samples(pred_px: np.ndarray, demos: FlowDemos, cfg: FlowGenConfig) -> dict:
    """`{region: {ade, fde, ltdr: (M,)}}` per sample, in pixels of the metric image size."""
    scale = cfg.data.metric_image_size / demos.image_px[:, None, None, None]
    return per_sample_scores(
        pred_px * scale,
        demos.tracks_px * scale,
        demos.point_is_ee,
        max_threshold_px=cfg.data.ltdr_max_px,
    )


def score(pred_px: np.ndarray, demos: FlowDemos, cfg: FlowGenConfig) -> dict:
    """`{region: {ade, fde, ltdr, samples}}` in pixels of the metric image size."""
    return mean_scores(score_samples(pred_px, demos, cfg))


@torch.no_grad()
def time_generation(model, batch: dict, device="cpu", repeats=20, warmup=3, **gen_kwargs):
    """Median ms of one flow for `batch` (batch 1) after `warmup` untimed calls."""
    times = []
    for i in range(warmup + repeats):
        synchronize(device)
        t0 = time.perf_counter()
        model.generate(batch, **gen_kwargs)
        synchronize(device)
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


class DemoCache:
    """Splits loaded once per (horizon, image size, zero-shot tasks), from the training data
    (its held-out seeds and tasks) or from a separately collected test set. `validation`:
    the in-domain split is the data's validation demos (`mask/valid`) instead of its test
    demos, so that hyperparameters can be chosen without looking at a test set."""

    def __init__(self, data_dir, max_demos=None, test_dir=None, validation=False):
        if validation and test_dir is not None:
            raise ValueError("validation scores the training data's own splits: no test_dir")
        self.data_dir, self.max_demos, self._cache = data_dir, max_demos, {}
        self.test_dir, self.validation = test_dir, validation

    def get(self, cfg: FlowGenConfig, split: str) -> FlowDemos:
        key = (cfg.flow.horizon, cfg.model.image_size, cfg.data.zero_shot_tasks, split)
        if key not in self._cache:
            self._cache[key] = load_demos(
                self.test_dir or self.data_dir,
                "valid" if self.validation and split == "in_domain" else split,
                *key[:3],
                max_demos=self.max_demos,
                test_set=self.test_dir is not None,
            )
        return self._cache[key]


def curve_subset(demos: FlowDemos, max_samples: int | None) -> slice:
    """Every k-th sample, at most `max_samples` of them (samples are grouped by task, so
    this keeps every task in the subset); None = all."""
    if not max_samples or len(demos) <= max_samples:
        return slice(None)
    return slice(0, len(demos), -(-len(demos) // max_samples))


def per_task_ade(per_sample: dict, tasks: list[str]) -> dict:
    """`{task: {region: mean ADE}}` over the samples of each task whose region is not empty
    (None where none is)."""
    tasks_arr = np.asarray(tasks)
    out = {}
    for task in sorted(set(tasks)):
        rows = tasks_arr == task
        out[task] = {}
        for region, metrics in per_sample.items():
            values = metrics["ade"][rows]
            values = values[~np.isnan(values)]
            out[task][region] = float(values.mean()) if values.size else None
    return out


def paired_differences(
    per_sample: dict, reference: str, resamples: int, seed: int, splits=EVAL_SPLITS
) -> dict:
    """`{method: {split: {region: paired_bootstrap(ADE_ref, ADE_method)}}}` for every method
    but the reference, over `splits`: `diff` > 0 means the method's ADE is above the
    reference's."""
    ref = per_sample[reference]
    return {
        name: {
            split: {
                region: paired_bootstrap(
                    ref[split][region]["ade"],
                    scores[split][region]["ade"],
                    resamples=resamples,
                    seed=seed,
                )
                for region in REGIONS
            }
            for split in splits
        }
        for name, scores in per_sample.items()
        if name != reference
    }


def seed_groups(configs: dict, data: dict | None = None) -> dict:
    """`{group: [name, ...]}`: the runs whose configs differ only in the training seed, in
    the order given; a group is named after its first run. `configs`: `{name: FlowGenConfig}`;
    `data`: `{name: digest of its training data}` (`agents/common/data_record.py`; missing or None =
    unknown), runs on different known data are never one group. A run whose seed its group
    already has is not a replicate (another run of the same seed): it starts a group."""
    data = data or {}
    groups: dict = {}
    keys: dict = {}  # (config without its seed, data) -> group name
    for name, cfg in configs.items():
        key = (
            dataclasses.replace(cfg, train=dataclasses.replace(cfg.train, seed=0)),
            data.get(name),
        )
        group = keys.get(key)
        if group is None or cfg.train.seed in {configs[n].train.seed for n in groups[group]}:
            keys[key] = group = name
        groups.setdefault(group, []).append(name)
    return groups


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
    test_dir=None,
    curve_max_samples=60,
    resamples=10_000,
    validation=False,
) -> dict:
    """The eval-flow JSON: `{"methods": {name: {"ms", split: {region: {ade, fde, ltdr}}}},
    "per_task": {...}, "paired": {...}, "speed_quality": {...}, "meta": {...}}`; `static` is
    always included. Runs whose configs differ only in the training seed also get a `seeds`
    section (`faf_sim.eval.seed_means`): their ADE averaged over the seeds, paired against
    Flow as Flow's. `test_dir`: score a separately collected test set (seeds disjoint from
    `data_dir`'s, checked) instead of `data_dir`'s held-out seeds; `validation`: score
    `data_dir`'s validation seeds as in-domain instead (for model selection; its zero-shot
    split is then `data_dir`'s held-out tasks, which a run with `test_dir` never scores).
    The speed-quality curve uses at most `curve_max_samples` in-domain samples (every task
    kept). Runs trained on data of different MuJoCo versions, or scored on data of another
    version than theirs, are refused (`data_mujoco`). Runs that hold out no task are scored
    in-domain only (`meta["splits"]`)."""
    commit = git_commit(mark_dirty=True)  # read before the (long) evaluation, like `faf-sim eval`
    if test_dir is not None:
        check_disjoint_seeds(data_dir, test_dir)
    mujoco = data_mujoco(run_dirs, data_dir, test_dir)
    # before any model is loaded or scored: runs on other samples cannot share the table
    configs = {str(run): load_config(Path(run) / CONFIG_NAME) for run in run_dirs}
    check_comparable(configs)  # so every run holds out the same tasks
    held_out = [cfg.data.zero_shot_tasks for cfg in configs.values()]
    splits = scored_splits(held_out[0]) if held_out else EVAL_SPLITS
    cache = DemoCache(data_dir, max_demos, test_dir, validation)
    results: dict = {"methods": {}, "per_task": {}, "paired": {}, "speed_quality": {}}
    samples: dict = {}  # name -> split -> per-sample scores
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
        samples[name] = {}
        for split in splits:
            demos = cache.get(cfg, split)
            pred = predict(model, demos, batch_size, device, seed)
            samples[name][split] = score_samples(pred, demos, cfg)
            entry[split] = mean_scores(samples[name][split])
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
            known = {model.model_calls(): (samples[name]["in_domain"], entry["ms"])}
            results["speed_quality"][name] = _curve(
                model,
                cfg,
                cache,
                steps,
                device,
                batch_size,
                timing_repeats,
                seed,
                known,
                curve_max_samples,
            )
    cfg0 = cfg0 or FlowGenConfig()
    static = {"ms": 0.0, "model_calls": 0}
    samples["static"] = {}
    for split in splits:
        demos = cache.get(cfg0, split)
        query = demos.tracks_px[:, 0]
        samples["static"][split] = score_samples(static_flow(query, cfg0.flow.horizon), demos, cfg0)
        static[split] = mean_scores(samples["static"][split])
    results["methods"]["static"] = static
    for name, by_split in samples.items():
        results["per_task"][name] = {
            split: per_task_ade(by_split[split], cache.get(cfg0, split).task) for split in splits
        }
    reference = REFERENCE_METHOD if REFERENCE_METHOD in samples else next(iter(samples))
    results["paired"] = {
        "reference": reference,
        "metric": "ade",
        "statistic": "mean over samples of ADE(method) - ADE(reference) [px]; lo/hi: paired "
        f"bootstrap percentile 95% interval, {resamples} resamples, seed {seed}; b_worse: "
        "samples where the method's ADE is above the reference's",
        "methods": paired_differences(samples, reference, resamples, seed, splits),
    }
    configs = {name: cfg for name, (_, cfg, _) in loaded.items()}
    digests = {
        name: (results["methods"][name]["train"]["data"] or {}).get("sha256") for name in configs
    }
    groups = seed_groups(configs, digests)
    if any(len(names) > 1 for names in groups.values()):
        # several training seeds of a method: its per-sample ADE averaged over them
        train_seeds = {g: [configs[n].train.seed for n in names] for g, names in groups.items()}
        groups["static"] = ["static"]
        results["seeds"] = seed_summary(
            samples,
            groups,
            reference if reference in groups else next(iter(groups)),
            splits,
            REGIONS,
            resamples,
            seed,
            train_seeds,
        )
    in_domain = cache.get(cfg0, "in_domain")
    # where the in-domain samples came from: a separate test set, or the data's own mask
    in_domain_split = "test set" if test_dir is not None else ("valid" if validation else "test")
    results["meta"] = {
        "data": str(data_dir),
        "test_data": None if test_dir is None else str(test_dir),
        "in_domain_split": in_domain_split,
        "metric_image_px": cfg0.data.metric_image_size,
        "ltdr": f"fraction in [0, 1], thresholds 1..{cfg0.data.ltdr_max_px} px, dist < m",
        "table_region": "ee_exact",
        "device": str(device),
        "torch_threads": torch.get_num_threads(),
        "samples": {split: len(cache.get(cfg0, split)) for split in splits},
        "curve_samples": len(range(len(in_domain))[curve_subset(in_domain, curve_max_samples)]),
        "zero_shot_tasks": list(cfg0.data.zero_shot_tasks),
        "splits": list(splits),
        "commit": commit,
        "data_mujoco": mujoco,
        "software": software_versions(commit=False),
    }
    return results


def data_mujoco(run_dirs, data_dir, test_dir=None) -> str | None:
    """The one MuJoCo version of the runs' training data, `data_dir`'s files and
    `test_dir`'s (None where none records one); raises ValueError if two differ."""
    sources = {
        f"{run} (its training data)": data_record.data_mujoco(data_record.read_record(run))
        for run in run_dirs
    }
    for directory in (data_dir, test_dir):
        if directory is not None:
            sources.update(file_mujoco_versions(task_files(directory).values()))
    return check_one_mujoco(sources, "score together")


def run_summary(run_dir, cfg: FlowGenConfig) -> dict:
    """What a results table should say of a run: preset, steps, batch, last loss, train time,
    and its training data (`agents/common/data_record.py`; None for runs from before the record)."""
    out = {
        "preset": cfg.preset,
        "steps": cfg.train.steps,
        "batch_size": cfg.train.batch_size,
        "seed": cfg.train.seed,  # pairs runs of one seed across JSONs (seed_means)
    }
    record = data_record.read_record(run_dir)
    out["data"] = data_record.summary(record)
    out["software"] = (record or {}).get("software")  # what trained it; None if not recorded
    log = Path(run_dir) / LOSS_LOG_NAME
    if log.exists():
        with log.open() as f:
            rows = list(csv.DictReader(f))
        if rows:
            out["trained_steps"] = int(rows[-1]["step"])
            out["last_loss"] = float(rows[-1]["loss"])
            out["train_s"] = float(rows[-1]["elapsed_s"])  # of the last (resumed) session
    return out


def _curve(
    model, cfg, cache, steps_list, device, batch_size, repeats, seed, known=None, max_samples=None
):
    """ADE (in-domain, EE exact and all points) and ms against the number of model calls, on
    the `curve_subset` of at most `max_samples` in-domain samples.

    `known` maps a number of calls to its already measured (in-domain per-sample scores over
    the whole split, ms): the method's default, scored and timed above, is not generated
    again."""
    every = cache.get(cfg, "in_domain")
    subset = curve_subset(every, max_samples)
    demos = every.subset(subset)
    one = next(batches(demos, 1, device))
    known = known or {}
    points = []
    for steps in steps_list:
        if steps in known:
            per_sample, ms = known[steps]
            scores = mean_scores(
                {r: {k: v[subset] for k, v in m.items()} for r, m in per_sample.items()}
            )
        else:
            scores = score(predict(model, demos, batch_size, device, seed, steps=steps), demos, cfg)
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
