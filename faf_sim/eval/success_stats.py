"""Success rates with Wilson 95% score intervals, per task and averaged over tasks (DESIGN §10)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

Z_95 = 1.959963984540054  # two-sided 95% quantile of the standard normal


def wilson_interval(successes: int, episodes: int, z: float = Z_95) -> tuple[float, float]:
    """Wilson score interval [lo, hi] (fractions in [0, 1]) of a binomial success rate.

    Unlike the normal approximation it stays inside [0, 1] and is not zero-width at 0/n or n/n,
    which matters for 20 trials per task.
    """
    if episodes < 1:
        raise ValueError(f"episodes={episodes}, expected >= 1")
    if not 0 <= successes <= episodes:
        raise ValueError(f"successes={successes} outside [0, episodes={episodes}]")
    p = successes / episodes
    z2_n = z * z / episodes
    centre = (p + z2_n / 2) / (1 + z2_n)
    half = z / (1 + z2_n) * math.sqrt(p * (1 - p) / episodes + z2_n / (4 * episodes))
    # The bounds are exactly 0 at 0/n and 1 at n/n; the formula gives them up to rounding.
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == episodes else min(1.0, centre + half)
    return lo, hi


def task_summary(successes: int, episodes: int) -> dict[str, Any]:
    """The JSON entry of one task: episodes, successes, success_rate and ci95 (fractions)."""
    lo, hi = wilson_interval(successes, episodes)
    return {
        "episodes": episodes,
        "successes": successes,
        "success_rate": successes / episodes,
        "ci95": [lo, hi],
    }


def average_success_rate(rates: Iterable[float]) -> float:
    """Mean of the per-task rates (each task weighs the same, as in the paper's Avg. column)."""
    rates = list(rates)
    return sum(rates) / len(rates) if rates else float("nan")


def summarize_episodes(
    episodes: Sequence[Mapping[str, Any]], task_order: Sequence[str] | None = None
) -> dict[str, Any]:
    """Per-task summaries and their average from episode records (dicts with task, seed,
    success, sim_s, wall_s), in `task_order` (default: order of first appearance).

    Also gives each task's seeds, mean simulated seconds and wall seconds per episode.
    """
    by_task: dict[str, list[Mapping[str, Any]]] = {}
    for name in task_order or ():
        by_task[name] = []
    for record in episodes:
        by_task.setdefault(record["task"], []).append(record)
    tasks = {}
    for name, records in by_task.items():
        if not records:
            raise ValueError(f"no episodes of task {name!r}")
        records = sorted(records, key=lambda r: r["seed"])
        n = len(records)
        entry = task_summary(sum(bool(r["success"]) for r in records), n)
        entry["seeds"] = [int(r["seed"]) for r in records]
        entry["mean_sim_s"] = sum(r["sim_s"] for r in records) / n
        entry["mean_wall_s"] = sum(r["wall_s"] for r in records) / n
        entry["errors"] = sum(1 for r in records if r.get("error"))
        tasks[name] = entry
    return {
        "tasks": tasks,
        "average_success_rate": average_success_rate(t["success_rate"] for t in tasks.values()),
    }


def merge_reports(reports: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Combine the JSON reports of the shards of one job (`--shard i/n`) into one summary.

    Raises ValueError if the reports are of different policies or share a (task, seed).
    """
    policies = {r["policy"] for r in reports}
    if len(policies) != 1:
        raise ValueError(f"reports of different policies: {sorted(policies)}")
    episodes, seen = [], set()
    order: list[str] = []
    for report in reports:
        for name in report["tasks"]:
            if name not in order:
                order.append(name)
        for record in report["episodes"]:
            key = (record["task"], record["seed"])
            if key in seen:
                raise ValueError(f"episode {key} appears in more than one report")
            seen.add(key)
            episodes.append(record)
    return {"policy": policies.pop(), **summarize_episodes(episodes, order), "episodes": episodes}
