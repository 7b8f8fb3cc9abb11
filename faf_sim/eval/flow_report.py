"""The Markdown report of `faf-sim eval-flow`: the paper's Table 1/2 layout for each region, the
paired differences against Flow as Flow with their bootstrap intervals, the per-task ADE, and
the speed-quality points. It reads only the eval-flow JSON, so any saved result can be shown
again."""

from __future__ import annotations

import math

from .flow_metrics import EVAL_SPLITS
from .seed_means import between_seeds_if_any

REPORT_REGIONS = ("ee_exact", "ee_heuristic", "all")


def _num(value, digits: int = 2) -> str:
    return (
        "-"
        if value is None or (isinstance(value, float) and math.isnan(value))
        else (f"{value:.{digits}f}")
    )


def report_splits(results: dict) -> tuple[str, ...]:
    """The splits an eval-flow JSON scored: `meta["splits"]` (in_domain alone for runs that hold
    out no task); a JSON from before it was recorded scored both."""
    return tuple(results.get("meta", {}).get("splits") or EVAL_SPLITS)


def _interval(between: dict | None) -> str:
    """'mean [lo, hi]' of a `seed_means.between_seeds` result; '-' without an interval."""
    if not between or between.get("lo") is None:
        return "-"
    return f"{between['mean']:+.2f} [{between['lo']:+.2f}, {between['hi']:+.2f}]"


def paired_table(results: dict, region: str = "ee_exact") -> str:
    """Rows = methods; per split: ADE(method) − ADE(reference) [px], its 95% interval, and on
    how many of the paired samples the method is worse. An interval above 0 = the reference
    is better on these samples; one containing 0 = the data cannot order the two."""
    paired = results.get("paired") or {}
    methods = paired.get("methods", {})
    splits = report_splits(results)
    header = ["Method"]
    for split in splits:
        header += [f"{split} ΔADE", "95% CI", "worse on"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name, by_split in methods.items():
        row = [name]
        for split in splits:
            d = by_split.get(split, {}).get(region)
            if not d or not d["n"]:
                row += ["-", "-", "-"]
                continue
            row += [
                f"{d['diff']:+.2f}",
                f"[{d['lo']:+.2f}, {d['hi']:+.2f}]",
                f"{d['b_worse']}/{d['n']}",
            ]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def seeds_table(results: dict, region: str = "ee_exact") -> str:
    """Rows = methods with their training seeds; per split: ADE averaged over the seeds, each
    seed's ADE, the paired difference of the seed-averaged ADE to the reference's, the
    difference to the reference's run of the same seed, seed by seed, and the mean of those
    with its t interval over the runs."""
    seeds = results.get("seeds") or {}
    splits = report_splits(results)
    header = ["Method", "seeds"]
    for split in splits:
        header += [f"{split} ADE", "per seed", "ΔADE [95% CI]", "Δ per seed", "Δ [t 95%, runs]"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for group, entry in seeds.get("groups", {}).items():
        row = [group, ",".join(str(s) for s in entry.get("train_seeds", [])) or "-"]
        for split in splits:
            scores = entry[split][region]
            row += [_num(scores["ade"]), " / ".join(_num(v) for v in scores["ade_runs"])]
            d = seeds.get("paired", {}).get(group, {}).get(split, {}).get(region)
            row.append(
                f"{d['diff']:+.2f} [{d['lo']:+.2f}, {d['hi']:+.2f}]" if d and d["n"] else "-"
            )
            by_seed = (d or {}).get("diff_by_seed") or {}
            row.append(" / ".join(f"{v:+.2f}" for v in by_seed.values()) or "-")
            # a JSON from before eval-flow stored it: computed from its diff_by_seed
            between = (d or {}).get("between_seeds") or between_seeds_if_any(by_seed.values())
            row.append(_interval(between))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def per_task_table(results: dict, split: str, region: str = "ee_exact") -> str:
    """Rows = tasks of `split`, columns = methods: mean ADE [px] over the task's samples
    ('-' where no sample of the task has points in the region)."""
    per_task = results.get("per_task") or {}
    names = list(per_task)
    tasks = sorted({t for by_split in per_task.values() for t in by_split.get(split, {})})
    lines = ["| Task | " + " | ".join(names) + " |", "|" + "---|" * (len(names) + 1)]
    for task in tasks:
        cells = [_num(per_task[n].get(split, {}).get(task, {}).get(region)) for n in names]
        lines.append(f"| {task} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def split_metric_table(
    results: dict,
    columns: tuple[tuple[str, str, float], ...],
    region: str = "ee_exact",
    splits=None,
    with_ms: bool = False,
    methods=None,
) -> str:
    """Rows = methods (all of `results["methods"]`, or the names in `methods`); for each split
    (`splits`, default the ones the JSON scored),
    one cell per `(label, key, scale)` of `columns`: the region's score `key` times `scale`
    ('-' where it is missing); with `with_ms` a last column of inference ms."""
    splits = report_splits(results) if splits is None else splits
    header = ["Method"]
    for split in splits:
        header += [f"{split} {label}" for label, _, _ in columns]
    if with_ms:
        header.append("Inf. [ms]")
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name, entry in results["methods"].items():
        if methods is not None and name not in methods:
            continue
        row = [name]
        for split in splits:
            scores = entry.get(split, {}).get(region, {})
            for _, key, scale in columns:
                value = scores.get(key)
                row.append(_num(None if value is None else scale * value))
        if with_ms:
            row.append(_num(entry.get("ms"), 1))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


QUALITY_COLUMNS = (("ADE", "ade", 1.0), ("FDE", "fde", 1.0), ("LTDR [%]", "ltdr", 100.0))
REACH_COLUMNS = (
    ("moved", "moved", 1.0),
    ("true", "true_moved", 1.0),
    ("cos", "direction_cos", 1.0),
)


def markdown_table(results: dict, splits=None, region: str = "ee_exact") -> str:
    """The paper's Table 1/2 layout: rows = methods, columns = split x (ADE, FDE, LTDR in
    percent), then inference ms. `results` is the eval-flow JSON."""
    return split_metric_table(results, QUALITY_COLUMNS, region, splits, with_ms=True)


def reach_table(results: dict, region: str = "ee_exact") -> str | None:
    """Rows = methods; per split: how far the last step moved the region's points from the
    query, how far the truth moved them [px], and the mean cosine between the two
    (flow_metrics.reach). None for a JSON written before these were measured."""
    measured = [
        name
        for name, entry in results["methods"].items()
        if "moved" in entry.get(EVAL_SPLITS[0], {}).get(region, {})
    ]
    if not measured:
        return None
    return split_metric_table(results, REACH_COLUMNS, region, methods=measured)


def runs_table(results: dict) -> str:
    """One row per trained method: its run directory, steps, training data and time."""
    lines = [
        "| method | run | steps | training data | samples | last loss | train min |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, entry in results["methods"].items():
        train = entry.get("train")
        if not train:
            continue  # static
        data = train.get("data") or {}
        minutes = train.get("train_s")
        lines.append(
            f"| {name} | {entry.get('run', '-')} | {train.get('trained_steps', '-')} of "
            f"{train['steps']} | {data.get('data_dir', 'not recorded')} | "
            f"{data.get('samples', '-')} | {_num(train.get('last_loss'), 5)} | "
            f"{_num(minutes / 60 if minutes is not None else None, 1)} |"
        )
    return "\n".join(lines)


def report_markdown(results: dict) -> str:
    """The whole eval-flow report as Markdown."""
    meta = results.get("meta", {})
    px = meta.get("metric_image_px", 256)
    lines = []
    samples = meta.get("samples")
    if samples:
        lines += [
            "Samples: "
            + ", ".join(f"{split} {n}" for split, n in samples.items())
            + (f" (test set {meta['test_data']})" if meta.get("test_data") else "")
            + (
                " (validation: in_domain = mask/valid of the training data)"
                if meta.get("in_domain_split") == "valid"
                else ""
            ),
            "",
        ]
    for region in REPORT_REGIONS:
        lines += [f"### Region: {region} (px of a {px} px image)"]
        lines += ["", markdown_table(results, region=region), ""]
    paired = results.get("paired") or {}
    if paired.get("methods"):
        for region in REPORT_REGIONS[:2]:
            lines += [
                f"### ADE against {paired['reference']}, paired: {region} (px)",
                "",
                f"ΔADE: {paired.get('statistic', '')}. An interval above 0: "
                f"{paired['reference']} is better; one containing 0: the samples cannot order "
                "the two.",
                "",
                paired_table(results, region),
                "",
            ]
    if results.get("seeds"):
        reference = results["seeds"]["reference"]
        for region in REPORT_REGIONS[:2]:
            lines += [
                f"### Over training seeds: {region} (px)",
                "",
                "ADE averaged over each method's training seeds (runs that differ only in "
                "the seed); ΔADE: the paired difference of the seed-averaged per-sample ADE to "
                f"{reference}'s, with its bootstrap interval over the test samples; Δ per seed: "
                f"ADE against {reference}'s run of the same training seed (same initial weights "
                "and batches); Δ [t 95%, runs]: the mean of those and its Student-t interval, "
                "the training run as the unit (what a second training run would show).",
                "",
                seeds_table(results, region),
                "",
            ]
    reach = reach_table(results)
    if reach:
        lines += [
            "### Where the last step went: ee_exact (px)",
            "",
            "moved: mean distance of the points' last step from their query; true: the same "
            "for the ground truth; cos: mean cosine between the predicted and the true "
            "displacement (0 where either is under 1 px).",
            "",
            reach,
            "",
        ]
    if results.get("per_task"):
        for split in report_splits(results):
            lines += [f"### ADE per task: {split}, ee_exact (px)", ""]
            lines += [per_task_table(results, split), ""]
    for name, points in (results.get("speed_quality") or {}).items():
        count = meta.get("curve_samples")
        of = f", {count} samples" if count else ""
        lines += [f"### Speed-quality: {name} (in-domain{of})", ""]
        lines += ["| calls | ms | ADE ee | ADE all |", "|---|---|---|---|"]
        lines += [
            f"| {p['model_calls']} | {p['ms']:.1f} | {p['ade_ee_exact']:.2f} | {p['ade_all']:.2f} |"
            for p in points
        ]
        lines.append("")
    if any(entry.get("train") for entry in results["methods"].values()):
        lines += ["### Runs", "", runs_table(results), ""]
    return "\n".join(lines)
