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
    widths = [max(len(line[i]) for line in [header, *body]) for i in range(len(header))]

    def fmt(cells: list[str]) -> str:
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
