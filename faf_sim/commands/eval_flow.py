"""`faf-sim eval-flow`: the paper's Table 1/2 (ADE/FDE/LTDR, inference ms) for trained runs.

The committed results (results/flow_cpu.json and .md) come from, with DATA the collected demos
(seeds from 0) and TEST a test set collected with `--seed-start 1000`:

    for m in faf fm diffusion; do
        faf-sim train-flow --method $m --data DATA --preset cpu --out runs/$m; done
    faf-sim train-flow --method faf --k 0 --data DATA --preset cpu --out runs/faf_k0
    faf-sim train-flow --method faf --sigma0 0 --data DATA --preset cpu --out runs/faf_sigma0
    faf-sim eval-flow --runs runs/faf,runs/fm,runs/diffusion,runs/faf_k0,runs/faf_sigma0 \
        --data DATA --test-data TEST --json results/flow_cpu.json

Without `--test-data` the in-domain split is DATA's held-out seeds (3 per task at 30 demos);
with `--validation` it is DATA's validation seeds (another 3 per task), for choosing
hyperparameters such as `--k` and `--sigma0` without looking at either test split.
Runs that differ only in `train-flow --seed` are also reported together: their ADE averaged
over the seeds and paired against faf's (the JSON's `seeds` section; results/flow_cpu_seeds).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "eval-flow",
        help="score trained flow models on held-out demos (Table 1/2 layout)",
        description="In-domain (held-out seeds) and zero-shot (held-out tasks) ADE/FDE/LTDR over "
        "all points, the exact EE region and the paper's heuristic EE region, the static "
        "prediction, inference ms at batch 1, and ADE against model calls for FM/diffusion.",
    )
    p.add_argument("--runs", required=True, help="comma list of run directories")
    p.add_argument("--data", required=True, help="directory of <Task>.hdf5, or synthetic:R[:D]")
    p.add_argument("--json", required=True, help="output JSON path")
    p.add_argument("--markdown", default=None, help="Markdown table (default: JSON path .md)")
    p.add_argument("--device", default="cpu")
    p.add_argument("--batch-size", type=int, default=32)
    p.add_argument("--timing-repeats", type=int, default=20)
    held_out = p.add_mutually_exclusive_group()
    held_out.add_argument(
        "--test-data",
        default=None,
        help="score this separately collected test set (e.g. collect --seed-start 1000): every "
        "demo of a training task is in-domain, of a held-out task zero-shot; its seeds must "
        "not be in --data",
    )
    held_out.add_argument(
        "--validation",
        action="store_true",
        help="score --data's validation demos (mask/valid) as in-domain and its held-out "
        "tasks as zero-shot: for choosing hyperparameters without the test set",
    )
    p.add_argument("--max-demos", type=int, default=None, help="cap samples per split")
    p.add_argument(
        "--curve-samples",
        type=int,
        default=60,
        help="in-domain samples (every k-th, all tasks kept) for the speed-quality curve",
    )
    p.add_argument(
        "--resamples", type=int, default=10_000, help="bootstrap resamples of the paired ADEs"
    )
    p.add_argument("--no-curve", action="store_true", help="skip the speed-quality curve")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=None, help="torch CPU threads")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import torch

    from faf_sim.agents.flow.evaluate import evaluate_runs
    from faf_sim.agents.flow.synthetic_data import resolve_data_dir
    from faf_sim.eval.flow_report import report_markdown
    from faf_sim.eval.speed_quality_plot import save_speed_quality

    if args.threads:
        torch.set_num_threads(args.threads)
    runs = [r.strip() for r in args.runs.split(",") if r.strip()]
    results = evaluate_runs(
        runs,
        resolve_data_dir(args.data),
        device=args.device,
        batch_size=args.batch_size,
        timing_repeats=args.timing_repeats,
        curve=not args.no_curve,
        max_demos=args.max_demos,
        seed=args.seed,
        test_dir=resolve_data_dir(args.test_data) if args.test_data else None,
        curve_max_samples=args.curve_samples,
        resamples=args.resamples,
        validation=args.validation,
    )
    results["meta"]["command"] = "faf-sim " + shlex.join(sys.argv[1:])
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n")
    markdown = report_markdown(results)
    Path(args.markdown or out.with_suffix(".md")).write_text(markdown)
    print(markdown)
    if results["speed_quality"]:
        picture = out.with_name(out.stem + "_speed_quality.png")
        save_speed_quality(results, picture)
        print(f"wrote {picture}")
    return 0
