"""Drift and learned feedback gain of Flow as Flow runs (agents/drift.py), on a test set.

    python scripts/flow_drift.py --runs runs/faf,runs/faf_k0 --data data/ --test-data data_test/ \
        --json results/flow_cpu_drift.json

Prints, per run and split, the generated flow's error per step, the one-step error from the
ground-truth history, and the learned gain at perturbations of 2-60 px (Eq. 4's is k).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import torch

from faf_sim.agents.checkpoint import load_run
from faf_sim.agents.config import method_name
from faf_sim.agents.drift import DEFAULT_DELTAS_PX, drift_report, format_report
from faf_sim.agents.evaluate import DemoCache
from faf_sim.agents.flow_dataset import check_disjoint_seeds
from faf_sim.eval.flow_metrics import EVAL_SPLITS
from faf_sim.eval.provenance import git_commit


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", required=True, help="comma list of Flow as Flow run dirs")
    parser.add_argument("--data", required=True, help="the training data (for the seed check)")
    parser.add_argument("--test-data", required=True, help="a test set (collect --seed-start)")
    parser.add_argument("--region", default="ee_exact", choices=("ee_exact", "all"))
    parser.add_argument("--json", help="write the reports here")
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    check_disjoint_seeds(args.data, args.test_data)
    out = {"meta": {"argv": sys.argv, "commit": git_commit(mark_dirty=True),
                    "deltas_px": list(DEFAULT_DELTAS_PX)}, "runs": {}}
    cache = DemoCache(args.data, test_dir=args.test_data)
    for run in args.runs.split(","):
        model, cfg = load_run(run)
        if cfg.flow.method != "faf":
            raise SystemExit(f"{run} is a {cfg.flow.method} run; drift needs Flow as Flow runs")
        name = method_name(cfg)
        out["runs"][run] = {"method": name, "k": cfg.flow.k, "sigma0": cfg.flow.sigma0}
        for split in EVAL_SPLITS:
            demos = cache.get(cfg, split)  # loaded once for runs with the same data settings
            report = drift_report(model, demos, cfg.data.metric_image_size, region=args.region)
            out["runs"][run][split] = report
            print(format_report(f"{run} ({name})", split, report), flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
