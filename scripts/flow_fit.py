"""Training fit against held-out error of flow-generation runs: is a run over- or underfitting?

    python scripts/flow_fit.py --runs runs/faf_long,runs/fm_long --data data/ \
        --test-data data_test/ --max-samples 96 --json results/flow_fit/flow_cpu_fit.json

Scores each run's generated flows (default sampling settings, or `--diffusion-steps` /
`--fm-steps` to save time: their speed-quality curves are flat from ~10 calls) on
`--max-samples` of its own training samples and as many in-domain test samples (every k-th
sample, every task kept), with the static prediction on the same samples beside them. A run
far better on its training samples than on held-out ones is overfitting; one that is no
better than static on its own training samples has not fitted them at all.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import torch

from faf_sim.agents.flow.config import method_name
from faf_sim.agents.flow.dataset import check_disjoint_seeds
from faf_sim.agents.flow.evaluate import DemoCache, curve_subset, predict, score
from faf_sim.agents.flow.models import load_run
from faf_sim.eval.flow_metrics import static_flow
from faf_sim.eval.provenance import git_commit

SPLITS = ("train", "in_domain")


def _ade(scores: dict) -> dict:
    return {region: round(val["ade"], 3) for region, val in scores.items()}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", required=True, help="comma list of run dirs")
    parser.add_argument("--data", required=True, help="the runs' training data")
    parser.add_argument("--test-data", required=True, help="a test set (collect --seed-start)")
    parser.add_argument("--max-samples", type=int, default=96, help="samples per split")
    parser.add_argument("--diffusion-steps", type=int, default=None, help="default: config's")
    parser.add_argument("--fm-steps", type=int, default=None, help="default: config's")
    parser.add_argument("--json", help="write the results here")
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    check_disjoint_seeds(args.data, args.test_data)
    out = {
        "meta": {
            "argv": sys.argv,
            "commit": git_commit(mark_dirty=True),
            "max_samples": args.max_samples,
        },
        "runs": {},
        "static": {},
    }
    # train samples come from the training data, in-domain ones from the test set
    caches = {
        "train": DemoCache(args.data),
        "in_domain": DemoCache(args.data, test_dir=args.test_data),
    }
    for run in args.runs.split(","):
        model, cfg = load_run(run)
        steps = {"fm": args.fm_steps, "diffusion": args.diffusion_steps}.get(cfg.flow.method)
        entry = {"method": method_name(cfg), "generation_steps": steps or model.model_calls()}
        for split in SPLITS:
            every = caches[split].get(cfg, split)
            demos = every.subset(curve_subset(every, args.max_samples))
            pred = predict(model, demos, 16, "cpu", 0, **({"steps": steps} if steps else {}))
            entry[split] = {"samples": len(demos), "ade": _ade(score(pred, demos, cfg))}
            if split not in out["static"]:  # the runs share their data settings: once
                static = static_flow(demos.tracks_px[:, 0], cfg.flow.horizon)
                out["static"][split] = {
                    "samples": len(demos),
                    "ade": _ade(score(static, demos, cfg)),
                }
        out["runs"][run] = entry
        print(
            f"{run} ({entry['method']}, {entry['generation_steps']} calls): EE-exact ADE "
            f"train {entry['train']['ade']['ee_exact']:.2f} px, "
            f"in-domain {entry['in_domain']['ade']['ee_exact']:.2f} px",
            flush=True,
        )
    for split, val in out["static"].items():
        print(f"static {split}: EE-exact ADE {val['ade']['ee_exact']:.2f} px ({val['samples']})")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
