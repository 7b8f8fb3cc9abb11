"""The `faf-sim` command line: one subcommand per module in `faf_sim.commands`.

Each command module defines `register(subparsers)`, which adds its parser and sets
`func=<callable(args) -> int>`. Command modules import heavy dependencies (torch, rendering)
inside their run functions, so `faf-sim --help` stays fast and torch-free.

A user's mistake ends in `faf-sim <command>: error: <message>` on stderr and exit status 2:
argparse's own errors and the `type=` checks of `faf_sim.commands.errors` as argparse prints
them (after the usage), and a `faf_sim.commands.errors.UserError` raised by a command as that
one line alone. Any other exception is a bug of faf-sim and keeps its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

import faf_sim
from faf_sim.commands.errors import UserError

# Module names under faf_sim.commands, in the order `--help` lists them.
COMMAND_MODULES = (
    "bench",
    "eval",
    "eval_table",
    "collect",
    "show",
    "train_flow",
    "eval_flow",
    "bench_flow",
    "show_flow",
    "flow_report",
    "train_policy",
    "bench_policy",
    "bench_train",
    "show_loss",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="faf-sim",
        description="faf-sim: flow-based mobile manipulation with an HSR-like robot in MuJoCo.",
    )
    parser.add_argument("--version", action="version", version=f"faf-sim {faf_sim.__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"faf_sim.commands.{name}")
        except ModuleNotFoundError as err:
            if err.name == f"faf_sim.commands.{name}":
                continue  # command not built yet
            raise
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except UserError as err:
        print(f"faf-sim {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
