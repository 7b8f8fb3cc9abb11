"""Flow metrics (paper appendix "Evaluation Metrics Details"): ADE, FDE, LTDR and EE regions.

numpy only, so that a flow from any model can be scored. All coordinates are pixels of one
stated image size; flows are arrays `(..., H, N, 2)` of `(u, v)` [px] for H steps of N points.

- ADE: mean Euclidean distance over the points of a region and all H steps [px].
- FDE: the same at the last step only [px].
- LTDR: mean over thresholds m = 1..M px and steps h = 0..H-1 of the fraction of points whose
  distance is strictly below m px (TAP-Vid's delta-x convention: `dist < m`), in [0, 1].

Each metric is computed per sample over that sample's region (all points, the exact EE points,
or the paper's heuristic EE region) and then averaged over the samples whose region is not
empty. `static_flow` gives the static prediction (every point stays at its query).

`reach` says where a flow's last step went, seen from the query (step 0 of the ground truth):
how far the predicted points moved, how far the true ones did, and whether they went the same
way. It separates a flow that is wrong because it moves too little from one that moves the
wrong way, which ADE alone cannot: the static prediction has ADE too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REGIONS = ("all", "ee_exact", "ee_heuristic")
EVAL_SPLITS = ("in_domain", "zero_shot")  # the columns of the paper's Tables 1/2


def scored_splits(zero_shot_tasks) -> tuple[str, ...]:
    """The splits eval-flow scores for runs that hold out `zero_shot_tasks`: both of the
    paper's, or in_domain alone for runs trained on every task (the closed-loop flow runs)."""
    return EVAL_SPLITS if zero_shot_tasks else EVAL_SPLITS[:1]


METRICS = ("ade", "fde", "ltdr")


def _flows(pred_px, gt_px) -> tuple[np.ndarray, np.ndarray]:
    """Both flows as float64 arrays, after checking that their shapes agree."""
    pred_px = np.asarray(pred_px, dtype=np.float64)
    gt_px = np.asarray(gt_px, dtype=np.float64)
    if pred_px.shape != gt_px.shape or pred_px.ndim < 3 or pred_px.shape[-1] != 2:
        raise ValueError(
            f"pred has shape {pred_px.shape} and gt {gt_px.shape}; expected equal (..., H, N, 2)"
        )
    return pred_px, gt_px


def _distances(pred_px: np.ndarray, gt_px: np.ndarray) -> np.ndarray:
    """Euclidean distances [px], `(..., H, N)`, after checking that the shapes agree."""
    pred_px, gt_px = _flows(pred_px, gt_px)
    return np.linalg.norm(pred_px - gt_px, axis=-1)


def _region(region: np.ndarray | None, dist: np.ndarray) -> np.ndarray:
    """Boolean point mask `(..., N)` broadcast to the batch of `dist` `(..., H, N)`."""
    if region is None:
        return np.ones(dist.shape[:-2] + dist.shape[-1:], dtype=bool)
    region = np.asarray(region, dtype=bool)
    if region.shape[-1] != dist.shape[-1]:
        raise ValueError(f"region has {region.shape[-1]} points, the flow {dist.shape[-1]}")
    return np.broadcast_to(region, dist.shape[:-2] + dist.shape[-1:])


def _masked_mean(values: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Mean of `values (..., N)` over the True entries of `mask (..., N)`; NaN where empty."""
    count = mask.sum(axis=-1)
    total = np.where(mask, values, 0.0).sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def ade(pred_px, gt_px, region=None) -> np.ndarray:
    """Average displacement error [px] per sample, `(...)`; NaN for an empty region.

    pred_px, gt_px: `(..., H, N, 2)` [px]; region: `(..., N)` bool or None (all points).
    """
    dist = _distances(pred_px, gt_px)  # (..., H, N)
    mask = _region(region, dist)  # (..., N)
    return _masked_mean(dist.mean(axis=-2), mask)


def fde(pred_px, gt_px, region=None) -> np.ndarray:
    """Final displacement error [px] per sample (step H-1 only), `(...)`."""
    dist = _distances(pred_px, gt_px)
    mask = _region(region, dist)
    return _masked_mean(dist[..., -1, :], mask)


def ltdr(pred_px, gt_px, region=None, max_threshold_px: int = 100) -> np.ndarray:
    """LTDR in [0, 1] per sample: mean over m = 1..M [px] and h of the fraction with dist < m."""
    dist = _distances(pred_px, gt_px)  # (..., H, N)
    mask = _region(region, dist)
    thresholds = np.arange(1, max_threshold_px + 1, dtype=np.float64)  # (M,)
    within = dist[..., None] < thresholds  # (..., H, N, M)
    frac_per_point = within.mean(axis=(-3, -1))  # (..., N): mean over h and m
    return _masked_mean(frac_per_point, mask)


REACH_MIN_PX = 1.0  # a displacement shorter than this has no direction to compare


def reach(pred_px, gt_px, region=None, min_px: float = REACH_MIN_PX) -> dict[str, np.ndarray]:
    """Per sample, over the region's points, of the last step seen from the query gt_0:
    `moved` = mean |pred_{H-1} - gt_0| [px], `true_moved` = mean |gt_{H-1} - gt_0| [px], and
    `direction_cos` = mean cosine between those two displacements, counted as 0 at a point
    where either is shorter than `min_px` (so the static prediction scores 0). NaN where the
    region is empty."""
    pred_px, gt_px = _flows(pred_px, gt_px)
    mask = _region(region, pred_px[..., 0])  # (..., N), from the (..., H, N) layout
    query = gt_px[..., 0, :, :]
    pred_d = pred_px[..., -1, :, :] - query  # (..., N, 2)
    true_d = gt_px[..., -1, :, :] - query
    pred_len = np.linalg.norm(pred_d, axis=-1)
    true_len = np.linalg.norm(true_d, axis=-1)
    both = (pred_len >= min_px) & (true_len >= min_px)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.where(both, (pred_d * true_d).sum(-1) / (pred_len * true_len), 0.0)
    return {
        "moved": _masked_mean(pred_len, mask),
        "true_moved": _masked_mean(true_len, mask),
        "direction_cos": _masked_mean(cos, mask),
    }


def static_flow(query_px: np.ndarray, horizon: int) -> np.ndarray:
    """The static prediction: every point stays at its query, `(..., H, N, 2)` [px]."""
    query_px = np.asarray(query_px, dtype=np.float64)
    return np.repeat(query_px[..., None, :, :], horizon, axis=-3)


@dataclass(frozen=True)
class HeuristicRegionParams:
    """The paper's heuristic EE region, applied to the ground-truth flow on the query grid.

    Steps: (1) displacement of each point = its largest distance from its start over the
    steps [px]; (2) seed = the point of largest displacement; (3) cluster = grid cells within
    `radius_cells` (Chebyshev distance) of the seed; (4) keep cluster points whose displacement
    is at least `ratio` x the seed's and at least `min_displacement_px`; (5) morphological
    closing on the grid (dilation, then erosion, 3x3, `closing_iters` times), restricted to the
    cluster. A flow whose largest displacement is below `min_displacement_px` has an empty
    region.
    """

    radius_cells: int = 2
    ratio: float = 0.5
    min_displacement_px: float = 2.0
    closing_iters: int = 1


def _dilate_erode(mask: np.ndarray, pad_value: bool) -> tuple[np.ndarray, np.ndarray]:
    """(dilation, erosion) of a 2-D bool grid by a 3x3 square, border padded with `pad_value`."""
    padded = np.pad(mask, 1, constant_values=pad_value)
    rows, cols = mask.shape
    shifts = [padded[i : i + rows, j : j + cols] for i in range(3) for j in range(3)]
    stack = np.stack(shifts)
    return stack.any(axis=0), stack.all(axis=0)


def binary_closing(mask: np.ndarray, iters: int = 1) -> np.ndarray:
    """Dilation then erosion with a 3x3 square; the border counts as set for the erosion.

    Padding the erosion with True makes the closing extensive: it never removes a point.
    """
    out = np.asarray(mask, dtype=bool)
    for _ in range(iters):
        out = _dilate_erode(out, False)[0]
    for _ in range(iters):
        out = _dilate_erode(out, True)[1]
    return out


def heuristic_ee_region(
    gt_px: np.ndarray,
    grid_shape: tuple[int, int],
    params: HeuristicRegionParams = HeuristicRegionParams(),
) -> np.ndarray:
    """The paper's EE region from a ground-truth flow `(H, N, 2)` [px] -> `(N,)` bool.

    `grid_shape` = (rows, cols) of the query grid with N = rows * cols, points in row-major
    order (v, then u).
    """
    gt_px = np.asarray(gt_px, dtype=np.float64)
    if gt_px.ndim != 3:
        raise ValueError(f"gt has shape {gt_px.shape}, expected (H, N, 2) for one sample")
    rows, cols = grid_shape
    if rows * cols != gt_px.shape[1]:
        raise ValueError(f"grid {grid_shape} has {rows * cols} cells, the flow {gt_px.shape[1]}")
    disp = np.linalg.norm(gt_px - gt_px[:1], axis=-1).max(axis=0)  # (N,) [px]
    seed = int(np.argmax(disp))
    if disp[seed] < params.min_displacement_px:
        return np.zeros(gt_px.shape[1], dtype=bool)
    disp_grid = disp.reshape(rows, cols)
    r0, c0 = divmod(seed, cols)
    rr, cc = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    cluster = np.maximum(np.abs(rr - r0), np.abs(cc - c0)) <= params.radius_cells
    threshold = max(params.ratio * disp[seed], params.min_displacement_px)
    region = cluster & (disp_grid >= threshold)
    region = binary_closing(region, params.closing_iters) & cluster
    return region.reshape(-1)


def grid_shape_of(num_points: int) -> tuple[int, int]:
    """The square query grid of `num_points` points (10 x 10 for 100)."""
    side = int(round(np.sqrt(num_points)))
    if side * side != num_points:
        raise ValueError(f"{num_points} points do not form a square grid; pass grid_shape")
    return side, side


def per_sample_scores(
    pred_px: np.ndarray,
    gt_px: np.ndarray,
    ee_exact: np.ndarray,
    grid_shape: tuple[int, int] | None = None,
    max_threshold_px: int = 100,
    params: HeuristicRegionParams = HeuristicRegionParams(),
) -> dict[str, dict[str, np.ndarray]]:
    """Every metric of every sample over every region: `{region: {metric: (B,)}}`, the
    metrics being ADE, FDE, LTDR and the three of `reach`.

    pred_px, gt_px: `(B, H, N, 2)` [px]; ee_exact: `(B, N)` bool (points on the gripper).
    A sample whose region is empty has NaN (e.g. no EE point in view at the first frame).
    """
    gt_px = np.asarray(gt_px, dtype=np.float64)
    if gt_px.ndim != 4:
        raise ValueError(f"gt has shape {gt_px.shape}, expected (B, H, N, 2)")
    grid_shape = grid_shape or grid_shape_of(gt_px.shape[2])
    heuristic = np.stack([heuristic_ee_region(g, grid_shape, params) for g in gt_px])
    regions = {
        "all": None,
        "ee_exact": np.asarray(ee_exact, dtype=bool),
        "ee_heuristic": heuristic,
    }
    return {
        name: {
            "ade": ade(pred_px, gt_px, region),
            "fde": fde(pred_px, gt_px, region),
            "ltdr": ltdr(pred_px, gt_px, region, max_threshold_px),
            **reach(pred_px, gt_px, region),
        }
        for name, region in regions.items()
    }


def mean_scores(per_sample: dict[str, dict[str, np.ndarray]]) -> dict[str, dict[str, float]]:
    """`per_sample_scores` averaged over the samples whose region is not empty:
    `{region: {metric: mean, "samples": count}}` (`samples` counts them)."""
    out: dict[str, dict[str, float]] = {}
    for name, metrics in per_sample.items():
        valid = ~np.isnan(metrics["ade"])
        scores = {
            key: float(np.mean(val[valid])) if valid.any() else float("nan")
            for key, val in metrics.items()
        }
        scores["samples"] = int(valid.sum())
        out[name] = scores
    return out


def evaluate_flows(
    pred_px: np.ndarray,
    gt_px: np.ndarray,
    ee_exact: np.ndarray,
    grid_shape: tuple[int, int] | None = None,
    max_threshold_px: int = 100,
    params: HeuristicRegionParams = HeuristicRegionParams(),
) -> dict[str, dict[str, float]]:
    """Score a batch of flows over every region (the mean of `per_sample_scores`).

    pred_px, gt_px: `(B, H, N, 2)` [px]; ee_exact: `(B, N)` bool (points on the gripper).
    Returns `{region: {"ade", "fde", "ltdr", "moved", "true_moved", "direction_cos",
    "samples"}}`, averages over the samples whose region is not empty (`samples` counts them).
    """
    return mean_scores(
        per_sample_scores(pred_px, gt_px, ee_exact, grid_shape, max_threshold_px, params)
    )
