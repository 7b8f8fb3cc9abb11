"""Success-rate tables in the layout of the paper's Table 3: one row per policy or method, one
column per task, then Avg.; rates in %. Markdown whose columns are padded, so the same text
reads well in a terminal.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

# The paper's Table 3 column order (easiest to hardest for the oracle).
PAPER_TASK_ORDER = (
    "PushBinIntoShelf",
    "PushChair",
    "CloseDrawer",
    "CloseBox",
    "TakeTowel",
    "BinPicking",
    "PutFruitOnPlate",
    "BussingTable",
    "CloseLaptop",
    "WaterPlant",
    "OpenDrawer",
    "StackCup",
    "StackBlock",
)

MISSING = "-"


def order_tasks(names: Sequence[str]) -> list[str]:
    """The paper's order for its tasks, then any others in the order given."""
    names = list(dict.fromkeys(names))
    paper = [n for n in PAPER_TASK_ORDER if n in names]
    return paper + [n for n in names if n not in PAPER_TASK_ORDER]


def _cell(entry: Mapping[str, Any] | None, show_ci: bool) -> str:
    if entry is None:
        return MISSING
    text = f"{100 * entry['success_rate']:.0f}"
    if show_ci and "ci95" in entry:
        lo, hi = entry["ci95"]
        text += f" ({100 * lo:.0f}-{100 * hi:.0f})"
    return text


def success_table(
    rows: Mapping[str, Mapping[str, Any]],
    tasks: Sequence[str] | None = None,
    show_ci: bool = False,
) -> str:
    """Markdown table of several methods side by side.

    rows: method name -> report with "tasks": {name: {"success_rate": fraction, "ci95": [lo,
    hi]}} (the JSON of `faf-sim eval`). tasks: the columns (default: every task of any row,
    in the paper's order). A method without a task gets "-"; its Avg. is the mean over the
    columns it has. show_ci adds the Wilson 95% interval to each cell.
    """
    if tasks is None:
        tasks = order_tasks([name for report in rows.values() for name in report["tasks"]])
    header = ["Method [%]", *tasks, "Avg."]
    body = []
    for method, report in rows.items():
        entries = [report["tasks"].get(name) for name in tasks]
        rates = [e["success_rate"] for e in entries if e is not None]
        avg = f"{100 * sum(rates) / len(rates):.0f}" if rates else MISSING
        body.append([method, *(_cell(e, show_ci) for e in entries), avg])
    return markdown_table(header, body)


def markdown_table(header: Sequence[str], body: Sequence[Sequence[str]]) -> str:
    """Markdown of `body` under `header`, padded: the first column left-aligned, the others
    right-aligned."""
    widths = [max(len(line[i]) for line in [header, *body]) for i in range(len(header))]

    def fmt(cells: Sequence[str]) -> str:
        padded = [
            c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths))
        ]
        return "| " + " | ".join(padded) + " |"

    rule = (
        "|"
        + "|".join("-" * (w + 1) + ":" if i else ":" + "-" * (w + 1) for i, w in enumerate(widths))
        + "|"
    )
    return "\n".join([fmt(header), rule, *(fmt(line) for line in body)])


def _pct(fraction: float | None, digits: int = 0) -> str:
    if fraction is None or fraction != fraction:  # None or NaN
        return MISSING
    return f"{100 * fraction:.{digits}f}"


def _ci(ci95: Sequence[float] | None) -> str:
    return MISSING if ci95 is None else f"{100 * ci95[0]:.0f}-{100 * ci95[1]:.0f}"


def _num(value: float | None, digits: int = 1) -> str:
    return MISSING if value is None else f"{value:.{digits}f}"


def pooled_table(rows: Mapping[str, Mapping[str, Any]]) -> str:
    """Each row's Avg. (mean of its task rates) beside its pooled episodes' rate and Wilson
    interval (row["pooled"], success_stats.pooled_summary)."""
    header = ["Row", "Avg. [%]", "pooled", "pooled [%]", "Wilson 95% [%]"]
    body = []
    for name, row in rows.items():
        pooled = row["pooled"]
        body.append(
            [
                name,
                _pct(row["average_success_rate"]),
                f"{pooled['successes']}/{pooled['episodes']}",
                _pct(pooled["success_rate"]),
                _ci(pooled["ci95"]),
            ]
        )
    return markdown_table(header, body)


def lifted_table(rows: Mapping[str, Mapping[str, Any]], task_order: Sequence[str]) -> str | None:
    """Per row, in the tasks that carry an object: of the episodes with a lift record (reports
    from before it have none), those that lifted it (its centre of mass 5 cm or more above
    where reset left it) and those that succeeded, "lifted / recorded (successes)"; None if no
    row has a task with lift records."""
    tasks = [
        t for t in task_order if any("lifted" in row["tasks"].get(t, {}) for row in rows.values())
    ]
    if not tasks:
        return None
    body = []
    for name, row in rows.items():
        cells, lifted, episodes = [], 0, 0
        for task in tasks:
            entry = row["tasks"].get(task, {})
            if "lifted" not in entry:
                cells.append(MISSING)
                continue
            recorded, successes = entry["lift_episodes"], entry["lift_episode_successes"]
            cells.append(f"{entry['lifted']}/{recorded} ({successes})")
            lifted += entry["lifted"]
            episodes += recorded
        cells.append(f"{lifted}/{episodes}" if episodes else MISSING)
        body.append([name, *cells])
    return markdown_table(["Row", *tasks, "all"], body)


def cost_table(costs: Mapping[str, Mapping[str, Any]]) -> str:
    """The conditioning and cost of each row (success_stats.conditioning_cost)."""
    header = [
        "Row",
        "episodes",
        "flow ADE mean [px]",
        "flow ADE median [px]",
        "policy ms/call",
        "flow ms",
        "wall s/episode",
        "raised",
    ]
    body = [
        [
            name,
            str(c["episodes"]),
            _num(c["mean_flow_ade_px"]),
            _num(c["median_flow_ade_px"]),
            _num(c["median_policy_ms"], 0),
            _num(c["median_flow_ms"], 0),
            _num(c["mean_wall_s"]),
            str(c["errors"]),
        ]
        for name, c in costs.items()
    ]
    return markdown_table(header, body)


def ade_tables(ade: Mapping[str, Any]) -> str:
    """Two tables of success_stats.ade_bins: the bins (pooled over rows) and each row's own."""
    bins = [
        [
            b["name"],
            str(b["episodes"]),
            str(b["successes"]),
            _pct(b["success_rate"]),
            _ci(b["ci95"]),
            ", ".join(f"{n} {c['successes']}/{c['episodes']}" for n, c in b["by_row"].items())
            or MISSING,
        ]
        for b in ade["bins"]
    ]
    rows = [
        [
            name,
            str(r["episodes"]),
            _num(r["mean_ade_px"]),
            _num(r["median_ade_px"]),
            _pct(r["success_rate"]),
            _ci(r["ci95"]),
            str(r["no_ade"]),
        ]
        for name, r in ade["rows"].items()
    ]
    return "\n\n".join(
        [
            markdown_table(
                ["ADE bin [px]", "episodes", "successes", "success [%]", "Wilson 95% [%]", "rows"],
                bins,
            ),
            markdown_table(
                [
                    "Row",
                    "ADE episodes",
                    "mean ADE [px]",
                    "median ADE [px]",
                    "success [%]",
                    "Wilson 95% [%]",
                    "no ADE",
                ],
                rows,
            ),
        ]
    )


def curves_table(curves: Mapping[str, Sequence[Mapping[str, Any]]]) -> str:
    """Success against the training step (success_stats.training_curves), a line per row."""
    body = [
        [
            policy,
            point["label"],
            str(point["step"]),
            str(len(point["tasks"])),
            _pct(point["average_success_rate"]),
            f"{point['pooled']['successes']}/{point['pooled']['episodes']}",
            _ci(point["pooled"]["ci95"]),
        ]
        for policy, points in curves.items()
        for point in points
    ]
    header = ["Policy", "Row", "step", "tasks", "Avg. [%]", "pooled", "Wilson 95% [%]"]
    return markdown_table(header, body)


def targets_lines(targets: Sequence[Mapping[str, Any]]) -> list[str]:
    """One Markdown bullet per checked target (success_stats.check_targets), met or missed with
    its numbers; the skipped ones in one last line."""
    lines, skipped = [], []
    for t in targets:
        if t["status"] == "skipped":
            skipped.append(f"{t['target']} ({'; '.join(t['missing'])})")
            continue
        named = {n: n if row == n else f"{n} ({row})" for n, row in t["rows"].items()}
        values = ", ".join(f"{named[n]} {pct:.1f}%" for n, pct in t["values_pct"].items())
        extra = ""
        if "ratio" in t:
            extra = "; ratio " + ("-" if t["ratio"] is None else f"{t['ratio']:.3f}")
        elif "difference_points" in t:
            extra = f"; difference {t['difference_points']:+.1f} points"
        if not t.get("same_tasks", True):
            extra += "; over different tasks"
        steps = t.get("steps") or {}
        if len({s for s in steps.values() if s is not None}) > 1:  # e.g. a 1800-step FaF
            # against a longer-trained Oracle: the ratio then mixes training with flow quality
            at = ", ".join(f"{n} {s}" for n, s in steps.items() if s is not None)
            extra += f"; rows at different training steps ({at})"
        lines.append(f"- {t['target']}: **{t['status']}** ({values}{extra})")
    if skipped:
        lines.append("- not checked, rows missing: " + "; ".join(skipped))
    return lines


def paper_reference_table(rows: Mapping[str, Mapping[str, Any]]) -> str:
    """The paper's Table 3 averages (real robot), a line per method, beside the Avg. of the row
    that stands for it here (success_stats.study_row), if any."""
    from .success_stats import PAPER_TABLE3_AVG_PCT, study_row

    body = []
    for policy, (paper_name, avg_pct) in PAPER_TABLE3_AVG_PCT.items():
        label, _ = study_row(rows, policy)
        here = MISSING if label is None else _pct(rows[label]["average_success_rate"])
        name = f"{paper_name} (paper, real robot)"
        body.append([name, policy, f"{avg_pct:.0f}", label or MISSING, here])
    header = ["Method", "policy here", "paper Avg. [%]", "row here", "Avg. here [%]"]
    return markdown_table(header, body)


def paired_ade_table(comparisons: Sequence[Mapping[str, Any]]) -> str | None:
    """The pairs against the Oracle split by the generated flow's ADE (paired_success.
    paired_by_ade), a line per pair and bin; None if no pair has the split."""
    body = [
        [
            f"{c['a']} vs {c['b']}",
            g["bin"],
            str(g["episodes"]),
            _pct(g["rate_a"]),
            _pct(g["rate_b"]),
            str(g["only_a"]),
            str(g["only_b"]),
            f"{g['p_value']:.3g}",
        ]
        for c in comparisons
        for g in c.get("by_ade") or ()
    ]
    if not body:
        return None
    header = ["A vs B", "A's ADE [px]", "episodes", "A [%]", "B [%]", "A only", "B only", "p"]
    return markdown_table(header, body)


def paired_task_table(
    comparisons: Sequence[Mapping[str, Any]], task_order: Sequence[str]
) -> str | None:
    """The pairs' discordant episodes task by task (paired_success.paired_by_task): a line per
    pair, a column per task, each cell 'A only : B only' ('-' where the rows share no episode
    of the task); None if no pair has the split."""
    with_split = [c for c in comparisons if c.get("by_task")]
    if not with_split:
        return None
    tasks = [t for t in task_order if any(t in c["by_task"] for c in with_split)]
    body = []
    for c in with_split:
        cells = []
        for task in tasks:
            g = c["by_task"].get(task)
            cells.append(MISSING if g is None else f"{g['only_a']} : {g['only_b']}")
        body.append([f"{c['a']} vs {c['b']}", *cells])
    return markdown_table(["A vs B", *tasks], body)


def paired_table(comparisons: Sequence[Mapping[str, Any]]) -> str:
    """The paired comparisons of rows (paired_success.paired_comparisons), a line per pair."""
    body = [
        [
            f"{c['a']} vs {c['b']}",
            str(c["episodes"]),
            _pct(c["rate_a"]),
            _pct(c["rate_b"]),
            f"{c['difference_points']:+.1f}",
            str(c["only_a"]),
            str(c["only_b"]),
            f"{c['p_value']:.3g}",
        ]
        for c in comparisons
    ]
    header = ["A vs B", "episodes", "A [%]", "B [%]", "A - B [points]", "A only", "B only", "p"]
    return markdown_table(header, body)
