"""Where failed episodes stopped short: the success check's terms at each episode's end
(`end_state` in `faf-sim eval` JSONs, from physical state) summarized per row and task.

For each task, over the failed episodes: how many had each yes/no term true, and the median
[min, max] of each measured term. With --episodes, every episode's terms as a row.

python scripts/end_state_table.py results/closed_loop/long_bf16/end_state/*.json --episodes
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def episodes_of(paths: list[Path]) -> list[tuple[str, dict]]:
    """(row label, episode record) of every episode with an end state; a JSON without any is
    an error (an eval from before end states were recorded)."""
    out = []
    for path in paths:
        report = json.loads(path.read_text())
        label = report.get("label") or report["policy"]
        recorded = [e for e in report["episodes"] if e.get("end_state")]
        if not recorded:
            raise SystemExit(f"{path}: no episode records an end_state (an older eval: rerun it)")
        out += [(label, e) for e in recorded]
    return out


def summary_rows(episodes: list[tuple[str, dict]]) -> list[str]:
    rows = ["| row | task | failed | term | true / median [min, max] |", "|---|---|---:|---|---|"]
    groups: dict[tuple[str, str], list[dict]] = {}
    for label, e in episodes:
        groups.setdefault((label, e["task"]), []).append(e)
    for (label, task), records in groups.items():
        failed = [e["end_state"] for e in records if not e["success"]]
        head = f"| {label} | {task} | {len(failed)} of {len(records)} |"
        if not failed:
            rows.append(f"{head} | | |")
            continue
        for term in failed[0]:
            if term == "success":
                continue
            values = [s[term] for s in failed]
            if isinstance(values[0], bool):
                cell = f"{sum(values)}"
            else:
                v = np.asarray(values, dtype=float)
                cell = f"{np.median(v):.3f} [{v.min():.3f}, {v.max():.3f}]"
            rows.append(f"{head} {term} | {cell} |")
            head = "| | | |"
    return rows


def episode_rows(episodes: list[tuple[str, dict]]) -> list[str]:
    terms = [t for t in episodes[0][1]["end_state"] if t != "success"]
    lift = any(e.get("carried_lift_m") is not None for _, e in episodes)
    cols = ["row", "task", "seed", "success"] + (["lift_m"] if lift else []) + terms
    rows = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for label, e in episodes:
        s = e["end_state"]
        cells = [label, e["task"], str(e["seed"]), "yes" if e["success"] else "no"]
        if lift:
            cells.append(f"{e['carried_lift_m']:.3f}")
        cells += [
            ("yes" if s[t] else "no") if isinstance(s[t], bool) else f"{s[t]:.3f}" for t in terms
        ]
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("reports", nargs="+", type=Path, help="faf-sim eval JSONs")
    parser.add_argument("--episodes", action="store_true", help="also every episode's terms")
    parser.add_argument("--out", type=Path, help="write the markdown here too")
    args = parser.parse_args(argv)
    episodes = episodes_of(args.reports)
    tasks = {e["task"] for _, e in episodes}
    lines = summary_rows(episodes)
    if args.episodes:
        if len(tasks) > 1:
            raise SystemExit("--episodes: give one task's JSONs (tasks have different terms)")
        lines += [""] + episode_rows(episodes)
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
