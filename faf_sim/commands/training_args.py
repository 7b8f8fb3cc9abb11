"""The options and checks that `train-flow` and `train-policy` share: optimisation overrides,
the run's device and threads, snapshots and the progress bar (one training loop,
agents/common/train.py, runs both)."""

from __future__ import annotations

import argparse
import sys

from faf_sim.agents.common.divergence import DEFAULT_FACTOR, DEFAULT_WINDOW
from faf_sim.commands.errors import (
    UserError,
    existing_file,
    non_negative_int,
    positive_float,
    positive_int,
    positive_int_list,
)

# option dest -> the TrainConfig field it overrides
TRAIN_OVERRIDES = (
    "steps", "batch_size", "lr", "warmup_steps", "seed", "num_workers", "shift_px", "precision",
)  # fmt: skip


def add_training_arguments(p: argparse.ArgumentParser, snapshot_help: str) -> None:
    """--steps, --batch-size, --lr, --warmup-steps, --shift-px, --seed, --num-workers,
    --precision, --resnet-weights, --device, --threads, --snapshot-steps, --stop-after,
    --divergence-factor and --no-progress."""
    p.add_argument("--steps", type=positive_int, default=None, help="override the preset's steps")
    p.add_argument(
        "--batch-size", type=positive_int, default=None, help="override the global batch"
    )
    p.add_argument(
        "--lr", type=positive_float, default=None, help="override the peak learning rate"
    )
    p.add_argument("--warmup-steps", type=non_negative_int, default=None)
    p.add_argument(
        "--shift-px",
        type=non_negative_int,
        default=None,
        help="random-shift augmentation of the input images [model px]",
    )
    p.add_argument("--seed", type=non_negative_int, default=None)
    p.add_argument("--num-workers", type=non_negative_int, default=None)
    p.add_argument(
        "--precision",
        choices=("fp32", "bf16", "bf16-encoders"),
        default=None,
        help="forward-pass arithmetic (default: the preset's fp32); bf16: bfloat16 autocast "
        "with float32 weights, about 0.67 of fp32's step time on a CPU with AVX512-BF16 "
        "(lscpu: avx512_bf16) or a GPU, slower on a CPU without, and long policy runs broke "
        "late in it; bf16-encoders: the same with the DiT trunk in float32, which kept a long "
        "run from breaking, about 0.75 of fp32's step time; eval runs float32 whatever the "
        "training ran. Given on a resume, the run goes on in this arithmetic (e.g. fp32 after "
        "a bf16 run diverged; loss.csv's precision column says which)",
    )
    p.add_argument(
        "--resnet-weights",
        type=existing_file,
        default=None,
        help="local ResNet-18 state dict to load",
    )
    p.add_argument("--device", default=None, help="default: cuda if available, else cpu")
    p.add_argument("--threads", type=positive_int, default=None, help="torch CPU threads")
    p.add_argument(
        "--snapshot-steps",
        type=positive_int_list,
        default=(),
        help="comma list of steps at which to keep the run as it is then, in OUT/snapshots/ "
        f"({snapshot_help})",
    )
    p.add_argument(
        "--stop-after",
        type=positive_int,
        default=None,
        metavar="STEP",
        help="end this call at STEP of the run's --steps, checkpointed; the learning-rate "
        "schedule stays that of --steps, and a rerun without it (or with a later STEP) goes on "
        "where it stopped, as the uninterrupted run would",
    )
    p.add_argument(
        "--divergence-factor",
        type=divergence_factor,
        default=DEFAULT_FACTOR,
        metavar="F",
        help="stop the run, its checkpoint kept from before, once the logged loss smoothed over "
        f"{DEFAULT_WINDOW} steps is F times its lowest (default {DEFAULT_FACTOR:g}; committed "
        "healthy runs stay below 1.07); 0: never",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def divergence_factor(text: str) -> float:
    """argparse type of --divergence-factor: 0 (off) or a number above 1."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value == 0 or value > 1):
        raise argparse.ArgumentTypeError(f"expected 0 (off) or a number above 1, got {text}")
    return value


def stopped_by_divergence(command: str, err: Exception) -> int:
    """Print why a training run stopped (TrainingDiverged) and return the exit status, 1."""
    print(f"faf-sim {command}: stopped: {err}", file=sys.stderr)
    return 1


def train_overrides(args: argparse.Namespace) -> dict:
    """The TrainConfig fields the options set (None: the preset's)."""
    return {name: getattr(args, name) for name in TRAIN_OVERRIDES}


def check_step_options(args: argparse.Namespace, steps: int) -> None:
    """UserError for --snapshot-steps outside 1..steps−1 (the last step is the run itself) and
    a --stop-after beyond the run's steps."""
    outside = [s for s in args.snapshot_steps if s >= steps]
    if outside:
        raise UserError(
            f"--snapshot-steps {','.join(map(str, outside))}: not in 1..{steps - 1} (step "
            f"{steps}, the last, is the run itself)"
        )
    if args.stop_after is not None and args.stop_after > steps:
        raise UserError(f"--stop-after {args.stop_after}: beyond the run's {steps} steps")


def summary_line(what: str, summary: dict) -> str:
    """The last line of train-flow / train-policy: the step reached and the last batch's loss,
    or, for a run that had reached its steps before this call, that nothing was trained."""
    steps = summary.get("steps", summary["step"])  # the schedule's; more after --stop-after
    of_steps = f" of {steps}" if summary["step"] < steps else ""
    if not summary["steps_run"]:
        return f"{what}: trained to step {summary['step']}{of_steps} already, nothing left to train"
    line = f"trained {what} to step {summary['step']}, last loss {summary['loss']:.5f}"
    if of_steps:  # --stop-after
        line += (
            f"; stopped at step {summary['step']}{of_steps}, rerun without --stop-after to go on"
        )
    return line
