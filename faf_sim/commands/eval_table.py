"""`faf-sim eval-table`: merge `faf-sim eval` reports into one table (the paper's Table 3 layout).

Reports of the same policy (shards, or runs over different task sets) are merged episode by
episode (faf_sim.eval.success_stats.merge_reports; a (task, seed) may appear once); each policy
becomes one row. Writes the merged JSON (one entry per policy, with the source reports' commits
and command lines) and a Markdown table with and without Wilson 95% intervals.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from faf_sim.commands.errors import UserError, output_file, read_json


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

    out = output_file(args.json, "--json")
    output_file(args.markdown or out.with_suffix(".md"), "--markdown")
    by_policy: dict[str, list[dict]] = {}
    for path in args.reports:
        report = read_json(path)
        if not isinstance(report, dict) or not {"policy", "tasks", "episodes"} <= set(report):
            raise UserError(
                f"{path}: is not a `faf-sim eval` report (no 'policy', 'tasks' and 'episodes'); "
                "give the --json files of faf-sim eval"
            )
        report["_path"] = path
        by_policy.setdefault(report["policy"], []).append(report)
    merged = {}
    for policy, reports in by_policy.items():
        try:
            merged[policy] = merge_reports(reports)
        except ValueError as err:  # the same episode twice, or reports that cannot be merged
            raise UserError(f"{policy}: {err}") from None
        merged[policy]["sources"] = [
            {
                "path": r["_path"],
                "git_commit": r.get("git_commit"),
                "command_line": r.get("command_line"),
                "tasks": list(r["tasks"]),
            }
            for r in reports
        ]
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
