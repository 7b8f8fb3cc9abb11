"""`faf-sim bench`: simulation speed (scripts/bench_sim.py)."""

from __future__ import annotations

from faf_sim.commands.errors import positive_int


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "bench", help="control steps/s of ReachTarget, state-only and with two 128 px cameras"
    )
    parser.add_argument("--steps", type=positive_int, default=200, help="control steps per run")
    parser.add_argument(
        "--runs", type=positive_int, default=5, help="runs per mode (median printed)"
    )
    parser.set_defaults(func=run)


def run(args) -> int:
    from faf_sim.eval.bench_sim import main

    main(["--steps", str(args.steps), "--runs", str(args.runs)])
    return 0
