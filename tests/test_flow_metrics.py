"""Flow metrics against hand-computed answers (numpy only, no torch)."""

from __future__ import annotations

import numpy as np
import pytest

from faf_sim.eval.flow_metrics import (
    HeuristicRegionParams,
    ade,
    binary_closing,
    evaluate_flows,
    fde,
    heuristic_ee_region,
    ltdr,
    reach,
    static_flow,
)
from faf_sim.eval.flow_report import markdown_table


def _pair():
    """H = 2 steps, N = 2 points; distances [[0, 3], [4, 5]] px."""
    gt = np.zeros((2, 2, 2))
    pred = gt.copy()
    pred[0, 1] = (3.0, 0.0)
    pred[1, 0] = (0.0, 4.0)
    pred[1, 1] = (3.0, 4.0)
    return pred, gt


def test_ade_fde_hand_computed():
    pred, gt = _pair()
    assert ade(pred, gt) == pytest.approx(3.0)
    assert fde(pred, gt) == pytest.approx(4.5)
    region = np.array([True, False])
    assert ade(pred, gt, region) == pytest.approx(2.0)
    assert fde(pred, gt, region) == pytest.approx(4.0)
    assert ade(pred, gt, np.array([False, True])) == pytest.approx(4.0)


def test_batched_metrics_are_per_sample():
    pred, gt = _pair()
    batch_pred = np.stack([pred, gt])  # second sample is perfect
    batch_gt = np.stack([gt, gt])
    np.testing.assert_allclose(ade(batch_pred, batch_gt), [3.0, 0.0])
    np.testing.assert_allclose(ltdr(batch_pred, batch_gt)[1], 1.0)


@pytest.mark.parametrize(
    "dist, expected",
    [
        (0.0, 1.0),
        (1.0, 0.99),  # exactly 1 px is not below m = 1 (TAP-Vid: dist < m)
        (1.5, 0.99),
        (2.0, 0.98),
        (99.5, 0.01),
        (100.0, 0.0),  # exactly M px: within no threshold
        (250.0, 0.0),
    ],
)
def test_ltdr_threshold_edges(dist, expected):
    gt = np.zeros((1, 1, 2))
    pred = np.array([[[dist, 0.0]]])
    assert ltdr(pred, gt, max_threshold_px=100) == pytest.approx(expected)


def test_ltdr_averages_over_steps_and_points():
    gt = np.zeros((2, 2, 2))
    pred = gt.copy()
    pred[1, 1] = (50.0, 0.0)  # one of four point-steps at 50 px: within m = 51..100
    assert ltdr(pred, gt) == pytest.approx((3 * 1.0 + 0.5) / 4)


def test_empty_region_is_nan_and_skipped():
    pred, gt = _pair()
    assert np.isnan(ade(pred, gt, np.array([False, False])))
    scores = evaluate_flows(pred[None], gt[None], np.array([[False, False]]), grid_shape=(1, 2))
    assert scores["ee_exact"]["samples"] == 0
    assert np.isnan(scores["ee_exact"]["ade"])
    assert scores["all"]["samples"] == 1


def test_shape_mismatch_raises():
    with pytest.raises(ValueError, match="expected equal"):
        ade(np.zeros((2, 3, 2)), np.zeros((2, 4, 2)))
    with pytest.raises(ValueError, match="points"):
        ade(np.zeros((2, 3, 2)), np.zeros((2, 3, 2)), np.ones(4, dtype=bool))


def test_reach_hand_computed():
    """Three points, H = 2. The truth moves point 0 by (3, 4), point 1 by (0, 2) and point 2
    by (0.5, 0) (under 1 px: no direction). The prediction moves point 0 by (6, 8) (same way,
    twice as far), point 1 by (2, 0) (at right angles) and point 2 by (0, -5)."""
    gt = np.zeros((2, 3, 2))
    gt[0] = [(10, 10), (20, 20), (30, 30)]
    gt[1] = gt[0] + [(3, 4), (0, 2), (0.5, 0)]
    pred = gt.copy()
    pred[1] = gt[0] + [(6, 8), (2, 0), (0, -5)]
    out = reach(pred, gt)
    assert out["moved"] == pytest.approx((10 + 2 + 5) / 3)
    assert out["true_moved"] == pytest.approx((5 + 2 + 0.5) / 3)
    assert out["direction_cos"] == pytest.approx((1 + 0 + 0) / 3)
    only_0 = reach(pred, gt, np.array([True, False, False]))
    assert (only_0["moved"], only_0["direction_cos"]) == pytest.approx((10.0, 1.0))
    backwards = gt.copy()
    backwards[1] = gt[0] - [(3, 4), (0, 2), (0.5, 0)]
    assert reach(backwards, gt, np.array([True, True, False]))["direction_cos"] == pytest.approx(-1)
    static = reach(static_flow(gt[0], 2), gt)
    assert static["moved"] == 0.0 and static["direction_cos"] == 0.0
    assert np.isnan(reach(pred, gt, np.zeros(3, bool))["moved"])


def test_static_flow_repeats_query():
    query = np.arange(8.0).reshape(4, 2)
    flow = static_flow(query, 5)
    assert flow.shape == (5, 4, 2)
    np.testing.assert_array_equal(flow[3], query)


def _blob_flow(rng, hole: bool = False):
    """10 x 10 grid, 3 x 3 blob (rows 2-4, cols 5-7) moving 20 px right, 10 px down; a second
    blob far away (rows 8-9, cols 0-1) moving 15 px; the rest jitters by < 0.5 px."""
    centres = (np.arange(10) + 0.5) * 25.6
    v, u = np.meshgrid(centres, centres, indexing="ij")
    query = np.stack([u.ravel(), v.ravel()], -1)
    steps = np.linspace(0, 1, 8)[:, None, None]
    motion = np.zeros((10, 10, 2))
    motion[2:5, 5:8] = (20.0, 10.0)
    motion[8:10, 0:2] = (15.0, 0.0)
    if hole:
        motion[3, 6] = (3.0, 0.0)  # the blob's centre barely moves: below the ratio
    flow = query[None] + steps * motion.reshape(1, 100, 2)
    flow += rng.uniform(-0.2, 0.2, size=flow.shape) * (steps > 0)
    expected = np.zeros((10, 10), dtype=bool)
    expected[2:5, 5:8] = True
    return flow, expected.ravel()


def test_heuristic_region_finds_moving_blob():
    flow, expected = _blob_flow(np.random.default_rng(0))
    region = heuristic_ee_region(flow, (10, 10))
    np.testing.assert_array_equal(region, expected)


def test_heuristic_region_closing_fills_hole():
    flow, expected = _blob_flow(np.random.default_rng(1), hole=True)
    no_closing = heuristic_ee_region(flow, (10, 10), HeuristicRegionParams(closing_iters=0))
    assert not no_closing[3 * 10 + 6]
    np.testing.assert_array_equal(heuristic_ee_region(flow, (10, 10)), expected)


def test_heuristic_region_empty_without_motion():
    flow = np.repeat(np.random.default_rng(2).uniform(0, 256, (1, 100, 2)), 8, axis=0)
    assert not heuristic_ee_region(flow, (10, 10)).any()
    with pytest.raises(ValueError, match="cells"):
        heuristic_ee_region(flow, (5, 5))


def test_binary_closing_is_extensive_and_fills_one_cell_hole():
    ring = np.zeros((5, 5), dtype=bool)
    ring[1:4, 1:4] = True
    ring[2, 2] = False
    closed = binary_closing(ring)
    assert closed[2, 2]
    assert (closed | ~ring).all()  # nothing set was removed
    corner = np.zeros((4, 4), dtype=bool)
    corner[0, 0] = True
    assert binary_closing(corner)[0, 0]  # the border does not erode


def test_evaluate_flows_static_against_moving_blob():
    flow, expected = _blob_flow(np.random.default_rng(3))
    gt = flow[None]
    pred = static_flow(flow[0], 8)[None]
    scores = evaluate_flows(pred, gt, expected[None])
    disp = np.linalg.norm(flow - flow[:1], axis=-1)  # (H, N)
    assert scores["all"]["ade"] == pytest.approx(disp.mean())
    assert scores["ee_exact"]["ade"] == pytest.approx(disp[:, expected].mean())
    assert scores["ee_heuristic"]["ade"] == pytest.approx(scores["ee_exact"]["ade"])
    assert scores["ee_exact"]["fde"] == pytest.approx(np.hypot(20, 10), abs=0.5)
    table = markdown_table({"methods": {"static": {"ms": 0.0, "in_domain": scores}}})
    assert "| static |" in table and f"{scores['ee_exact']['ade']:.2f}" in table


def test_speed_quality_picture_draws_each_method():
    from faf_sim.eval.speed_quality_plot import COLORS, speed_quality_image

    split = {"ee_exact": {"ade": 20.0}}
    results = {
        "methods": {
            "faf": {"model_calls": 7, "in_domain": split},
            "fm": {"model_calls": 200, "in_domain": {"ee_exact": {"ade": 40.0}}},
            "static": {"model_calls": 0, "in_domain": {"ee_exact": {"ade": 100.0}}},
        },
        "speed_quality": {
            "fm": [
                {"model_calls": c, "ade_ee_exact": a, "ade_all": a}
                for c, a in ((1, 90.0), (10, 50.0), (200, 40.0))
            ]
        },
    }
    img = speed_quality_image(results)
    assert img.shape == (480, 720, 3) and img.dtype == np.uint8
    for name in ("faf", "fm", "static"):
        rgb = np.array(COLORS[name][::-1])
        assert (np.abs(img.astype(int) - rgb).sum(-1) == 0).sum() > 20, name
    empty = {"methods": {"static": results["methods"]["static"]}, "speed_quality": {}}
    with pytest.raises(ValueError, match="no methods"):
        speed_quality_image(empty)
