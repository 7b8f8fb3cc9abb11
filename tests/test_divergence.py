"""The divergence guard of the training loop (agents/common/divergence.py): calibrated on the
committed runs' loss logs, and stopping a run before its checkpoint is overwritten."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from pathlib import Path

import pytest
import torch

from faf_sim.agents.common.checkpoint import LOSS_LOG_NAME, load_checkpoint
from faf_sim.agents.common.divergence import DivergenceGuard, TrainingDiverged
from faf_sim.agents.common.train import train
from faf_sim.agents.common.train_config import TrainConfig
from faf_sim.cli import main

RESULTS = Path(__file__).resolve().parents[1] / "results"
LONG_BF16 = RESULTS / "closed_loop" / "long_bf16" / "run"
# the bf16 flow policy, its replay from the step-10,800 snapshot, and the replay with its norms
# in float32 (scripts/bf16_probe.py; the guard stopped it as it trained): where the guard stops
# them. The other probes were stopped by hand as they rose, before the guard would.
DIVERGED = {
    LONG_BF16 / "policy_flow" / LOSS_LOG_NAME: 11980,
    LONG_BF16 / "bf16_from10800" / LOSS_LOG_NAME: 12350,
    LONG_BF16 / "probe_fp32_norms" / LOSS_LOG_NAME: 11980,
}


def first_alarm(path: Path, factor: float = 2.0) -> int | None:
    guard = DivergenceGuard(factor)
    with path.open() as f:
        for row in csv.DictReader(f):
            if guard.update(int(row["step"]), float(row["loss"])):
                return int(row["step"])
    return None


def test_the_guard_stops_the_diverged_runs_and_no_committed_healthy_run():
    # their loss: ~0.015 until step 11,500, ~1.0 from 12,600
    assert {path: first_alarm(path) for path in DIVERGED} == DIVERGED
    healthy = [p for p in RESULTS.rglob(LOSS_LOG_NAME) if p not in DIVERGED]
    assert len(healthy) >= 80
    assert [p for p in healthy if first_alarm(p) is not None] == []


def test_guard_arguments_and_non_finite_losses():
    for factor in (-1.0, 0.5, 1.0):
        with pytest.raises(ValueError, match="divergence factor"):
            DivergenceGuard(factor)
    guard = DivergenceGuard(0)  # off: a rise is never an alarm...
    assert all(guard.update(s, 1.0 if s < 300 else 100.0) is None for s in range(10, 600, 10))
    assert "nan" in guard.update(610, math.nan)  # ...a non-finite loss always is
    guard = DivergenceGuard(2.0, window=100)
    # nothing is judged before a window: the loss of a new run falls by orders of magnitude
    assert all(guard.update(s, 10.0 / s) is None for s in range(10, 100, 10))
    assert guard.update(100, 0.1) is None
    assert "times its lowest" in next(
        msg for s in range(110, 1000, 10) if (msg := guard.update(s, 10.0))
    )


@dataclasses.dataclass(frozen=True)
class ToyConfig:
    train: TrainConfig = TrainConfig(
        steps=400, batch_size=4, lr=1e-3, warmup_steps=0, log_every=10, ckpt_every=100
    )

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def to_json(self, path) -> None:
        Path(path).write_text(json.dumps(self.to_dict()))


class RisingLoss(torch.nn.Module):
    """A loss that is 1 for `flat` calls, then rises by 20% a call (a diverging run); a new
    model (a resume) counts its calls from 0 again."""

    def __init__(self, flat: int):
        super().__init__()
        self.w = torch.nn.Parameter(torch.zeros(1))
        self.flat, self.calls = flat, 0

    def forward(self, batch):
        self.calls += 1
        rise = 1.2 ** max(0, self.calls - self.flat)
        return (self.w**2).sum() + float(rise) + 0 * batch["x"].sum()


RECORD = {"data_dir": "toy", "samples": 8, "sha256": "0" * 64, "tasks": {}, "data_mujoco": "4.0.1"}


def toy_train(out, factor, flat=250, stop_after=None, cfg=None):
    dataset = [{"x": torch.zeros(1)} for _ in range(8)]
    return train(
        cfg or ToyConfig(),
        dataset,
        lambda: RisingLoss(flat),
        out,
        RECORD,
        device="cpu",
        progress=False,
        divergence_factor=factor,
        stop_after=stop_after,
    )


def test_a_diverging_run_stops_before_its_checkpoint_is_overwritten(tmp_path):
    out = tmp_path / "run"
    with pytest.raises(TrainingDiverged, match="holds step 200") as err:
        toy_train(out, 2.0)
    stopped = int(str(err.value).split("before saving step ")[1].split(":")[0])
    assert 250 < stopped < 300  # 20% a step doubles the smoothed loss within ~30 steps
    assert load_checkpoint(out)["step"] == 200  # the last one from before the rise
    with (out / LOSS_LOG_NAME).open() as f:
        assert int(list(csv.DictReader(f))[-1]["step"]) == stopped
    assert not (out / "train_summary.json").exists()
    # a rerun resumes from step 200, whose log shows no divergence yet (the rows after it are
    # cut), and trains on: the resumed toy's rise would start 250 calls later, after step 400
    assert toy_train(out, 2.0)["step"] == 400
    # a healthy run of the same schedule is not stopped
    assert toy_train(tmp_path / "healthy", 2.0, flat=10_000)["step"] == 400


def test_a_resumed_run_whose_log_shows_the_divergence_is_refused_unless_off(tmp_path):
    out = tmp_path / "run"
    toy_train(out, 0, stop_after=300)  # guard off: trained through the rise to step 300
    assert load_checkpoint(out)["step"] == 300
    with pytest.raises(TrainingDiverged, match="its loss log says the training loss diverged"):
        toy_train(out, 2.0)
    assert load_checkpoint(out)["step"] == 300  # refused before training a step
    assert toy_train(out, 0)["step"] == 400


def test_cli_divergence_factor_is_checked(capsys):
    for bad in ("0.5", "1", "x"):
        with pytest.raises(SystemExit) as err:
            main(["train-policy", "--data", "nowhere", "--out", "x", "--divergence-factor", bad])
        assert err.value.code == 2
        assert "--divergence-factor" in capsys.readouterr().err


def test_cli_reports_a_diverged_run_and_exits_1(tmp_path, monkeypatch, capsys):
    import faf_sim.agents.flow.training as flow_training

    def diverges(*args, **kwargs):
        assert kwargs["divergence_factor"] == 3.0
        raise TrainingDiverged("runs/x: the training loss diverged")

    monkeypatch.setattr(flow_training, "train_flow", diverges)
    argv = ["train-flow", "--method", "faf", "--data", "synthetic:32:3", "--preset", "tiny"]
    code = main(argv + ["--out", str(tmp_path / "run"), "--divergence-factor", "3"])
    assert code == 1
    assert "faf-sim train-flow: stopped: runs/x: the training loss diverged" in (
        capsys.readouterr().err
    )


def test_a_resume_may_change_the_precision_and_nothing_else(tmp_path):
    out = tmp_path / "run"
    bf16 = ToyConfig(train=dataclasses.replace(ToyConfig().train, precision="bf16"))
    toy_train(out, 0, flat=10_000, stop_after=100, cfg=bf16)
    with pytest.raises(ValueError, match="another config"):
        toy_train(out, 0, flat=10_000, cfg=ToyConfig(train=dataclasses.replace(bf16.train, lr=1)))
    assert toy_train(out, 2.0, flat=10_000, cfg=ToyConfig())["step"] == 400  # fp32 from 100
    with (out / LOSS_LOG_NAME).open() as f:
        precision = {int(r["step"]): r["precision"] for r in csv.DictReader(f)}
    assert {precision[s] for s in range(10, 101, 10)} == {"bf16"}
    assert {precision[s] for s in range(110, 401, 10)} == {"fp32"}
    assert json.loads((out / "config.json").read_text())["train"]["precision"] == "fp32"
