"""Drift and learned feedback gain of Flow as Flow runs (agents/drift.py), on a test set.

    python scripts/flow_drift.py --runs runs/faf,runs/faf_k0 --data data/ --test-data data_test/ \
        --json results/flow_drift/flow_cpu_drift.json

Prints, per run and split, the generated flow's error per step, the one-step error from the
ground-truth history, and the learned gain at perturbations of 2-60 px (Eq. 4's is k).

With `--kicks 6,20,60` it also kicks the hand's points during generation (agents/drift.py
`kick_report`) and prints how much of each kick is left at the later steps, and how much the
kick raised the ADE; every run after the first is compared with the first on the same kicks
(paired bootstrap of the ADE increase).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

from faf_sim.agents.common.checkpoint import CONFIG_NAME
from faf_sim.agents.flow.config import check_comparable, load_config, method_name
from faf_sim.agents.flow.dataset import check_disjoint_seeds
from faf_sim.agents.flow.drift import (
    DEFAULT_DELTAS_PX,
    DRIFT_REGIONS,
    drift_report,
    format_kick_report,
    format_report,
    kick_report,
)
from faf_sim.agents.flow.evaluate import DemoCache
from faf_sim.agents.flow.models import load_run
from faf_sim.eval.bootstrap import paired_bootstrap
from faf_sim.eval.flow_metrics import EVAL_SPLITS
from faf_sim.eval.kick_plot import save_kick_image
from faf_sim.eval.provenance import git_commit


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", required=True, help="comma list of Flow as Flow run dirs")
    parser.add_argument("--data", required=True, help="the training data (for the seed check)")
    parser.add_argument("--test-data", required=True, help="a test set (collect --seed-start)")
    parser.add_argument("--region", default="ee_exact", choices=DRIFT_REGIONS)
    parser.add_argument("--kicks", help="comma list of kick sizes [px], e.g. 6,20,60")
    parser.add_argument("--kick-step", type=int, default=1, help="the generated step kicked")
    parser.add_argument("--no-drift", action="store_true", help="only the kick reports")
    parser.add_argument("--json", help="write the reports here")
    parser.add_argument("--png", help="with --kicks: the kick picture (in-domain) here")
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    check_disjoint_seeds(args.data, args.test_data)
    out = {
        "meta": {
            "argv": sys.argv,
            "commit": git_commit(mark_dirty=True),
            "deltas_px": list(DEFAULT_DELTAS_PX),
        },
        "runs": {},
    }
    kicks = [float(v) for v in args.kicks.split(",")] if args.kicks else []
    if (args.no_drift or args.png) and not kicks:
        parser.error("--no-drift and --png need --kicks")
    if kicks:
        out["meta"].update(kicks_px=kicks, kick_step=args.kick_step)
    runs = args.runs.split(",")
    # kicks are compared sample by sample with the first run: all must score the same samples
    check_comparable({run: load_config(Path(run) / CONFIG_NAME) for run in runs})
    cache = DemoCache(args.data, test_dir=args.test_data)
    for run in runs:
        model, cfg = load_run(run)
        if cfg.flow.method != "faf":
            raise SystemExit(f"{run} is a {cfg.flow.method} run; drift needs Flow as Flow runs")
        name = method_name(cfg)
        out["runs"][run] = {"method": name, "k": cfg.flow.k, "sigma0": cfg.flow.sigma0}
        for split in EVAL_SPLITS:
            demos = cache.get(cfg, split)  # loaded once for runs with the same data settings
            if not args.no_drift:
                report = drift_report(model, demos, cfg.data.metric_image_size, region=args.region)
                out["runs"][run][split] = report
                print(format_report(f"{run} ({name})", split, report), flush=True)
            if kicks:
                report = kick_report(
                    model, demos, cfg.data.metric_image_size, kicks, args.kick_step, args.region
                )
                out["runs"][run].setdefault("kick", {})[split] = report
                print(format_kick_report(f"{run} ({name})", split, report), flush=True)
    if kicks:
        out["kick_vs_first"] = compare_kicks(out["runs"])
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    if args.png:
        save_kick_image(out, args.png)
        print(f"wrote {args.png}")
    return 0


def compare_kicks(runs: dict) -> dict:
    """Paired bootstraps of each run against the first on the same samples and kicks, per split
    and kick size: of the ADE increase the kick causes, and of the kicked flows' ADE itself.
    Printed as it goes."""
    names = list(runs)
    first, comparisons = runs[names[0]]["kick"], {}
    for run in names[1:]:
        for split, report in runs[run]["kick"].items():
            base = first[split]
            for d, increase in report["ade_increase_per_sample"].items():
                base_increase = np.asarray(base["ade_increase_per_sample"][d])
                stats = {
                    "increase": paired_bootstrap(base_increase, np.asarray(increase)),
                    "kicked_ade": paired_bootstrap(
                        np.asarray(base["ade_per_sample"]) + base_increase,
                        np.asarray(report["ade_per_sample"]) + np.asarray(increase),
                    ),
                }
                comparisons.setdefault(run, {}).setdefault(split, {})[d] = stats
                line = f"{run} − {names[0]} / {split} / kick {d} px:"
                for key, label in (("increase", "ADE increase"), ("kicked_ade", "kicked ADE")):
                    st = stats[key]
                    line += f"  {label} {st['diff']:+.2f} [{st['lo']:+.2f}, {st['hi']:+.2f}]"
                print(line + " px", flush=True)
    return comparisons


if __name__ == "__main__":
    sys.exit(main())
