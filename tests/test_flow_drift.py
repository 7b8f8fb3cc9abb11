"""Drift and learned-gain diagnostics of Flow as Flow (agents/drift.py)."""

from __future__ import annotations

import pytest
import torch

from faf_sim.agents.config import preset, with_method
from faf_sim.agents.drift import drift_report, feedback_gain, format_report
from faf_sim.agents.flow_dataset import load_demos
from faf_sim.agents.models import build_model
from faf_sim.agents.synthetic_data import write_synthetic_dataset

torch.set_num_threads(1)


@pytest.mark.parametrize("k", [0.0, 0.3, 1.0])
def test_gain_of_the_eq4_field_is_k(k):
    g = torch.Generator().manual_seed(0)
    xi = torch.rand(3, 5, 7, 2, generator=g)
    xi_dot = torch.randn(3, 5, 7, 2, generator=g)
    delta = 0.01 * torch.randn(3, 5, 7, 2, generator=g)
    region = torch.rand(3, 7, generator=g) > 0.4

    def eq4(x):  # the target of Eq. 4 itself: Ξ̇ − k (X − Ξ)
        return xi_dot - k * (x - xi)

    total, count = feedback_gain(eq4, xi, delta, region)
    torch.testing.assert_close(total / count, torch.full((5,), k), atol=1e-5, rtol=0)
    assert torch.equal(count, torch.full((5,), float(region.sum())))


def test_gain_ignores_points_outside_the_region():
    xi = torch.zeros(1, 1, 2, 2)
    delta = torch.ones(1, 1, 2, 2)

    def field(x):  # gain 1 at point 0, gain 5 at point 1
        return -x * torch.tensor([1.0, 5.0]).view(1, 1, 2, 1)

    total, count = feedback_gain(field, xi, delta, torch.tensor([[True, False]]))
    assert float(total / count) == pytest.approx(1.0)


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    out = write_synthetic_dataset(
        tmp_path_factory.mktemp("drift"), image_px=32, demos_per_task=2, tasks=("StackCup",)
    )
    return load_demos(out, "in_domain", 8, 16, test_set=True)


def test_drift_report_on_a_tiny_model(demos):
    torch.manual_seed(0)
    model = build_model(with_method(preset("tiny"), "faf")).eval()
    with torch.no_grad():  # adaLN-Zero outputs zeros at init: perturb to make it a real field
        for p in model.trunk.parameters():
            p.add_(0.05 * torch.randn_like(p))
    report = drift_report(model, demos, metric_px=256.0, deltas_px=(3.0,))
    assert report["steps"] == list(range(1, 8))
    assert report["samples"] == sum(demos.point_is_ee.any(1))
    # step 1 starts from the query = Ξ_0 in both: free and teacher-forced runs agree there
    assert report["free_px"][0] == pytest.approx(report["one_step_px"][0], rel=1e-5)
    # from step 2 the generated history differs from the ground truth (a random model drifts)
    assert report["free_px"][-1] != pytest.approx(report["one_step_px"][-1], rel=1e-3)
    assert len(report["gain"]["3.0"]) == 7
    assert "free px" in format_report("tiny", "in_domain", report)
    with pytest.raises(ValueError, match="region"):
        drift_report(model, demos, region="ee_heuristic")
