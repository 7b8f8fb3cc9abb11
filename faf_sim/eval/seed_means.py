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


def _mean_valid(values: np.ndarray) -> float:
    """Mean over the samples whose region is not empty (as `flow_metrics.mean_scores`)."""
    valid = ~np.isnan(values)
    return float(values[valid].mean()) if valid.any() else float("nan")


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
) -> dict:
    """The eval-flow JSON's `seeds` section.

    `{"reference": group, "groups": {group: {"runs": [...], split: {region: {"ade": mean of
    the run means, "ade_runs": [run mean, ...]}}}}, "paired": {group: {split: {region:
    paired_bootstrap(reference's seed-mean ADE, group's seed-mean ADE)}}}}`."""
    if reference not in groups:
        raise ValueError(f"reference group {reference!r} is not among {sorted(groups)}")
    means = seed_mean_scores(per_sample, groups, splits, regions)
    section: dict = {"reference": reference, "groups": {}, "paired": {}}
    for group, names in groups.items():
        entry: dict = {"runs": list(names)}
        for split in splits:
            entry[split] = {}
            for region in regions:
                runs = [_mean_valid(per_sample[n][split][region]["ade"]) for n in names]
                entry[split][region] = {"ade": float(np.mean(runs)), "ade_runs": runs}
        section["groups"][group] = entry
        if group != reference:
            section["paired"][group] = {
                split: {
                    region: paired_bootstrap(
                        means[reference][split][region],
                        means[group][split][region],
                        resamples=resamples,
                        seed=seed,
                    )
                    for region in regions
                }
                for split in splits
            }
    return section
