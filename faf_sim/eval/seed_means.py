"""Training-seed replicates: one method trained with several seeds, scored on the same samples.

The paired bootstrap of `bootstrap.py` resamples the test samples, so its interval says how
sure the test set is about two *trained models*; it says nothing of how much a second
training run of the same method would differ. With runs of each method from several
training seeds, each sample's ADE is first averaged over the method's runs, then the paired
bootstrap is taken on those averages: the difference of two methods, not of two runs. The
per-run means beside it show the spread between seeds.

That interval still holds the trained runs fixed. Whether a method beats another is a claim
about training runs, so `between_seeds` takes the training run as the unit: the same-seed
differences d_s = ADE(method, seed s) − ADE(reference, seed s), their mean and its Student-t
interval over the seeds. `pool_seed_differences` gathers those d_s from several eval-flow
JSONs (other splits, later seeds), each (split, test set, seed) once.
"""

from __future__ import annotations

import math

import numpy as np

from .bootstrap import paired_bootstrap
from .flow_metrics import mean_scores


def between_seeds(diffs, level: float = 0.95) -> dict:
    """The mean of per-training-run differences and its Student-t interval at `level`.

    `diffs`: one paired difference per training seed (method − reference, px). Returns
    `{"n", "mean", "sd", "lo", "hi", "positive"}`: `sd` is the sample standard deviation,
    `positive` how many differences are above 0 (the reference better in that run). With one
    difference `sd`, `lo` and `hi` are None: one run says nothing of the spread."""
    d = np.asarray(list(diffs), dtype=np.float64)
    if d.ndim != 1 or d.size == 0 or np.isnan(d).any():
        raise ValueError(f"expected a non-empty list of numbers, got {list(diffs)}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level {level} is not in (0, 1)")
    n = int(d.size)
    out = {"n": n, "mean": float(d.mean()), "sd": None, "lo": None, "hi": None}
    out["positive"] = int((d > 0).sum())
    if n >= 2:
        from scipy.stats import t  # here, not at import: faf_sim imports fast without it

        sd = float(d.std(ddof=1))
        half = float(t.ppf(0.5 + level / 2.0, n - 1)) * sd / math.sqrt(n)
        out.update(sd=sd, lo=out["mean"] - half, hi=out["mean"] + half)
    return out


def between_seeds_if_any(diffs) -> dict | None:
    """`between_seeds(diffs)` where it has an interval (two or more differences, none NaN: a
    region empty on a split is NaN for every run); None otherwise."""
    diffs = list(diffs)
    if len(diffs) < 2 or any(math.isnan(v) for v in diffs):
        return None
    return between_seeds(diffs)


def pool_seed_differences(results_list, split: str, region: str) -> dict:
    """Same-seed differences to the reference, gathered from several eval-flow JSONs.

    A JSON gives units from its `seeds` section (`diff_by_seed` of each group) and from its
    `paired` section, for each method whose run has the reference's training seed (recorded
    by eval-flow as `methods[name]["train"]["seed"]`; a JSON of one seed of every method has no
    seeds section). A method `m@run` belongs to group `m`. A unit is (zero-shot tasks, test
    set, group, seed): a run scored in two JSONs counts once, and must have the same
    difference in both (the same runs on the same samples). Returns `{"reference", "split",
    "region", "groups": {group: {"units": [{"zero_shot_tasks", "test_data", "seed", "diff"},
    ...], **between_seeds(diffs)}}}` for the groups with at least one unit; the reference must
    be the same in every JSON."""
    units: dict = {}  # group -> {(tasks, test data, seed): diff}
    reference = None

    def add(where, group, seed, diff):
        if diff is None or math.isnan(diff):
            return  # the region is empty on this split
        key = (*where, str(seed))
        known = units.setdefault(group, {})
        if key in known and not math.isclose(known[key], diff, abs_tol=1e-9):
            raise ValueError(
                f"{group} seed {seed} on {where} scored {known[key]} and {diff}: not the same "
                "runs on the same samples"
            )
        known[key] = diff

    for results in results_list:
        seeds = results.get("seeds") or {}
        paired = results.get("paired") or {}
        methods = results.get("methods", {})
        ref = seeds.get("reference") or paired.get("reference")
        if ref is None:
            raise ValueError("an eval-flow JSON has neither a seeds nor a paired section")
        if reference not in (None, ref):
            raise ValueError(f"references differ: {reference!r} and {ref!r}")
        reference = ref
        meta = results.get("meta", {})
        where = (tuple(meta.get("zero_shot_tasks", ())), meta.get("test_data"))
        for group, by_split in seeds.get("paired", {}).items():
            d = by_split.get(split, {}).get(region) or {}
            for seed, diff in (d.get("diff_by_seed") or {}).items():
                add(where, group, seed, diff)
        ref_seed = (methods.get(ref, {}).get("train") or {}).get("seed")
        for name, by_split in paired.get("methods", {}).items():
            seed = (methods.get(name, {}).get("train") or {}).get("seed")
            group = name.split("@")[0]
            if ref_seed is not None and seed == ref_seed and group != ref:
                d = by_split.get(split, {}).get(region) or {}
                add(where, group, seed, d.get("diff"))
    pooled = {}
    for group, by_key in units.items():
        listed = [
            {"zero_shot_tasks": list(tasks), "test_data": test, "seed": int(seed), "diff": diff}
            for (tasks, test, seed), diff in by_key.items()
        ]
        pooled[group] = {"units": listed, **between_seeds([u["diff"] for u in listed])}
    return {"reference": reference, "split": split, "region": region, "groups": pooled}


def seed_mean_scores(per_sample: dict, groups: dict, splits, regions) -> dict:
    """`{group: {split: {region: (M,) ADE averaged over the group's runs}}}`.

    `per_sample`: `{run_name: {split: {region: {"ade": (M,)}}}}` (NaN where a sample's region
    is empty, which it is for every run alike: the regions come from the ground truth);
    `groups`: `{group: [run_name, ...]}`."""
    out = {}
    for group, names in groups.items():
        if not names:
            raise ValueError(f"seed group {group!r} has no runs")
        out[group] = {
            split: {
                region: np.mean([per_sample[n][split][region]["ade"] for n in names], axis=0)
                for region in regions
            }
            for split in splits
        }
    return out


def seed_summary(
    per_sample: dict,
    groups: dict,
    reference: str,
    splits,
    regions,
    resamples: int = 10_000,
    seed: int = 0,
    train_seeds: dict | None = None,
) -> dict:
    """The eval-flow JSON's `seeds` section.

    `{"reference": group, "groups": {group: {"runs": [...], "train_seeds": [...], split:
    {region: {"ade": mean of the run means, "ade_runs": [run mean, ...]}}}}, "paired": {group:
    {split: {region: paired_bootstrap(reference's seed-mean ADE, group's seed-mean ADE) +
    "diff_by_seed"}}}}`.

    `train_seeds`: `{group: [seed of each run]}`. Runs of two methods with the same training
    seed start from the same weights and see the same batches (the seed fixes both), so
    `diff_by_seed` = `{seed: ADE(group's run) − ADE(reference's run)}` for the seeds both
    groups have is a difference under common random numbers: whether its sign holds from seed
    to seed is what the pooled interval cannot show."""
    if reference not in groups:
        raise ValueError(f"reference group {reference!r} is not among {sorted(groups)}")
    train_seeds = train_seeds or {}
    means = seed_mean_scores(per_sample, groups, splits, regions)
    section: dict = {"reference": reference, "groups": {}, "paired": {}}
    for group, names in groups.items():
        entry: dict = {"runs": list(names), "train_seeds": list(train_seeds.get(group, []))}
        for split in splits:
            run_means = [mean_scores(per_sample[n][split]) for n in names]
            entry[split] = {}
            for region in regions:
                runs = [m[region]["ade"] for m in run_means]
                entry[split][region] = {"ade": float(np.mean(runs)), "ade_runs": runs}
        section["groups"][group] = entry
    ref = section["groups"][reference]
    for group, entry in section["groups"].items():
        if group == reference:
            continue
        common = [s for s in entry["train_seeds"] if s in ref["train_seeds"]]
        section["paired"][group] = {}
        for split in splits:
            section["paired"][group][split] = {}
            for region in regions:
                d = paired_bootstrap(
                    means[reference][split][region],
                    means[group][split][region],
                    resamples=resamples,
                    seed=seed,
                )
                run_ade = dict(zip(entry["train_seeds"], entry[split][region]["ade_runs"]))
                ref_ade = dict(zip(ref["train_seeds"], ref[split][region]["ade_runs"]))
                d["diff_by_seed"] = {str(s): run_ade[s] - ref_ade[s] for s in common}
                between = between_seeds_if_any(d["diff_by_seed"].values())
                if between is not None:  # the training run as the unit
                    d["between_seeds"] = between
                section["paired"][group][split][region] = d
    return section
