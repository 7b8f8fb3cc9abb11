"""Two rows of a success table compared on the episodes they share.

Every method of the closed-loop study is evaluated on the same (task, seed) episodes, so two
rows are paired samples: an episode both solve or both fail says nothing about which is better;
only the discordant ones do. The exact McNemar test (a two-sided sign test on the discordant
episodes) says whether a difference such as FaF 33% against the Oracle's 30% could be chance.
Its p-value is for one comparison; several read together want a stricter threshold.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from .success_stats import ADE_BIN_EDGES_PX, ade_bin_index, ade_bin_name, flow_ade_px, study_row


def mcnemar_exact_p(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value: the probability, if each discordant episode were a fair
    coin between the two rows, of a split at least as uneven as only_a : only_b. 1.0 without
    discordant episodes."""
    if only_a < 0 or only_b < 0:
        raise ValueError(f"discordant counts {only_a}, {only_b}: expected >= 0")
    n = only_a + only_b
    if n == 0:
        return 1.0
    k = min(only_a, only_b)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2**n
    return min(1.0, 2 * tail)


def paired_success(
    a: Sequence[Mapping[str, Any]], b: Sequence[Mapping[str, Any]]
) -> dict[str, Any]:
    """Episode records (task, seed, success) of two rows, on the (task, seed) both have:
    episodes, both, only_a, only_b, neither, each row's rate on them, the difference a - b in
    points and the exact McNemar p-value. ValueError if a row has a (task, seed) twice."""

    def by_key(records, name):
        out = {}
        for r in records:
            key = (r["task"], int(r["seed"]))
            if key in out:
                raise ValueError(f"row {name}: episode {key} twice")
            out[key] = bool(r["success"])
        return out

    sa, sb = by_key(a, "a"), by_key(b, "b")
    common = sa.keys() & sb.keys()
    both = sum(1 for k in common if sa[k] and sb[k])
    only_a = sum(1 for k in common if sa[k] and not sb[k])
    only_b = sum(1 for k in common if sb[k] and not sa[k])
    n = len(common)
    rate_a = (both + only_a) / n if n else None
    rate_b = (both + only_b) / n if n else None
    return {
        "episodes": n,
        "tasks": len({task for task, _ in common}),
        "both": both,
        "only_a": only_a,
        "only_b": only_b,
        "neither": n - both - only_a - only_b,
        "rate_a": rate_a,
        "rate_b": rate_b,
        "difference_points": 100 * (rate_a - rate_b) if n else None,
        "p_value": mcnemar_exact_p(only_a, only_b) if n else None,
    }


def paired_by_ade(
    a: Sequence[Mapping[str, Any]], b: Sequence[Mapping[str, Any]]
) -> list[dict[str, Any]] | None:
    """paired_success of rows a and b split by the ADE of a's conditioning flow in each
    episode (success_stats.ADE_BIN_EDGES_PX bins, then 'no ADE': a flow with no point on the
    EE at frame 0): where does a generated flow lose to the Oracle's exact one, where it misses
    or also where it is close? One entry per bin with common episodes ('bin' its name). None if
    no episode of a has an ADE."""
    edges = ADE_BIN_EDGES_PX
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for record in a:
        ade = flow_ade_px(record)
        if ade is None:
            name = "no ADE"
        else:
            i = ade_bin_index(ade, edges)
            name = ade_bin_name(edges[i], edges[i + 1])
        groups.setdefault(name, []).append(record)
    if set(groups) <= {"no ADE"}:
        return None
    order = [ade_bin_name(lo, hi) for lo, hi in zip(edges, edges[1:])] + ["no ADE"]
    out = []
    for name in order:
        if name in groups:
            entry = paired_success(groups[name], b)
            if entry["episodes"]:
                out.append({"bin": name, **entry})
    return out


def paired_by_task(
    a: Sequence[Mapping[str, Any]], b: Sequence[Mapping[str, Any]]
) -> dict[str, dict[str, int]]:
    """The discordant episodes of rows a and b task by task: task -> {episodes, only_a,
    only_b} on the (task, seed) both have. Where does a lose what it loses overall: in one
    task, or spread over all of them? Tasks without a common episode are left out."""
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for record in a:
        groups.setdefault(record["task"], []).append(record)
    out = {}
    for task in sorted(groups):  # as paired_by_ade: a's group against all of b
        entry = paired_success(groups[task], b)
        if entry["episodes"]:
            out[task] = {k: entry[k] for k in ("episodes", "only_a", "only_b")}
    return out


def study_pairs(
    rows: Mapping[str, Mapping[str, Any]], references: Sequence[str] = ()
) -> list[tuple[str, str]]:
    """The pairs of rows a reader of the study compares: every other row against each of
    `references` in turn, each pair once (default: the row that stands for FaF, else the
    Oracle's, else the first row), then the diffusion row against DP-Goal's (the paper's
    ordering FaF > diffusion > DP-Goal)."""
    names = list(rows)
    missing = [r for r in references if r not in rows]
    if missing:
        raise KeyError(f"no row {missing[0]!r}; the rows are {', '.join(names)}")
    if not references:
        references = [study_row(rows, "faf")[0] or study_row(rows, "oracle")[0] or names[0]]
    pairs, seen = [], set()
    for reference in dict.fromkeys(references):
        for other in names:
            if other != reference and frozenset((reference, other)) not in seen:
                seen.add(frozenset((reference, other)))
                pairs.append((reference, other))
    diffusion, goal = study_row(rows, "diffusion")[0], study_row(rows, "dp-goal")[0]
    if diffusion and goal and not {diffusion, goal} & set(references):
        pairs.append((diffusion, goal))
    return pairs


def paired_comparisons(
    rows: Mapping[str, Mapping[str, Any]], references: Sequence[str] = ()
) -> list[dict[str, Any]]:
    """paired_success of each of study_pairs(rows, references) (rows: name -> merged report with
    its episodes), with the rows' names as a and b and `by_task` (paired_by_task); pairs without a
    common episode left out. A pair of a generated flow's row against the Oracle's also holds
    `by_ade` (paired_by_ade)."""
    out = []
    for a, b in study_pairs(rows, references):
        entry = paired_success(rows[a]["episodes"], rows[b]["episodes"])
        if not entry["episodes"]:
            continue
        entry["by_task"] = paired_by_task(rows[a]["episodes"], rows[b]["episodes"])
        if rows[b]["policy"] == "oracle" and rows[a]["policy"] != "oracle":
            by_ade = paired_by_ade(rows[a]["episodes"], rows[b]["episodes"])
            if by_ade:
                entry["by_ade"] = by_ade
        out.append({"a": a, "b": b, **entry})
    return out
