"""`faf-sim bench-train`: s per policy training step in float32, in bfloat16 autocast, and in
bfloat16 autocast with the DiT trunk in float32 (train --precision bf16-encoders)."""

from __future__ import annotations

import argparse
import json

from faf_sim.commands.errors import UserError, check_device, non_negative_int, positive_int


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "bench-train",
        help="training speed of the policy in each --precision (fp32, bf16, bf16-encoders)",
        description='Prints one JSON line {"fp32_step_s", "bf16_step_s", "bf16_encoders_step_s", '
        '"bf16_over_fp32", "bf16_encoders_over_fp32", ...}: median seconds per optimizer step '
        "of the preset's policy at its batch (random data), the precisions alternating step by "
        "step, and whether this CPU has AVX512-BF16 (without it bfloat16 is emulated: "
        "--precision bf16 is then slower).",
    )
    p.add_argument("--preset", choices=("cpu", "paper", "tiny"), default="cpu", help="tiny: tests")
    p.add_argument("--cond", choices=("flow", "goal", "lang"), default="flow")
    p.add_argument(
        "--image-size", type=positive_int, default=None, help="default: the preset's [px]"
    )
    p.add_argument("--batch-size", type=positive_int, default=None, help="default: the preset's")
    p.add_argument("--repeats", type=positive_int, default=10)
    p.add_argument("--warmup", type=non_negative_int, default=2)
    p.add_argument("--threads", type=positive_int, default=None, help="torch CPU threads")
    p.add_argument("--device", default="cpu", help="cpu, or a GPU (cuda): then also peak memory")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import torch

    from faf_sim.agents.policy.benchmark import train_step_benchmark

    check_device(args.device)
    if args.threads:
        torch.set_num_threads(args.threads)
    try:
        result = train_step_benchmark(
            args.preset,
            args.cond,
            args.repeats,
            args.warmup,
            args.image_size,
            args.batch_size,
            args.device,
        )
    except ValueError as err:  # bf16 below its minimum image size
        raise UserError(str(err)) from None
    print(json.dumps({k: round(v, 3) if isinstance(v, float) else v for k, v in result.items()}))
    return 0
