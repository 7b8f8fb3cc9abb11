"""The grasp table of the closed-loop studies' READMEs from scripts/grasp_diagnosis.py's JSONs.

One column per JSON (`LABEL=PATH`), one row per measure, over all the episodes of its tasks:
how many close the hand, how far from the object (horizontally) the first close is, how many
lift the object 5 cm or more, how many leave it off the table or pressed 1 cm into a
surface, how near the open hand came to the object before its first close, in the episodes
that never close and in those that do (JSONs that measured them), how many succeed.

    python scripts/grasp_table.py "30 demos=results/.../grasp_demos30.json" \
        "90 demos=results/.../grasp_demos90.json"
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from faf_sim.eval.success_stats import LIFTED_M  # eval-table's "lifted" threshold

LIFT_CM = 100 * LIFTED_M
NEAR_CM = 2.0
FELL_CM = 20.0  # grasp_diagnosis.py's
DEEP_MM = 15.0  # the experts' deepest contact in these tasks: 11 mm (BinPicking)


def column(report: dict) -> dict:
    episodes = [e for per_task in report["tasks"].values() for e in per_task]
    closes = [e for e in episodes if e["close_step"] is not None]

    def median(values, digits=1):
        return f"{statistics.median(values):.{digits}f}" if values else "-"

    row = {
        "episodes": str(len(episodes)),
        "episodes with a close command": str(len(closes)),
        "median horizontal offset of the grasp site from the object at the first close [cm]": (
            median([e["close_dxy_cm"] for e in closes])
        ),
        "median horizontal offset of the commanded target from the object at the first close "
        "[cm]": median([e["target_dxy_cm"] for e in closes if e.get("target_dxy_cm") is not None]),
        f"first close within {NEAR_CM:.0f} cm horizontally": str(
            sum(e["close_dxy_cm"] <= NEAR_CM for e in closes)
        ),
        "median step of the first close": median([e["close_step"] for e in closes], 0),
        f"object lifted {LIFT_CM:.0f} cm or more": str(
            sum(e["lift_cm"] >= LIFT_CM for e in episodes)
        ),
        "successes": str(sum(bool(e["success"]) for e in episodes)),
    }
    if all("nearest_open_cm" in e for e in episodes):  # JSONs from before did not measure it
        never = [e for e in episodes if e["close_step"] is None]
        row["episodes that never close: median nearest approach of the open hand [cm, 3-D]"] = (
            median([e["nearest_open_cm"] for e in never])
        )
        row["episodes that never close: median horizontal offset at that approach [cm]"] = median(
            [e["nearest_open_dxy_cm"] for e in never]
        )
        row["episodes that close: median nearest approach before the first close [cm, 3-D]"] = (
            median([e["nearest_open_cm"] for e in closes])
        )
    if all("drop_cm" in e for e in episodes):  # JSONs from before measured neither
        row[f"object fallen ({FELL_CM:.0f} cm or more below its start, never lifted)"] = str(
            sum(e["drop_cm"] <= -FELL_CM for e in episodes)
        )
        row[f"object pressed {DEEP_MM:.0f} mm or more into a contact"] = str(
            sum(e["max_penetration_mm"] >= DEEP_MM for e in episodes)
        )
    return row


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("columns", nargs="+", help="LABEL=PATH of a grasp_diagnosis.py JSON")
    args = p.parse_args()
    labels, columns = [], []
    for item in args.columns:
        label, sep, path = item.partition("=")
        if not sep or not Path(path).is_file():
            p.error(f"{item!r}: expected LABEL=PATH of an existing JSON")
        labels.append(label)
        columns.append(column(json.loads(Path(path).read_text())))
    print("| carrying episodes | " + " | ".join(labels) + " |")
    print("|:---|" + "---:|" * len(labels))
    for row in dict.fromkeys(key for c in columns for key in c):  # every column's rows
        print(f"| {row} | " + " | ".join(c.get(row, "-") for c in columns) + " |")


if __name__ == "__main__":
    main()
