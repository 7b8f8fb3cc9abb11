"""`faf-sim eval-table`: merge `faf-sim eval` reports into one table (the paper's Table 3 layout).

Reports of the same policy (shards, or runs over different task sets) are merged episode by
episode (faf_sim.eval.success_stats.merge_reports; a (task, seed) may appear once); each policy
becomes one row. Writes the merged JSON (one entry per policy, with the source reports' commits
and command lines) and a Markdown table with and without Wilson 95% intervals.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "eval-table", help="merge `faf-sim eval` JSON reports into one success table"
    )
    parser.add_argument("reports", nargs="+", help="JSON reports written by `faf-sim eval`")
    parser.add_argument("--json", required=True, help="merged JSON output path")
    parser.add_argument("--markdown", help="Markdown output path (default: JSON path .md)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from faf_sim.eval.success_stats import merge_reports
    from faf_sim.eval.tables import success_table

    by_policy: dict[str, list[dict]] = {}
    for path in args.reports:
        try:
            report = json.loads(Path(path).read_text())
        except (OSError, json.JSONDecodeError) as err:
            print(f"faf-sim eval-table: cannot read {path}: {err}", file=sys.stderr)
            return 2
        if "policy" not in report or "episodes" not in report:
            print(f"faf-sim eval-table: {path} is not a `faf-sim eval` report", file=sys.stderr)
            return 2
        report["_path"] = path
        by_policy.setdefault(report["policy"], []).append(report)
    merged = {}
    for policy, reports in by_policy.items():
        try:
            merged[policy] = merge_reports(reports)
        except ValueError as err:
            print(f"faf-sim eval-table: {policy}: {err}", file=sys.stderr)
            return 2
        merged[policy]["sources"] = [
            {
                "path": r["_path"],
                "git_commit": r.get("git_commit"),
                "command_line": r.get("command_line"),
                "tasks": list(r["tasks"]),
            }
            for r in reports
        ]
    out = Path(args.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"policies": merged}, indent=2) + "\n")
    table = success_table(merged)
    markdown = "\n".join(
        [
            "Success rates [%]",
            "",
            table,
            "",
            "Wilson 95% intervals:",
            "",
            success_table(merged, show_ci=True),
            "",
        ]
    )
    Path(args.markdown or out.with_suffix(".md")).write_text(markdown)
    print(table)
    return 0
