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


# An episode "lifted" the carried object when its centre of mass rose this far above where
# reset left it [m]: a push or a tip-over does not raise it, and every expert carry raised it
# more (7.9-17.2 cm on the carrying tasks' seeds 2000-2002).
LIFTED_M = 0.05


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
        recorded = [r for r in records if r.get("carried_lift_m") is not None]
        if recorded:  # a task that carries an object (episodes of older evals have no record)
            lifted = sum(1 for r in recorded if r["carried_lift_m"] >= LIFTED_M)
            entry["lift_episodes"] = len(recorded)
            entry["lifted"] = lifted
            entry["lifted_rate"] = lifted / len(recorded)
            entry["lift_episode_successes"] = sum(bool(r["success"]) for r in recorded)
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


def pooled_summary(entries: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """task_summary of the episodes of several entries (tasks, bins) taken as one sample: the
    summed successes over the summed episodes, with its Wilson interval.

    With the same number of episodes per task its rate is the Avg. column (the mean of the task
    rates); its interval is then the Avg.'s Wilson interval. ValueError if no episodes.
    """
    entries = list(entries)
    return task_summary(
        sum(int(e["successes"]) for e in entries), sum(int(e["episodes"]) for e in entries)
    )


# Edges [px of a 256 px image] of the bins of success against the conditioning flow's ADE
# (exact EE region), each bin [lo, hi). 0-5: the oracle's exact flows (0) and flows within a
# few pixels; 5-15 and 15-30 around Flow as Flow in domain (17.8 px, results/flow/flow_cpu.md);
# 30-60 flow matching (45 px); 60-120 the zero-shot flows (86-120 px) and diffusion (114 px);
# >= 120 the static prediction (122 px): a flow no better than not moving at all.
ADE_BIN_EDGES_PX = (0.0, 5.0, 15.0, 30.0, 60.0, 120.0, math.inf)


def flow_ade_px(record: Mapping[str, Any]) -> float | None:
    """The episode's conditioning-flow ADE [px of 256] if its stats hold a finite number (None
    for scripted policies, DP-Goal / DP-Lang and flows with no point on the EE (NaN))."""
    value = (record.get("stats") or {}).get("flow_ade_px")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return float(value)


def _median(values: Sequence[float]) -> float | None:
    values = sorted(values)
    n = len(values)
    if not n:
        return None
    return values[n // 2] if n % 2 else (values[n // 2 - 1] + values[n // 2]) / 2


def _rate_entry(successes: int, episodes: int) -> dict[str, Any]:
    if episodes:
        return task_summary(successes, episodes)
    return {"episodes": 0, "successes": 0, "success_rate": None, "ci95": None}


def ade_bin_name(lo: float, hi: float) -> str:
    return f">={lo:g}" if math.isinf(hi) else f"{lo:g}-{hi:g}"


def ade_bin_index(ade: float, edges: Sequence[float] = ADE_BIN_EDGES_PX) -> int:
    """The bin [edges[i], edges[i+1]) that holds `ade` (edges[0] <= ade, as ade_bins checks)."""
    return max(k for k, lo in enumerate(edges[:-1]) if lo <= ade)


def ade_bins(
    rows: Mapping[str, Sequence[Mapping[str, Any]]],
    edges: Sequence[float] = ADE_BIN_EDGES_PX,
) -> dict[str, Any] | None:
    """Success against the conditioning flow's ADE: the episodes of every row (name -> episode
    records) whose stats carry a finite flow_ade_px, pooled into the bins [edges[i],
    edges[i+1]) [px of 256]; each bin's episodes, successes, rate and Wilson interval, and its
    episodes per row. `rows` holds each such row's own episodes, successes, Wilson interval,
    mean and median ADE, and `no_ade` its episodes without a finite ADE (left out of the bins).
    None if no episode has one. An episode that raised counts as a failure, as in the tables.
    """
    if len(edges) < 2 or any(b <= a for a, b in zip(edges, edges[1:])):
        raise ValueError(f"ADE bin edges {list(edges)} are not increasing")
    bins = [
        {"lo_px": lo, "hi_px": None if math.isinf(hi) else hi, "name": ade_bin_name(lo, hi)}
        for lo, hi in zip(edges, edges[1:])
    ]
    counts = [{"episodes": 0, "successes": 0, "by_row": {}} for _ in bins]
    per_row = {}
    for name, episodes in rows.items():
        ades, successes = [], 0
        for record in episodes:
            ade = flow_ade_px(record)
            if ade is None:
                continue
            if not edges[0] <= ade < edges[-1]:
                raise ValueError(f"{name}: flow_ade_px {ade} outside the bins {list(edges)}")
            i = ade_bin_index(ade, edges)
            ok = int(bool(record["success"]))
            counts[i]["episodes"] += 1
            counts[i]["successes"] += ok
            row = counts[i]["by_row"].setdefault(name, {"episodes": 0, "successes": 0})
            row["episodes"] += 1
            row["successes"] += ok
            ades.append(ade)
            successes += ok
        if ades:
            per_row[name] = {
                **task_summary(successes, len(ades)),
                "mean_ade_px": sum(ades) / len(ades),
                "median_ade_px": _median(ades),
                "no_ade": len(episodes) - len(ades),
            }
    if not per_row:
        return None
    for entry, count in zip(bins, counts):
        entry.update(_rate_entry(count["successes"], count["episodes"]))
        entry["by_row"] = count["by_row"]
    return {
        "edges_px": [None if math.isinf(e) else e for e in edges],
        "episodes": sum(c["episodes"] for c in counts),
        "bins": bins,
        "rows": per_row,
    }


def _numbers(records: Sequence[Mapping[str, Any]], key: str) -> list[float]:
    values = ((r.get("stats") or {}).get(key) for r in records)
    return [
        float(v)
        for v in values
        if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    ]


def conditioning_cost(episodes: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """What a row's episodes cost and how good their conditioning was: episodes, mean and
    median flow ADE [px of 256] over those with one, the median over episodes of the median ms
    per policy call, the median ms per generated flow, the mean wall seconds per episode and
    the episodes that raised. None where no episode has the number (scripted policies)."""
    ades = [a for a in (flow_ade_px(r) for r in episodes) if a is not None]
    walls = [float(r["wall_s"]) for r in episodes if r.get("wall_s") is not None]
    return {
        "episodes": len(episodes),
        "ade_episodes": len(ades),
        "mean_flow_ade_px": sum(ades) / len(ades) if ades else None,
        "median_flow_ade_px": _median(ades),
        "median_policy_ms": _median(_numbers(episodes, "policy_ms")),
        "median_flow_ms": _median(_numbers(episodes, "flow_ms")),
        "mean_wall_s": sum(walls) / len(walls) if walls else None,
        "errors": sum(1 for r in episodes if r.get("error")),
    }


def policy_step(row: Mapping[str, Any]) -> int | None:
    """The training step of a row's policy run (`runs.policy.step` of its report), if any."""
    step = ((row.get("runs") or {}).get("policy") or {}).get("step")
    return int(step) if isinstance(step, int) and not isinstance(step, bool) else None


def training_curves(rows: Mapping[str, Mapping[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """Success against the policy run's training step, per policy: for each policy with rows
    at two or more different steps, its rows in step order (then name), each with its step,
    Avg. (mean of its task rates), the pooled summary of its episodes and its tasks."""
    by_policy: dict[str, list[tuple[int, str]]] = {}
    for name, row in rows.items():
        step = policy_step(row)
        if step is not None:
            by_policy.setdefault(row["policy"], []).append((step, name))
    curves = {}
    for policy, points in by_policy.items():
        if len({step for step, _ in points}) < 2:
            continue
        curves[policy] = [
            {
                "label": name,
                "step": step,
                "average_success_rate": rows[name]["average_success_rate"],
                "pooled": pooled_summary(rows[name]["tasks"].values()),
                "tasks": list(rows[name]["tasks"]),
            }
            for step, name in sorted(points)
        ]
    return curves


# The closed-loop study's methods, by policy name, with the paper's name and its Table 3
# average over the 13 tasks [%] (real robot; for comparison only).
PAPER_TABLE3_AVG_PCT = {
    "dp-lang": ("DP-Lang", 38.0),
    "dp-goal": ("DP-Goal", 22.0),
    "diffusion": ("Track2Act", 48.0),
    "faf": ("Ours", 58.0),
    "oracle": ("Oracle", 65.0),
}


def study_row(rows: Mapping[str, Mapping[str, Any]], name: str) -> tuple[str | None, str]:
    """The row that stands for method `name` in the study's targets: the row labelled `name`;
    else the only row of policy `name`; else, of several, the one at the latest training step.
    Returns (row name or None, why: '' or the reason none was chosen)."""
    if name in rows:
        return name, ""
    candidates = [label for label, row in rows.items() if row["policy"] == name]
    if not candidates:
        return None, f"no {name} row"
    if len(candidates) == 1:
        return candidates[0], ""
    steps = {label: policy_step(rows[label]) for label in candidates}
    latest = max((s for s in steps.values() if s is not None), default=None)
    at_latest = [label for label, s in steps.items() if s is not None and s == latest]
    if len(at_latest) == 1:
        return at_latest[0], ""
    return None, f"{name} rows {', '.join(candidates)} and none labelled {name!r}"


_EPS_PCT = 1e-9  # rounding of the mean of task rates, in points


def check_targets(rows: Mapping[str, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The closed-loop study's targets on the Avg. (mean of the task rates) of the rows of
    faf, oracle, diffusion, dp-goal and dp-lang (study_row): status 'met' or 'missed' with the
    values [%] (same_tasks: whether the rows compared cover the same tasks; steps: each
    compared row's training step, None where its report has none), or 'skipped' with the
    rows that are missing."""
    chosen, why = {}, {}
    for name in ("faf", "oracle", "diffusion", "dp-goal", "dp-lang"):
        chosen[name], why[name] = study_row(rows, name)
    pct = {n: 100 * rows[label]["average_success_rate"] for n, label in chosen.items() if label}

    def ratio(a: str, b: str) -> float | None:
        return pct[a] / pct[b] if pct[b] > 0 else None

    checks = [
        ("Oracle average >= 65%", ("oracle",), lambda: pct["oracle"] >= 65 - _EPS_PCT),
        ("FaF average >= 58%", ("faf",), lambda: pct["faf"] >= 58 - _EPS_PCT),
        (
            "FaF / Oracle >= 0.9",
            ("faf", "oracle"),
            lambda: (ratio("faf", "oracle") or 0) >= 0.9 - _EPS_PCT,
        ),
        (
            "FaF > diffusion > DP-Goal",
            ("faf", "diffusion", "dp-goal"),
            lambda: pct["faf"] > pct["diffusion"] > pct["dp-goal"],
        ),
        ("FaF > DP-Lang", ("faf", "dp-lang"), lambda: pct["faf"] > pct["dp-lang"]),
        (
            "FaF - DP-Goal >= 15 points",
            ("faf", "dp-goal"),
            lambda: pct["faf"] - pct["dp-goal"] >= 15 - _EPS_PCT,
        ),
    ]
    out = []
    for target, names, test in checks:
        entry: dict[str, Any] = {"target": target, "rows": {n: chosen[n] for n in names}}
        missing = [n for n in names if chosen[n] is None]
        if missing:
            entry.update(status="skipped", missing=[why[n] for n in missing])
        else:
            entry["status"] = "met" if test() else "missed"
            entry["values_pct"] = {n: pct[n] for n in names}
            entry["same_tasks"] = len({frozenset(rows[chosen[n]]["tasks"]) for n in names}) == 1
            entry["steps"] = {n: policy_step(rows[chosen[n]]) for n in names}
            if target.startswith("FaF / Oracle"):
                entry["ratio"] = ratio("faf", "oracle")
            elif target.startswith("FaF - DP-Goal"):
                entry["difference_points"] = pct["faf"] - pct["dp-goal"]
        out.append(entry)
    return out
