"""Training-seed replicates: one method trained with several seeds, scored on the same samples.

The paired bootstrap of `bootstrap.py` resamples the test samples, so its interval says how
sure the test set is about two *trained models*; it says nothing of how much a second
training run of the same method would differ. With runs of each method from several
training seeds, each sample's ADE is first averaged over the method's runs, then the paired
bootstrap is taken on those averages: the difference of two methods, not of two runs. The
per-run means beside it show the spread between seeds.
"""

from __future__ import annotations

import numpy as np

from .bootstrap import paired_bootstrap
from .flow_metrics import mean_scores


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
                section["paired"][group][split][region] = d
    return section
