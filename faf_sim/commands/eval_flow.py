"""`faf-sim eval-flow`: the paper's Table 1/2 (ADE/FDE/LTDR, inference ms) for trained runs.

The committed results (results/flow/flow_cpu.json and .md) come from, with DATA the collected
demos (seeds from 0) and TEST a test set collected with `--seed-start 1000`:

    for m in faf fm diffusion; do
        faf-sim train-flow --method $m --data DATA --preset cpu --out runs/$m; done
    faf-sim train-flow --method faf --k 0 --data DATA --preset cpu --out runs/faf_k0
    faf-sim train-flow --method faf --sigma0 0 --data DATA --preset cpu --out runs/faf_sigma0
    faf-sim eval-flow --runs runs/faf,runs/fm,runs/diffusion,runs/faf_k0,runs/faf_sigma0 \
        --data DATA --test-data TEST --json results/flow/flow_cpu.json

Without `--test-data` the in-domain split is DATA's held-out seeds (3 per task at 30 demos);
with `--validation` it is DATA's validation seeds (another 3 per task), for choosing
hyperparameters such as `--k` and `--sigma0` without looking at either test split.
Runs that differ only in `train-flow --seed` are also reported together: their ADE averaged
over the seeds and paired against faf's (the JSON's `seeds` section;
results/flow_seeds/flow_cpu_seeds).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import warnings
from pathlib import Path

from faf_sim.commands.errors import (
    UserError,
    check_device,
    data_spec,
    non_negative_int,
    output_file,
    positive_int,
    require_checkpoint,
    require_demo_dir,
    require_run_dir,
)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "eval-flow",
        help="score trained flow models on held-out demos (Table 1/2 layout)",
        description="In-domain (held-out seeds) and zero-shot (held-out tasks) ADE/FDE/LTDR over "
        "all points, the exact EE region and the paper's heuristic EE region, the static "
        "prediction, inference ms at batch 1, and ADE against model calls for FM/diffusion.",
    )
    p.add_argument("--runs", required=True, help="comma list of run directories")
    p.add_argument(
        "--data", type=data_spec, required=True, help="directory of <Task>.hdf5, or synthetic:R[:D]"
    )
    p.add_argument("--json", required=True, help="output JSON path")
    p.add_argument("--markdown", default=None, help="Markdown table (default: JSON path .md)")
    p.add_argument("--device", default="cpu")
    p.add_argument("--batch-size", type=positive_int, default=32)
    p.add_argument("--timing-repeats", type=positive_int, default=20)
    held_out = p.add_mutually_exclusive_group()
    held_out.add_argument(
        "--test-data",
        type=data_spec,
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
    p.add_argument("--max-demos", type=positive_int, default=None, help="cap samples per split")
    p.add_argument(
        "--curve-samples",
        type=positive_int,
        default=60,
        help="in-domain samples (every k-th, all tasks kept) for the speed-quality curve",
    )
    p.add_argument(
        "--resamples",
        type=positive_int,
        default=10_000,
        help="bootstrap resamples of the paired ADEs",
    )
    p.add_argument("--no-curve", action="store_true", help="skip the speed-quality curve")
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--threads", type=positive_int, default=None, help="torch CPU threads")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import torch

    from faf_sim.agents.flow.config import check_comparable, load_config
    from faf_sim.agents.flow.dataset import check_disjoint_seeds
    from faf_sim.agents.flow.evaluate import data_mujoco, evaluate_runs
    from faf_sim.agents.flow.synthetic_data import resolve_data_dir
    from faf_sim.eval.flow_metrics import scored_splits
    from faf_sim.eval.flow_report import report_markdown
    from faf_sim.eval.speed_quality_plot import save_speed_quality

    runs = [r.strip() for r in args.runs.split(",") if r.strip()]
    if not runs:
        raise UserError(
            f"--runs {args.runs!r} names no run directory; e.g. --runs runs/faf,runs/fm"
        )
    for run in runs:
        require_run_dir(run)
    check_device(args.device)
    out = output_file(args.json, "--json")
    output_file(args.markdown or out.with_suffix(".md"), "--markdown")
    data_dir = resolve_data_dir(args.data)
    require_demo_dir(data_dir, "--data", need_mask=True)
    test_dir = resolve_data_dir(args.test_data) if args.test_data else None
    if test_dir is not None:
        require_demo_dir(test_dir, "--test-data", need_mask=False)
    if test_dir is not None:
        try:  # a test demo of a training seed is the same scene: not held out
            check_disjoint_seeds(data_dir, test_dir)
        except ValueError as err:
            raise UserError(str(err)) from None
    configs = {run: load_config(Path(run) / "config.json") for run in runs}
    try:  # runs scored on other samples (held-out tasks, horizon) cannot share the table
        check_comparable(configs)
    except ValueError as err:
        raise UserError(str(err)) from None
    with warnings.catch_warnings():  # evaluate_runs checks again and warns then
        warnings.simplefilter("ignore")
        try:
            data_mujoco(runs, data_dir, test_dir)
        except ValueError as err:
            raise UserError(str(err)) from None
    held_out = next(iter(configs.values())).data.zero_shot_tasks
    scored, option = (test_dir, "--test-data") if test_dir else (data_dir, "--data")
    for split in scored_splits(held_out):  # in_domain alone for runs that hold out no task
        split = "valid" if args.validation and split == "in_domain" else split
        check_split_samples(scored, split, held_out, option, bool(test_dir))
    for run in runs:
        require_checkpoint(run)
    if args.threads:
        torch.set_num_threads(args.threads)
    results = evaluate_runs(
        runs,
        data_dir,
        device=args.device,
        batch_size=args.batch_size,
        timing_repeats=args.timing_repeats,
        curve=not args.no_curve,
        max_demos=args.max_demos,
        seed=args.seed,
        test_dir=test_dir,
        curve_max_samples=args.curve_samples,
        resamples=args.resamples,
        validation=args.validation,
    )
    results["meta"]["command"] = "faf-sim " + shlex.join(sys.argv[1:])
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


def check_split_samples(data_dir, split: str, zero_shot_tasks, option: str, test_set=False):
    """UserError if `split` (train, valid, in_domain, zero_shot) of `data_dir` holds no sample
    for runs that hold out `zero_shot_tasks`; `test_set`: `data_dir` holds test demos only."""
    import h5py

    from faf_sim.agents.flow.dataset import split_demo_names, task_files

    for task, path in task_files(data_dir).items():
        with h5py.File(path, "r") as f:
            if split_demo_names(f, split, task in zero_shot_tasks, test_set):
                return
    held = ", ".join(zero_shot_tasks) or "none"
    why = {
        "zero_shot": f"none of its tasks is held out by the runs ({held})",
        "train": f"all its tasks are held out by the runs ({held})",
        "in_domain": (
            f"none of its tasks is a training task of the runs (they hold out {held})"
            if test_set
            else "its training tasks have no held-out demos (mask/test)"
        ),
        "valid": "its training tasks have no validation demos (mask/valid)",
    }[split]
    raise UserError(f"{option} {data_dir}: has no {split} samples: {why}")
