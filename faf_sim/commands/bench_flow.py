"""`faf-sim bench-flow`: median ms per flow at batch 1 for faf, fm and diffusion (one JSON line)."""

from __future__ import annotations

import argparse
import json

from faf_sim.commands.errors import check_device, non_negative_int, positive_int


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "bench-flow",
        help="inference speed of the flow models at batch 1 (untrained weights)",
        description='Prints one JSON line {"faf_ms", "fm_ms", "diffusion_ms"}: median ms '
        "per flow at batch 1 after warm-up, the three methods on the same trunk, one process.",
    )
    p.add_argument("--preset", choices=("cpu", "paper", "tiny"), default="cpu", help="tiny: tests")
    p.add_argument("--device", default="cpu")
    p.add_argument("--repeats", type=positive_int, default=20)
    p.add_argument("--warmup", type=non_negative_int, default=3)
    p.add_argument("--threads", type=positive_int, default=None, help="torch CPU threads")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import torch

    from faf_sim.agents.flow.config import preset
    from faf_sim.agents.flow.evaluate import benchmark

    check_device(args.device)
    if args.threads:
        torch.set_num_threads(args.threads)
    result = benchmark(preset(args.preset), args.device, args.repeats, args.warmup)
    print(json.dumps({key: round(val, 3) for key, val in result.items()}))
    return 0
