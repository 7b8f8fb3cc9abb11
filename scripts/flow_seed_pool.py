"""Ablation differences with the training run as the unit, pooled over eval-flow JSONs.

    python scripts/flow_seed_pool.py results/flow_seeds/flow_cpu_seeds.json \
        results/flow_inview/flow_cpu_inview_seeds_all.json \
        --json results/flow_seeds/flow_cpu_seed_pool.json

Each JSON's `seeds` section holds, per method, ADE(method's run of seed s) − ADE(reference's
run of seed s) on the same test samples (`faf_sim.eval.seed_means`). Those differences, one per
training run, from every JSON (other zero-shot splits, later seeds; a run scored twice counts
once), are the units here: their mean, Student-t 95% interval and sign count say how a new
training run of each method would compare with Flow as Flow, which the bootstrap over test
samples, with the runs held fixed, cannot. Writes the JSON and its Markdown beside it.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from faf_sim.eval.flow_metrics import EVAL_SPLITS
from faf_sim.eval.provenance import git_commit
from faf_sim.eval.seed_means import between_seeds, pool_seed_differences

REGIONS = ("ee_exact", "ee_heuristic")


def _cell(entry: dict | None) -> list[str]:
    if not entry:
        return ["-", "-", "-"]
    interval = "-" if entry["lo"] is None else f"[{entry['lo']:+.2f}, {entry['hi']:+.2f}]"
    return [f"{entry['mean']:+.2f}", interval, f"{entry['positive']}/{entry['n']}"]


def _split_mean(units: list[dict]) -> str:
    """', mean m [lo, hi]' of one split's runs (the split alone); '' for a single run."""
    if len(units) < 2:
        return ""
    entry = between_seeds([u["diff"] for u in units])
    return f": mean {entry['mean']:+.2f} [{entry['lo']:+.2f}, {entry['hi']:+.2f}]"


def markdown(pooled: dict) -> str:
    """One table per region: rows = methods; per split the mean difference to the reference,
    its t interval over the runs and in how many runs the reference was better; then the units."""
    lines = []
    for region, by_split in pooled["regions"].items():
        reference = next(iter(by_split.values()))["reference"]
        groups = sorted({g for r in by_split.values() for g in r["groups"]} - {"static"})
        header = ["Method"]
        for split in by_split:
            header += [f"{split} Δ vs {reference}", "t 95%, runs", f"{reference} better in"]
        lines += [f"### {region} (px)", "", "| " + " | ".join(header) + " |"]
        lines.append("|" + "---|" * len(header))
        for group in groups:
            row = [group]
            for result in by_split.values():
                row += _cell(result["groups"].get(group))
            lines.append("| " + " | ".join(row) + " |")
        lines += [
            "",
            "Units, one training run each: [held-out tasks] seed Δ [px], and the mean over",
            "that split's runs with its t 95% interval",
            "",
        ]
        for split, result in by_split.items():
            for group in groups:
                by_split_tasks: dict = {}
                for u in result["groups"].get(group, {}).get("units", []):
                    by_split_tasks.setdefault("+".join(u["zero_shot_tasks"]), []).append(u)
                listed = "; ".join(
                    f"[{t}] "
                    + ", ".join(f"s{u['seed']} {u['diff']:+.2f}" for u in units)
                    + _split_mean(units)
                    for t, units in by_split_tasks.items()
                )
                lines.append(f"- {split}, {group}: {listed or '-'}")
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("jsons", nargs="+", help="eval-flow JSONs with a seeds section")
    parser.add_argument("--json", help="write the pooled result here (and its .md beside it)")
    args = parser.parse_args(argv)
    results = []
    for path in args.jsons:
        if not Path(path).exists():
            parser.error(f"{path} does not exist")
        results.append(json.loads(Path(path).read_text()))
    pooled = {
        "meta": {"argv": sys.argv, "commit": git_commit(mark_dirty=True), "inputs": args.jsons},
        "regions": {
            region: {split: pool_seed_differences(results, split, region) for split in EVAL_SPLITS}
            for region in REGIONS
        },
    }
    text = markdown(pooled)
    print(text)
    if args.json:
        Path(args.json).write_text(json.dumps(pooled, indent=2) + "\n")
        Path(args.json).with_suffix(".md").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
