"""Mixed precision in the one training loop (TrainConfig.precision): bfloat16 autocast with
float32 weights, for the flow models and the policies alike, and float32 inference after it."""

from __future__ import annotations

import json
import warnings
from dataclasses import replace

import numpy as np
import pytest
import torch

from faf_sim.agents.common import train as train_module
from faf_sim.agents.common.checkpoint import CHECKPOINT_NAME
from faf_sim.agents.common.train import forward_precision, in_precision, warn_if_emulated_bf16
from faf_sim.agents.common.train_config import BF16_MIN_IMAGE_PX, PRECISIONS, TrainConfig
from faf_sim.agents.flow.config import preset as flow_preset
from faf_sim.agents.flow.synthetic_data import write_task_file
from faf_sim.agents.flow.training import train_flow
from faf_sim.agents.policy.actions import ACTION_DIM
from faf_sim.agents.policy.actor import load_policy
from faf_sim.agents.policy.benchmark import random_batch
from faf_sim.agents.policy.config import load_config
from faf_sim.agents.policy.config import preset as policy_preset
from faf_sim.agents.policy.model import ChunkPolicy
from faf_sim.agents.policy.training import train_policy
from faf_sim.cli import main

torch.set_num_threads(1)
R_PX = 32


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    """Demos with the policy's cameras (CloseDrawer, 3) and a flow task's (BinPicking, 10)."""
    out = tmp_path_factory.mktemp("precision_data")
    write_task_file(out / "CloseDrawer.hdf5", "CloseDrawer", 3, R_PX, policy_obs=True)
    return out


def _policy_cfg(precision: str, steps: int = 3):
    cfg = replace(policy_preset("tiny", "goal"), tasks=("CloseDrawer",))
    cfg = replace(cfg, model=replace(cfg.model, image_size=BF16_MIN_IMAGE_PX))
    return replace(cfg, train=replace(cfg.train, steps=steps, batch_size=4, precision=precision))


def test_an_unknown_precision_and_bf16_below_its_image_size_are_refused_by_name():
    with pytest.raises(ValueError, match="precision 'fp16'.*fp32, bf16, bf16-encoders"):
        TrainConfig(precision="fp16")
    assert TrainConfig().precision == "fp32"  # runs from before the option read as float32
    for cfg in (policy_preset("tiny", "flow"), flow_preset("tiny")):  # 16 px
        with pytest.raises(ValueError, match="at least 32 px, not 16"):
            replace(cfg, train=replace(cfg.train, precision="bf16"))


def test_bf16_weight_gradients_of_a_stride_2_convolution_repeat_from_2x2_maps_on():
    """The kernel fault BF16_MIN_IMAGE_PX keeps runs away from: over a 1x1 map the bfloat16
    weight gradient of ResNet-18's layer4 entry differs between two identical calls."""
    conv = torch.nn.Conv2d(256, 512, 3, stride=2, padding=1, bias=False)
    side = BF16_MIN_IMAGE_PX // 16  # layer4's input side at the smallest allowed image
    x = torch.randn(16, 256, side, side, generator=torch.Generator().manual_seed(0))
    grads = []
    for _ in range(3):
        conv.weight.grad = None
        with torch.autocast("cpu", dtype=torch.bfloat16):
            y = conv(x)
        y.float().sum().backward()
        grads.append(conv.weight.grad.clone())
    assert all(torch.isfinite(g).all() and torch.equal(g, grads[0]) for g in grads)


def test_bf16_changes_the_arithmetic_keeps_float32_weights_and_resumes_exactly(data, tmp_path):
    runs = {}
    for precision in PRECISIONS:
        summary = train_policy(_policy_cfg(precision), data, tmp_path / precision, progress=False)
        assert summary["step"] == 3 and np.isfinite(summary["loss"])
        runs[precision] = torch.load(tmp_path / precision / CHECKPOINT_NAME, weights_only=False)
    assert runs["bf16"]["config"]["train"]["precision"] == "bf16"
    for key, value in runs["bf16"]["model"].items():  # master weights and EMA stay float32
        if value.dtype.is_floating_point:
            assert value.dtype == runs["bf16"]["ema"][key].dtype == torch.float32, key
    # the same seed and batches: only the forward pass's rounding tells the two runs apart
    for a, b in [("fp32", "bf16"), ("fp32", "bf16-encoders"), ("bf16", "bf16-encoders")]:
        weights = runs[a]["model"]
        assert any(not torch.equal(weights[k], runs[b]["model"][k]) for k in weights), (a, b)
    # exact resume holds under autocast too
    train_policy(_policy_cfg("bf16"), data, tmp_path / "resumed", stop_after=2, progress=False)
    train_policy(_policy_cfg("bf16"), data, tmp_path / "resumed", progress=False)
    resumed = torch.load(tmp_path / "resumed" / CHECKPOINT_NAME, weights_only=False)["model"]
    for key, value in runs["bf16"]["model"].items():
        torch.testing.assert_close(resumed[key], value, rtol=0, atol=0)
    # a resume may change the arithmetic (test_divergence.py), nothing else
    lr = _policy_cfg("fp32")
    lr = replace(lr, train=replace(lr.train, lr=1.0))
    with pytest.raises(ValueError, match="another config"):
        train_policy(lr, data, tmp_path / "bf16", progress=False)


def test_bf16_encoders_runs_the_encoders_in_bfloat16_and_the_trunk_in_float32():
    """Under `bf16-encoders` a camera's features come out bfloat16 and the DiT's velocity
    float32; under `bf16` both bfloat16; under fp32 both float32."""
    cfg = _policy_cfg("fp32")
    seen = {}
    for precision in PRECISIONS:
        torch.manual_seed(0)
        model = in_precision(ChunkPolicy(cfg).train(), precision)
        dtypes = []
        model.image_encoders["hand_camera"].register_forward_hook(
            lambda module, inputs, out, dtypes=dtypes: dtypes.append(out.dtype)
        )
        model.trunk.register_forward_hook(
            lambda module, inputs, out, dtypes=dtypes: dtypes.append(out.dtype)
        )
        batch = random_batch(model, torch.Generator().manual_seed(0))
        batch["goal"] = torch.rand(1, 3, cfg.model.image_size, cfg.model.image_size)
        batch["actions"] = torch.zeros(1, cfg.chunk, ACTION_DIM)
        with forward_precision("cpu", precision):
            model.loss(batch)
        seen[precision] = dtypes
    bf16, fp32 = torch.bfloat16, torch.float32
    assert seen == {"fp32": [fp32, fp32], "bf16": [bf16, bf16], "bf16-encoders": [bf16, fp32]}


def test_the_cli_offers_every_precision():
    import argparse

    from faf_sim.commands.training_args import add_training_arguments

    parser = argparse.ArgumentParser()
    add_training_arguments(parser, snapshot_help="")
    (action,) = [a for a in parser._actions if a.dest == "precision"]
    assert tuple(action.choices) == PRECISIONS


def test_a_bf16_policy_run_predicts_float32_chunks(data, tmp_path):
    train_policy(_policy_cfg("bf16", steps=2), data, tmp_path / "run", progress=False)
    model, cfg = load_policy(tmp_path / "run")
    assert cfg.train.precision == "bf16"
    batch = random_batch(model, torch.Generator().manual_seed(0))
    batch["goal"] = torch.rand(1, 3, cfg.model.image_size, cfg.model.image_size)
    chunk = model.predict(batch, generator=torch.Generator().manual_seed(1))
    assert chunk.dtype == torch.float32 and torch.isfinite(chunk).all()


@pytest.mark.parametrize("precision", ["bf16", "bf16-encoders"])
def test_a_flow_model_trains_under_bf16(tmp_path, precision):
    data = tmp_path / "flow_data"
    data.mkdir()
    write_task_file(data / "BinPicking.hdf5", "BinPicking", 10, R_PX)
    cfg = flow_preset("tiny")
    cfg = replace(cfg, model=replace(cfg.model, image_size=BF16_MIN_IMAGE_PX))
    cfg = replace(cfg, train=replace(cfg.train, steps=2, log_every=1, precision=precision))
    cfg = replace(cfg, data=replace(cfg.data, zero_shot_tasks=()))
    summary = train_flow(cfg, data, tmp_path / "run", progress=False)
    assert summary["step"] == 2 and np.isfinite(summary["loss"])


def test_bf16_training_warns_on_a_cpu_without_bfloat16_arithmetic(monkeypatch):
    """Emulated there, ~15 times float32's step time: said before an hour's run becomes a
    day's. Not for fp32, nor where the CPU has it or cannot tell, nor on a GPU."""
    monkeypatch.setattr(train_module, "cpu_has_avx512_bf16", lambda: False)
    for precision in ("bf16", "bf16-encoders"):
        with pytest.warns(UserWarning, match=f"--precision {precision} on a CPU without bfloat16"):
            warn_if_emulated_bf16(precision, "cpu")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_if_emulated_bf16("fp32", "cpu")
        warn_if_emulated_bf16("bf16", "cuda:0")
        for has in (True, None):
            monkeypatch.setattr(train_module, "cpu_has_avx512_bf16", lambda has=has: has)
            warn_if_emulated_bf16("bf16", "cpu")


def test_train_policy_precision_option_reaches_the_run(data, tmp_path, capsys):
    out = tmp_path / "cli"
    args = ["train-policy", "--cond", "goal", "--data", str(data), "--preset", "tiny"]
    args += ["--out", str(out), "--steps", "2", "--batch-size", "4", "--no-progress"]
    # the tiny preset's 16 px: refused by name, before anything is written
    assert main(args + ["--precision", "bf16"]) == 2
    assert "bf16 needs images of at least 32 px, not 16" in capsys.readouterr().err
    assert not out.exists()
    assert main(args + ["--precision", "bf16", "--image-size", "32"]) == 0
    assert load_config(out / "config.json").train.precision == "bf16"
    assert json.loads((out / "config.json").read_text())["train"]["precision"] == "bf16"
    with pytest.raises(SystemExit):
        main(args + ["--precision", "fp16"])
    assert "invalid choice: 'fp16'" in capsys.readouterr().err


def test_a_cli_resume_keeps_the_runs_precision_unless_given(data, tmp_path, capsys):
    out = tmp_path / "cli"
    args = ["train-policy", "--cond", "goal", "--data", str(data), "--preset", "tiny"]
    args += ["--out", str(out), "--steps", "4", "--batch-size", "4", "--no-progress"]
    args += ["--image-size", "32"]
    assert main(args + ["--stop-after", "2", "--precision", "bf16"]) == 0
    capsys.readouterr()
    assert main(args) == 2  # without --precision the preset's fp32 is another config
    assert "train.precision 'fp32' (the run's: 'bf16')" in capsys.readouterr().err
    assert main(args + ["--precision", "fp32"]) == 0  # given: the run goes on in fp32
    assert load_config(out / "config.json").train.precision == "fp32"
    assert torch.load(out / CHECKPOINT_NAME, weights_only=False)["step"] == 4
    log = (out / "loss.csv").read_text().splitlines()
    assert log[0].endswith(",precision") and [r.split(",")[-1] for r in log[1:]] == [
        "bf16",
        "fp32",
    ]


def test_bench_train_prints_every_precisions_step_time(capsys):
    args = ["bench-train", "--preset", "tiny", "--image-size", "32", "--cond", "goal"]
    assert main(args + ["--batch-size", "4", "--repeats", "1", "--warmup", "0"]) == 0
    line = json.loads(capsys.readouterr().out)
    assert line["fp32_step_s"] > 0 and line["bf16_step_s"] > 0 and line["image_px"] == 32
    for p in ("bf16", "bf16_encoders"):
        assert line[f"{p}_over_fp32"] == pytest.approx(
            line[f"{p}_step_s"] / line["fp32_step_s"], 0.05
        )
    assert line["batch"] == 4 and line["cond"] == "goal"
    assert line["cpu_avx512_bf16"] in (True, False)
    # the tiny preset's 100 steps at the faster precision
    fastest = min(line[f"{p}_step_s"] for p in ("fp32", "bf16", "bf16_encoders"))
    assert line["preset_steps"] == 100 and line["device"] == "cpu"
    assert line["hours_for_preset_steps"] == pytest.approx(fastest * 100 / 3600, rel=0.05, abs=2e-3)
    assert "max_memory_allocated_gib" not in line  # a GPU's figure
