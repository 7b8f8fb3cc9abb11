"""`faf-sim flow-report`: the Markdown report of a saved eval-flow JSON, written again.

For a JSON from before a change of the report's layout, or a table to paste: the numbers are
the JSON's, nothing is evaluated.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from faf_sim.commands.errors import UserError, output_file, read_json


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "flow-report",
        help="Markdown report of a saved eval-flow JSON",
        description="Writes the eval-flow Markdown (tables per region, paired differences, "
        "per-task ADE, speed-quality) from its JSON, without evaluating anything.",
    )
    p.add_argument("json", help="an eval-flow JSON")
    p.add_argument("--markdown", default=None, help="output (default: the JSON path .md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from faf_sim.eval.flow_report import report_markdown

    path = Path(args.json)
    results = read_json(path)
    if not isinstance(results, dict) or "methods" not in results:
        raise UserError(
            f"{path}: is not an eval-flow JSON (no 'methods'); give the --json of faf-sim eval-flow"
        )
    out = output_file(args.markdown or path.with_suffix(".md"), "--markdown")
    markdown = report_markdown(results)
    out.write_text(markdown)
    print(markdown)
    return 0
