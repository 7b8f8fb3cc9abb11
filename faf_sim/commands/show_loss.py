"""`faf-sim show-loss`: training runs' loss logs against the step, as a PNG."""

from __future__ import annotations

import argparse
from pathlib import Path

from faf_sim.commands.errors import UserError, non_negative_int, output_file, positive_int


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "show-loss",
        help="draw training runs' loss against the step as a PNG",
        description="One line per run: its loss.csv (train-flow and train-policy write it "
        "as they train, so a running run can be drawn) on a log scale against the step.",
    )
    p.add_argument(
        "--runs",
        required=True,
        help="comma list of run directories or loss.csv files (committed run records too)",
    )
    p.add_argument("--labels", default="", help="comma list, one per run (default: its folder)")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument(
        "--smooth", type=positive_int, default=10, help="running mean over this many log rows"
    )
    p.add_argument(
        "--from-step",
        type=non_negative_int,
        default=0,
        metavar="STEP",
        help="draw the rows from STEP on (a closer look at a run's late steps)",
    )
    p.set_defaults(func=run)


def loss_log_path(text: str) -> Path:
    """The loss.csv that `text` (a run directory or the file itself) names."""
    path = Path(text)
    log = path / "loss.csv" if path.is_dir() else path
    if not log.is_file():
        what = "has no loss.csv" if path.is_dir() else "no such run directory or loss.csv"
        raise UserError(f"--runs {text}: {what}")
    return log


def run(args: argparse.Namespace) -> int:
    from faf_sim.eval.loss_plot import read_loss_log, save_loss

    names = [r.strip() for r in args.runs.split(",") if r.strip()]
    if not names:
        raise UserError(f"--runs {args.runs!r} names no run; e.g. --runs runs/faf,runs/fm")
    labels = [s.strip() for s in args.labels.split(",")] if args.labels else []
    if labels and len(labels) != len(names):
        raise UserError(f"--labels gives {len(labels)} labels for {len(names)} runs")
    out = output_file(args.out, "--out")
    logs = {}
    for i, name in enumerate(names):
        path = loss_log_path(name)
        label = labels[i] if labels else (path.parent.name or name)
        if label in logs:
            raise UserError(f"two runs are labelled {label!r}: name them with --labels")
        try:
            rows = read_loss_log(path)
        except ValueError as err:
            raise UserError(f"--runs {name}: {err}") from None
        logs[label] = rows  # save_loss drops the rows before --from-step
        if not any(step >= args.from_step for step, _ in rows):
            raise UserError(f"--runs {name}: has no rows from --from-step {args.from_step} on")
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        save_loss(logs, out, args.smooth, args.from_step)
    except ValueError as err:
        raise UserError(str(err)) from None
    print(f"wrote {out}")
    return 0
