"""Drift and learned-gain diagnostics of Flow as Flow (agents/drift.py)."""

from __future__ import annotations

import json

import imageio.v2 as imageio
import numpy as np
import pytest
import torch
from run_helpers import copy_run_with, load_script

from faf_sim.agents.flow.config import preset, with_method
from faf_sim.agents.flow.dataset import load_demos
from faf_sim.agents.flow.drift import (
    drift_report,
    feedback_gain,
    format_kick_report,
    format_report,
    kick_report,
)
from faf_sim.agents.flow.evaluate import batches
from faf_sim.agents.flow.models import build_model
from faf_sim.agents.flow.synthetic_data import write_synthetic_dataset
from faf_sim.cli import main
from faf_sim.eval.kick_plot import PANEL_W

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


def _random_tiny_faf():
    torch.manual_seed(0)
    model = build_model(with_method(preset("tiny"), "faf")).eval()
    with torch.no_grad():  # adaLN-Zero outputs zeros at init: perturb to make it a real field
        for p in model.trunk.parameters():
            p.add_(0.05 * torch.randn_like(p))
    return model


def test_generation_offsets_displace_the_history(demos):
    model = _random_tiny_faf()
    batch = next(batches(demos, 4, "cpu"))
    plain = model.generate(batch)
    zero = model.generate(batch, offsets=torch.zeros_like(batch["tracks"]))
    assert torch.equal(plain, zero)
    offsets = torch.zeros_like(batch["tracks"])
    offsets[:, 3] = 0.1
    kicked = model.generate(batch, offsets=offsets)
    uncached = model.generate(batch, offsets=offsets, use_cache=False)
    torch.testing.assert_close(kicked, uncached, atol=1e-5, rtol=0)
    assert torch.equal(kicked[:, :3], plain[:, :3])  # earlier steps untouched
    torch.testing.assert_close(kicked[:, 3] - plain[:, 3], offsets[:, 3], atol=1e-6, rtol=0)
    assert not torch.allclose(kicked[:, 4], plain[:, 4] + 0.1, atol=1e-4)  # the model reacts


class _PullToQuery:
    """A stand-in for a Flow as Flow model: X_{h+1} = X_h + g (query − X_h), so a kick of
    the history decays by (1 − g) per step."""

    horizon = 8

    def __init__(self, gain):
        self.gain = gain

    def context(self, batch):
        return None

    def generate(self, batch, ctx=None, offsets=None):
        x = batch["query"]
        flow = [x]
        for h in range(self.horizon - 1):
            step = flow[-1] + self.gain * (x - flow[-1])
            flow.append(step if offsets is None else step + offsets[:, h + 1])
        return torch.stack(flow, 1)


@pytest.mark.parametrize("gain", [0.0, 0.3, 1.0])
def test_kick_residual_follows_the_pull(demos, gain):
    report = kick_report(_PullToQuery(gain), demos, kicks_px=(5.0, 40.0), kick_step=2)
    assert report["steps"] == [2, 3, 4, 5, 6, 7]
    expected = [(1 - gain) ** j for j in range(6)]
    for d in ("5.0", "40.0"):
        assert report["residual"][d] == pytest.approx(expected, abs=1e-5)
        assert len(report["ade_increase_per_sample"][d]) == report["samples"]
    # triangle inequality: a point's ADE moves by at most the kick left at each step, averaged
    # over the H steps (steps 0..7), and the kick only reaches the region's points
    bound = 40.0 * sum(expected) / 8
    increase = report["ade_increase_per_sample"]["40.0"]
    assert max(abs(v) for v in increase) <= bound + 1e-6
    assert max(abs(v) for v in increase) > 0.0


def test_kick_report_on_a_tiny_model(demos):
    model = _random_tiny_faf()
    report = kick_report(model, demos, kicks_px=(10.0,), kick_step=1)
    assert report["samples"] == sum(demos.point_is_ee.any(1))
    assert report["residual"]["10.0"][0] == pytest.approx(1.0, abs=1e-4)  # the kick itself
    assert len(report["residual"]["10.0"]) == 7
    assert "kick  10.0 px" in format_kick_report("tiny", "in_domain", report)
    with pytest.raises(ValueError, match="kick_step"):
        kick_report(model, demos, kick_step=8)
    with pytest.raises(ValueError, match="region"):
        kick_report(model, demos, region="ee_heuristic")


def test_drift_script_kicks_two_runs_on_the_same_kicks(tmp_path, monkeypatch):
    monkeypatch.setenv("FAF_SIM_CACHE", str(tmp_path / "cache"))
    train = write_synthetic_dataset(
        tmp_path / "train", image_px=32, demos_per_task=4, tasks=("BinPicking", "StackCup")
    )
    test = write_synthetic_dataset(
        tmp_path / "test",
        image_px=32,
        demos_per_task=2,
        tasks=("BinPicking", "StackCup"),
        seed_start=100,
    )
    common = ["--data", str(train), "--preset", "tiny", "--steps", "2", "--no-progress"]
    runs = [tmp_path / "faf", tmp_path / "faf_k0"]
    assert main(["train-flow", "--method", "faf", "--out", str(runs[0]), *common]) == 0
    assert main(["train-flow", "--method", "faf", "--k", "0", "--out", str(runs[1]), *common]) == 0
    out = tmp_path / "kick.json"
    script = load_script("flow_drift")
    argv = ["--runs", ",".join(map(str, runs)), "--data", str(train), "--test-data", str(test)]
    png = tmp_path / "kick.png"
    kick_args = ["--kicks", "10,30", "--no-drift", "--json", str(out), "--png", str(png)]
    assert script.main([*argv, *kick_args]) == 0
    picture = imageio.imread(png)
    assert picture.shape[1] == 2 * PANEL_W and picture.std() > 0  # a panel per kick size
    result = json.loads(out.read_text())
    first = result["runs"][str(runs[0])]
    assert "in_domain" not in first  # --no-drift: no drift report
    assert first["kick"]["in_domain"]["residual"]["10.0"][0] == pytest.approx(1.0, abs=1e-4)
    versus = result["kick_vs_first"][str(runs[1])]["in_domain"]["10.0"]
    assert versus["increase"]["n"] == first["kick"]["in_domain"]["samples"]
    second = result["runs"][str(runs[1])]["kick"]["in_domain"]
    kicked = np.mean(second["ade_per_sample"]) + np.mean(
        second["ade_increase_per_sample"]["10.0"]
    )  # the kicked ADE of the second run, rebuilt from the per-sample lists
    assert kicked == pytest.approx(second["kicked_ade_px"]["10.0"], rel=1e-9)
    first_kicked = first["kick"]["in_domain"]["kicked_ade_px"]["10.0"]
    assert versus["kicked_ade"]["diff"] == pytest.approx(kicked - first_kicked, abs=1e-9)
    with pytest.raises(SystemExit):
        script.main([*argv, "--no-drift"])  # nothing left to measure
    # a run of another horizon has other samples to pair with: refused before any kick
    longer = copy_run_with(runs[1], tmp_path / "faf_h", "flow", horizon=5)
    refused = tmp_path / "refused.json"
    argv = ["--runs", f"{runs[0]},{longer}", "--data", str(train), "--test-data", str(test)]
    with pytest.raises(ValueError, match="flow.horizon 5"):
        script.main([*argv, "--kicks", "10", "--no-drift", "--json", str(refused)])
    assert not refused.exists()
