"""`faf-sim bench-policy`: median ms per policy call at batch 1, beside faf's ms per flow."""

from __future__ import annotations

import argparse
import json

from faf_sim.commands.errors import check_device, non_negative_int, positive_int


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "bench-policy",
        help="inference speed of the policy at batch 1 (untrained weights)",
        description='Prints one JSON line {"policy_ms", "observation_ms", "trunk_call_ms", '
        '"ode_steps", ..., "faf_flow_ms"}: median ms at batch 1 after warm-up of a policy call '
        "(the cameras and state encoded once, then ode_steps trunk calls), its parts, and of "
        "one Flow as Flow flow in the same process as the baseline.",
    )
    p.add_argument("--preset", choices=("cpu", "paper", "tiny"), default="cpu", help="tiny: tests")
    p.add_argument("--ode-steps", type=positive_int, default=None, help="default: the preset's")
    p.add_argument("--repeats", type=positive_int, default=20)
    p.add_argument("--warmup", type=non_negative_int, default=3)
    p.add_argument("--threads", type=positive_int, default=None, help="torch CPU threads")
    p.add_argument("--device", default="cpu", help="cpu, or a GPU: cuda")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import torch

    from faf_sim.agents.policy.benchmark import benchmark

    check_device(args.device)
    if args.threads:
        torch.set_num_threads(args.threads)
    result = benchmark(args.preset, args.repeats, args.warmup, args.ode_steps, args.device)
    print(json.dumps({k: round(v, 3) if isinstance(v, float) else v for k, v in result.items()}))
    return 0
