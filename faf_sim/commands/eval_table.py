"""`faf-sim eval-table`: merge `faf-sim eval` reports into the closed-loop study's report (the
paper's Table 3 layout, its pictures and its targets).

Each row is a `label` of the reports (`faf-sim eval --label`, e.g. oracle@step1000 for a
snapshot; a report without one, older or scripted, is its policy's row). Reports of one label
(shards, or runs over different task sets) are merged episode by episode
(faf_sim.eval.success_stats.merge_reports; a (task, seed) may appear once); reports of one label
from different training steps are refused. `--common-episodes` keeps only the (task, seed)
episodes every row has (a final run evaluated on more seeds than its snapshots); `--reference
LABEL` pairs every other row against that one (a variant against the rows it is compared
with) instead of FaF's, and repeated, against each of them in turn, each pair once. Writes:

- the JSON: `policies` (row name -> merged report with its sources, `pooled` and `cost`),
  `task_order`, `ade_bins`, `curves`, `targets`, `paired`, `paper_reference` and `pictures`;
- the Markdown: the success table with and without Wilson 95% intervals, the Avg. with the
  pooled episodes' interval, the rows paired on their common episodes (differences and exact
  McNemar p-values, faf_sim.eval.paired_success), "Conditioning and cost", success against
  the flow's ADE and against the training step (where there are such rows), "Targets" and the
  paper's Table 3 averages for comparison;
- the pictures (faf_sim.eval.success_plots): success per task (`--png`), success against the
  conditioning flow's ADE (`--ade-png`, where some episode has a generated flow's) and against
  the training step (`--curve-png`, where rows of one policy are at two or more steps).
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from faf_sim.commands.errors import UserError, output_file, read_json


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "eval-table", help="merge `faf-sim eval` JSON reports into one success table"
    )
    parser.add_argument("reports", nargs="+", help="JSON reports written by `faf-sim eval`")
    parser.add_argument("--json", required=True, help="merged JSON output path")
    parser.add_argument("--markdown", help="Markdown output path (default: JSON path .md)")
    parser.add_argument(
        "--png", help="bar chart of success per task and row (default: JSON path .png)"
    )
    parser.add_argument(
        "--ade-png",
        help="success against the conditioning flow's ADE (default: <JSON stem>_ade.png; "
        "written only if some episode has a generated flow's ADE: not for the Oracle's alone)",
    )
    parser.add_argument(
        "--curve-png",
        help="success against the policy's training step (default: <JSON stem>_curve.png; "
        "written only if rows of one policy are at two or more steps)",
    )
    parser.add_argument(
        "--common-episodes",
        action="store_true",
        help="keep only the (task, seed) episodes that every row has, so that rows evaluated "
        "on more seeds (a final run beside its snapshots) are compared on the same episodes",
    )
    parser.add_argument(
        "--reference",
        metavar="LABEL",
        action="append",
        default=[],
        help="the row every other row is paired against (default: FaF's row, else the "
        "Oracle's, else the first): a variant's row against the rows it is compared with; "
        "repeatable: every other row against each named row, each pair once",
    )
    parser.set_defaults(func=run)


def _outputs(args: argparse.Namespace) -> dict[str, Path]:
    """Every output path, checked before anything is read or written."""
    out = output_file(args.json, "--json")
    paths = {
        "--json": out,
        "--markdown": Path(args.markdown or out.with_suffix(".md")),
        "--png": Path(args.png or out.with_suffix(".png")),
        "--ade-png": Path(args.ade_png or out.with_name(out.stem + "_ade.png")),
        "--curve-png": Path(args.curve_png or out.with_name(out.stem + "_curve.png")),
    }
    seen: dict[Path, str] = {}
    for option, path in paths.items():
        output_file(path, option)
        if option.endswith("png") and path.suffix.lower() != ".png":
            raise UserError(f"{option} {path}: is not a .png file name; name a .png file")
        key = Path(os.path.abspath(path))
        if key in seen:
            raise UserError(f"{option} {path}: is the same file as {seen[key]}; name another")
        seen[key] = option
    return paths


def _steps(report: dict) -> tuple:
    runs = report.get("runs") or {}
    return tuple((runs.get(kind) or {}).get("step") for kind in ("policy", "flow"))


def _read_rows(paths: list[str]) -> dict[str, list[dict]]:
    by_label: dict[str, list[dict]] = {}
    for path in paths:
        report = read_json(path)
        if not isinstance(report, dict) or not {"policy", "tasks", "episodes"} <= set(report):
            raise UserError(
                f"{path}: is not a `faf-sim eval` report (no 'policy', 'tasks' and 'episodes'); "
                "give the --json files of faf-sim eval"
            )
        if not report["episodes"]:
            raise UserError(f"{path}: holds no episodes; give a report of a finished eval")
        report["_path"] = path
        label = report.get("label") or report["policy"]
        for other in by_label.get(label, []):
            if _steps(other) != _steps(report):
                raise UserError(
                    f"{label}: {other['_path']} and {path} are of different training steps "
                    f"(policy, flow: {_steps(other)} and {_steps(report)}); give each its own "
                    "row: faf-sim eval --label (or a 'label' in the report)"
                )
        by_label.setdefault(label, []).append(report)
    return by_label


def _keep_common_episodes(rows: dict[str, list[dict]]) -> None:
    """Drop, in place, every episode whose (task, seed) some row lacks, and the tasks left
    without episodes; UserError if the rows share no episode."""

    def keys(reports):
        return {(e["task"], e["seed"]) for r in reports for e in r["episodes"]}

    common = set.intersection(*(keys(reports) for reports in rows.values()))
    if not common:
        raise UserError(
            "--common-episodes: the rows (" + ", ".join(rows) + ") share no (task, seed); "
            "evaluate them on common seeds or leave the option out"
        )
    tasks = {task for task, _ in common}
    for reports in rows.values():
        for r in reports:
            # the summaries in r["tasks"] are recomputed from the episodes when rows merge
            r["episodes"] = [e for e in r["episodes"] if (e["task"], e["seed"]) in common]
            r["tasks"] = {t: v for t, v in r["tasks"].items() if t in tasks}
        reports[:] = [r for r in reports if r["episodes"]]


def run(args: argparse.Namespace) -> int:
    from faf_sim.eval import success_plots as plots
    from faf_sim.eval import success_stats as stats
    from faf_sim.eval import tables
    from faf_sim.eval.paired_success import paired_comparisons

    outputs = _outputs(args)
    rows = _read_rows(args.reports)
    for reference in args.reference:
        if reference not in rows:
            raise UserError(
                f"--reference {reference}: no such row; the rows are " + ", ".join(rows)
            )
    if args.common_episodes:
        _keep_common_episodes(rows)
    merged = {}
    for label, reports in rows.items():
        try:
            row = stats.merge_reports(reports)
        except ValueError as err:  # the same episode twice, or reports that cannot be merged
            raise UserError(f"{label}: {err}") from None
        row["label"] = label
        row["runs"] = reports[0].get("runs")
        row["pooled"] = stats.pooled_summary(row["tasks"].values())
        row["cost"] = stats.conditioning_cost(row["episodes"])
        row["sources"] = [
            {
                "path": r["_path"],
                "label": r.get("label"),
                "git_commit": r.get("git_commit"),
                "command_line": r.get("command_line"),
                "tasks": list(r["tasks"]),
            }
            for r in reports
        ]
        merged[label] = row
    task_order = tables.order_tasks([name for row in merged.values() for name in row["tasks"]])
    try:
        ade = stats.ade_bins({label: row["episodes"] for label, row in merged.items()})
    except ValueError as err:  # a negative ADE: not a report of faf-sim eval
        raise UserError(str(err)) from None
    # The picture shows how good a flow must be: with the reference flows alone (the Oracle's,
    # at 0 px but for float rounding) it would be a single bar, so it needs another row's flows
    ade_picture = bool(ade) and any(merged[n]["policy"] != "oracle" for n in ade["rows"])
    curves = stats.training_curves(merged)
    targets = stats.check_targets(merged)
    paired = paired_comparisons(merged, args.reference)
    pictures = {
        "png": str(outputs["--png"]),
        "ade_png": str(outputs["--ade-png"]) if ade_picture else None,
        "curve_png": str(outputs["--curve-png"]) if curves else None,
    }
    markdown = _markdown(
        merged, task_order, ade, curves, targets, paired, outputs, ade_picture, args.reference
    )

    out = outputs["--json"]
    out.parent.mkdir(parents=True, exist_ok=True)
    result = {
        "policies": merged,
        "task_order": task_order,
        "ade_bins": ade,
        "curves": curves,
        "targets": targets,
        "paired": paired,
        "paper_reference": {
            policy: {"paper_name": name, "average_success_rate": pct / 100, "real_robot": True}
            for policy, (name, pct) in stats.PAPER_TABLE3_AVG_PCT.items()
        },
        "pictures": pictures,
    }
    out.write_text(json.dumps(result, indent=2) + "\n")
    colors = plots.row_colors(merged)
    for key in pictures.values():
        if key:
            Path(key).parent.mkdir(parents=True, exist_ok=True)
    plots.save_success_bars(merged, task_order, outputs["--png"], colors)
    if ade_picture:
        plots.save_ade(ade, colors, outputs["--ade-png"])
    if curves:
        plots.save_curve(curves, colors, outputs["--curve-png"])
    outputs["--markdown"].parent.mkdir(parents=True, exist_ok=True)
    outputs["--markdown"].write_text(markdown)

    print(markdown.split("\nPictures:")[0].rstrip())
    written = [out, outputs["--markdown"], *(Path(p) for p in pictures.values() if p)]
    print("\nwrote " + ", ".join(str(p) for p in written))
    if args.ade_png and not ade_picture:
        why = "only reference flows (0 px)" if ade else "no episode has a flow ADE"
        print(f"--ade-png {args.ade_png} not written: {why}")
    if args.curve_png and not curves:
        print(f"--curve-png {args.curve_png} not written: no policy has rows at two steps")
    return 0


def _pairs_sentence(references) -> str:
    """Which rows the paired table sets against which (study_pairs)."""
    against = "FaF's (else the Oracle's, else the first)"
    if references:
        against = " and ".join(references) + " (--reference; in turn, each pair once)"
    return f"Each row against {against}, and diffusion against DP-Goal."


def _markdown(
    merged, task_order, ade, curves, targets, paired, outputs, ade_picture, references=()
) -> str:
    from faf_sim.eval import success_stats as stats
    from faf_sim.eval import tables

    def link(option: str) -> str:
        return os.path.relpath(outputs[option], outputs["--markdown"].parent)

    lines = [
        "Success rates [%]",
        "",
        tables.success_table(merged, task_order),
        "",
        "Wilson 95% intervals:",
        "",
        tables.success_table(merged, task_order, show_ci=True),
        "",
        "Avg. (mean of the task rates) and the Wilson 95% interval of the row's episodes pooled "
        "(the whisker of the Avg. bar in the picture; with the same episodes per task the "
        "pooled rate is the Avg.):",
        "",
        tables.pooled_table(merged),
        "",
    ]
    if paired:
        lines += [
            "### Paired on the same episodes",
            "",
            "Two rows on the (task, seed) episodes both have: their rates there, the "
            "difference, the episodes only one of them solved, and the exact McNemar p-value "
            "(a two-sided sign test on those discordant episodes: how likely so uneven a split "
            "is if neither row were better). " + _pairs_sentence(references),
            "",
            tables.paired_table(paired),
            "",
        ]
        by_task = tables.paired_task_table(paired, task_order)
        if by_task:
            lines += [
                "The same pairs task by task: the episodes only A solved : only B solved. "
                "Is a difference one task's, or spread over all of them?",
                "",
                by_task,
                "",
            ]
        by_ade = tables.paired_ade_table(paired)
        if by_ade:
            lines += [
                "Against the Oracle, split by the ADE of the generated flow in each episode "
                "(px of 256; no ADE: no flow point on the EE at frame 0): does the flow lose "
                "where it misses, or also where it is close?",
                "",
                by_ade,
                "",
            ]
    lifted = tables.lifted_table(merged, task_order)
    if lifted:
        lines += [
            "### Carried objects lifted",
            "",
            f"In the tasks that carry an object: episodes whose object rose "
            f"{100 * stats.LIFTED_M:g} cm or more above "
            "where reset left it, of the episodes with a lift record (evals from before it have "
            "none), with their successes in brackets (physical state: did a failed episode pick "
            "the object up at all?).",
            "",
            lifted,
            "",
        ]
    lines += [
        "### Conditioning and cost",
        "",
        "Flow ADE: the conditioning flow against the reference flow, exact EE region, px of a "
        "256 px image (0 for the oracle; - where no flow conditions the policy); policy ms: the "
        "median over episodes of each episode's median ms per policy call; flow ms: median ms "
        "to generate a flow; raised: episodes that raised (counted as failures).",
        "",
        tables.cost_table({label: row["cost"] for label, row in merged.items()}),
        "",
    ]
    if ade:
        lines += [
            "### Success against the conditioning flow's ADE",
            "",
            f"The {ade['episodes']} episodes with a flow ADE, of every row, pooled into bins "
            "[lo, hi) px (of 256); Wilson 95% intervals. Below, each row on its own.",
            "",
            tables.ade_tables(ade),
            "",
        ]
    if curves:
        lines += [
            "### Success against the training step",
            "",
            "Avg. (mean of the task rates) per row of a policy at two or more steps of its "
            "run; Wilson 95% interval of the row's pooled episodes.",
            "",
            tables.curves_table(curves),
            "",
        ]
        if any(len({tuple(p["tasks"]) for p in points}) > 1 for points in curves.values()):
            lines += ["Rows of one curve cover different tasks: compare their Avg. with care.", ""]
    lines += [
        "### Targets",
        "",
        "The closed-loop study's targets on the rows' Avg. (the row labelled faf, oracle, ..., "
        "else the policy's only row, else its row at the latest step):",
        "",
        *tables.targets_lines(targets),
        "",
        "### The paper's Table 3 (real robot), for comparison",
        "",
        "The paper's real-robot averages over its 13 tasks, not computed here; beside them the "
        "Avg. of the row that stands for the method in this table.",
        "",
        tables.paper_reference_table(merged),
        "",
        "Pictures: " + f"success per task ![success]({link('--png')})",
    ]
    if ade_picture:
        lines.append(f"success against the flow's ADE ![ade]({link('--ade-png')})")
    if curves:
        lines.append(f"success against the training step ![curve]({link('--curve-png')})")
    return "\n".join(lines) + "\n"
