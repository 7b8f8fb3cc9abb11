"""Flow data, training loop, checkpoints and the train/eval/show/bench-flow commands."""

from __future__ import annotations

import json
import os
from dataclasses import replace
from pathlib import Path

import cv2
import h5py
import numpy as np
import pytest
import torch
from run_helpers import copy_run_with, set_ddp_env

from faf_sim.agents.common.checkpoint import CHECKPOINT_NAME
from faf_sim.agents.common.data_record import read_record
from faf_sim.agents.common.train import EMA, lr_factor
from faf_sim.agents.flow.config import preset, with_method
from faf_sim.agents.flow.dataset import (
    FlowDataset,
    frame_indices,
    load_demos,
    to_normalized,
    to_pixels,
)
from faf_sim.agents.flow.evaluate import predict, run_summary, score
from faf_sim.agents.flow.models import build_model, load_run
from faf_sim.agents.flow.synthetic_data import write_task_file
from faf_sim.agents.flow.train_data import demos_digest
from faf_sim.agents.flow.training import train_flow as train
from faf_sim.cli import main
from faf_sim.eval.flow_metrics import static_flow

torch.set_num_threads(1)  # the machine is shared: more threads only contend
R = 32  # synthetic image size [px]
ZERO_SHOT = ("StackCup",)


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory) -> Path:
    """BinPicking: 10 demos (8 train, 1 valid, 1 test); StackCup: 3 demos, held out."""
    out = tmp_path_factory.mktemp("flow_data")
    write_task_file(out / "BinPicking.hdf5", "BinPicking", 10, R)
    write_task_file(out / "StackCup.hdf5", "StackCup", 3, R)
    return out


def _cfg(method="faf", steps=4, **flow):
    cfg = with_method(preset("tiny"), method, **flow)
    return replace(
        cfg,
        train=replace(cfg.train, steps=steps, ckpt_every=1000, log_every=1),
        data=replace(cfg.data, zero_shot_tasks=ZERO_SHOT),
    )


def test_synthetic_file_follows_the_data_contract(data_dir):
    with h5py.File(data_dir / "BinPicking.hdf5", "r") as f:
        assert json.loads(f["data"].attrs["env_args"])["env_name"] == "faf_sim/BinPicking-v0"
        g = f["data/demo_3"]
        t = int(g.attrs["num_samples"])
        n = g["flow/query_uv"].shape[0]
        expected = {
            "actions": ((t, 8), np.float32),
            "obs/head_fixed_rgb": ((t + 1, R, R, 3), np.uint8),
            "ee_mask": ((R, R), np.uint8),
            "goal_rgb": ((R, R, 3), np.uint8),
            "flow/tracks": ((t + 1, n, 2), np.float32),
            "flow/visible": ((t + 1, n), np.bool_),
            "flow/query_uv": ((n, 2), np.float32),
            "flow/point_body": ((n,), np.int32),
            "flow/point_is_ee": ((n,), np.bool_),
            "flow/K": ((3, 3), np.float64),
            "flow/T_world_cam": ((4, 4), np.float64),
        }
        for key, (shape, dtype) in expected.items():
            assert g[key].shape == shape and g[key].dtype == dtype, key
        assert g["states"].shape[0] == t + 1 and g["states"].dtype == np.float64
        assert n == 100 and int(g.attrs["seed"]) == 3 and g.attrs["instruction"]
        success = int(g.attrs["success_step"])
        assert 0 < success <= t
        np.testing.assert_array_equal(g["goal_rgb"][()], g["obs/head_fixed_rgb"][success])
        tracks, query = g["flow/tracks"][()], g["flow/query_uv"][()]
        is_ee = g["flow/point_is_ee"][()]
        np.testing.assert_array_equal(tracks[0], query)
        uv = np.floor(query[is_ee]).astype(int)
        assert is_ee.any() and (g["ee_mask"][()][uv[:, 1], uv[:, 0]] == 1).all()
        assert np.abs(tracks[success, is_ee] - query[is_ee]).max() > 2.0  # the gripper moves
        static = np.broadcast_to(query[~is_ee], tracks[:, ~is_ee].shape)
        np.testing.assert_array_equal(tracks[:, ~is_ee], static)  # the background stays
        names = {
            key: [s.decode() for s in f["mask"][key][()]] for key in ("train", "valid", "test")
        }
        assert names["test"] == ["demo_9"] and names["valid"] == ["demo_8"]
        assert len(names["train"]) == 8


def test_frame_indices_are_rounded_linspace():
    np.testing.assert_array_equal(frame_indices(10, 8), [0, 1, 3, 4, 6, 7, 9, 10])
    np.testing.assert_array_equal(frame_indices(7, 8), np.arange(8))
    assert frame_indices(43, 8)[-1] == 43


def test_splits_hold_out_seeds_and_tasks(data_dir):
    train_set = load_demos(data_dir, "train", 8, R, ZERO_SHOT)
    assert set(train_set.task) == {"BinPicking"} and len(train_set) == 8
    assert "demo_9" not in train_set.demo
    in_domain = load_demos(data_dir, "in_domain", 8, R, ZERO_SHOT)
    assert in_domain.demo == ["demo_9"] and in_domain.task == ["BinPicking"]
    zero_shot = load_demos(data_dir, "zero_shot", 8, R, ZERO_SHOT)
    assert zero_shot.task == ["StackCup"] * 3 and zero_shot.demo == ["demo_0", "demo_1", "demo_2"]
    with_all = load_demos(data_dir, "train", 8, R, ())
    assert set(with_all.task) == {"BinPicking", "StackCup"}
    with h5py.File(data_dir / "BinPicking.hdf5", "r") as f:
        g = f["data/demo_9"]
        idx = frame_indices(int(g.attrs["success_step"]), 8)
        np.testing.assert_array_equal(in_domain.tracks_px[0], g["flow/tracks"][()][idx])


def test_dataset_samples_are_normalized(data_dir):
    demos = load_demos(data_dir, "train", 8, 16, ZERO_SHOT)  # resized to 16 px
    sample = FlowDataset(demos)[0]
    assert sample["image"].shape == (4, 16, 16) and sample["goal"].shape == (3, 16, 16)
    assert set(torch.unique(sample["image"][3]).tolist()) <= {0.0, 1.0}
    assert sample["tracks"].shape == (8, 100, 2) and sample["tracks"].abs().max() <= 1.0
    torch.testing.assert_close(sample["query"], sample["tracks"][0])
    px = demos.tracks_px[0]
    np.testing.assert_allclose(to_pixels(to_normalized(px, R), R), px, atol=1e-5)
    assert to_normalized(np.array([0.0, R / 2, R]), R).tolist() == [-1.0, 0.0, 1.0]


def test_lr_schedule_and_ema():
    assert lr_factor(0, 10, 100) == pytest.approx(0.1)
    assert lr_factor(9, 10, 100) == pytest.approx(1.0)
    assert lr_factor(55, 10, 100) == pytest.approx(0.5)
    assert lr_factor(100, 10, 100) == pytest.approx(0.0, abs=1e-12)
    net = torch.nn.Linear(1, 1, bias=False)
    torch.nn.init.zeros_(net.weight)
    ema = EMA(net, decay=0.5)
    with torch.no_grad():
        net.weight.fill_(1.0)
    ema.update(net, step=100)  # ramp (101/110) > 0.5: decay 0.5
    assert ema.model.weight.item() == pytest.approx(0.5)


@pytest.mark.slow  # faf, fm: ~1 min each; diffusion ~7 min (1000 steps)
@pytest.mark.parametrize(
    "method, steps",
    [
        ("faf", 150),
        ("fm", 200),
        # The DDPM baseline learns slowly per step. Against the static 63.16 px (raw query
        # coordinates, the presets'): 63.00 px after 200 steps, 63.35 after 400, 61.76 after
        # 1000. Thin margin; see results/flow_600/README.md.
        ("diffusion", 1000),
    ],
)
def test_each_method_overfits_eight_samples(data_dir, tmp_path, method, steps):
    """Tiny preset (16 px) on the 8 training demos: EE ADE below the static prediction's."""
    cfg = _cfg(method, steps)
    cfg = replace(cfg, train=replace(cfg.train, log_every=50))
    train(cfg, data_dir, tmp_path / method, progress=False)
    model, cfg = load_run(tmp_path / method)
    demos = load_demos(data_dir, "train", 8, R, ZERO_SHOT)
    learned = score(predict(model, demos, 8), demos, cfg)["ee_exact"]["ade"]
    static = score(static_flow(demos.tracks_px[:, 0], 8), demos, cfg)["ee_exact"]["ade"]
    assert learned < static, (learned, static)


def test_save_load_gives_identical_outputs(data_dir, tmp_path):
    cfg = _cfg("fm", steps=2)
    train(cfg, data_dir, tmp_path / "run", progress=False)
    state = torch.load(tmp_path / "run" / CHECKPOINT_NAME, weights_only=False)
    fresh = build_model(cfg)
    fresh.load_state_dict(state["ema"])
    loaded, loaded_cfg = load_run(tmp_path / "run")
    assert loaded_cfg == cfg
    dataset = FlowDataset(load_demos(data_dir, "train", 8, R, ZERO_SHOT))
    batch = next(iter(torch.utils.data.DataLoader(dataset, batch_size=2)))
    outs = [
        m.eval().generate(batch, steps=5, generator=torch.Generator().manual_seed(3))
        for m in (fresh, loaded)
    ]
    assert torch.equal(outs[0], outs[1])
    untrained = build_model(cfg).eval()
    other = untrained.generate(batch, steps=5, generator=torch.Generator().manual_seed(3))
    assert not torch.equal(outs[0], other)


def test_run_records_its_training_data_and_refuses_other_data_on_resume(data_dir, tmp_path):
    cfg = _cfg("faf", steps=2)
    train(cfg, data_dir, tmp_path / "run", stop_after=1, progress=False)
    record = read_record(tmp_path / "run")
    demos = load_demos(data_dir, "train", cfg.flow.horizon, cfg.model.image_size, ZERO_SHOT)
    assert record["samples"] == len(demos) == 8 and record["recorded_at_step"] == 0
    assert record["tasks"] == {"BinPicking": {"samples": 8, "seeds": list(range(8))}}
    assert record["sha256"] == demos_digest(demos)
    # other data: one more BinPicking demo, so another training split
    other = tmp_path / "other"
    other.mkdir()
    write_task_file(other / "BinPicking.hdf5", "BinPicking", 11, R)
    with pytest.raises(ValueError, match="was trained on"):
        train(cfg, other, tmp_path / "run", progress=False)
    assert torch.load(tmp_path / "run" / CHECKPOINT_NAME, weights_only=False)["step"] == 1
    train(cfg, data_dir, tmp_path / "run", progress=False)  # the same data resumes
    summary = run_summary(tmp_path / "run", cfg)["data"]
    assert summary["samples"] == 8 and summary["samples_per_task"] == {"BinPicking": 8}


# shift 0 is the simpler case of shift 2 (augmentation drawn from the resumed RNG too): slow
@pytest.mark.parametrize("shift_px", [pytest.param(0, marks=pytest.mark.slow), 2])
def test_resume_matches_uninterrupted_run(data_dir, tmp_path, shift_px):
    cfg = _cfg("faf", steps=4)
    cfg = replace(cfg, train=replace(cfg.train, shift_px=shift_px))
    train(cfg, data_dir, tmp_path / "straight", progress=False)
    train(cfg, data_dir, tmp_path / "resumed", stop_after=2, progress=False)
    assert torch.load(tmp_path / "resumed" / CHECKPOINT_NAME, weights_only=False)["step"] == 2
    summary = train(cfg, data_dir, tmp_path / "resumed", progress=False)
    assert summary["step"] == 4
    a = torch.load(tmp_path / "straight" / CHECKPOINT_NAME, weights_only=False)
    b = torch.load(tmp_path / "resumed" / CHECKPOINT_NAME, weights_only=False)
    for key in a["model"]:
        torch.testing.assert_close(a["model"][key], b["model"][key], rtol=0, atol=1e-6)
    rows = (tmp_path / "resumed" / "loss.csv").read_text().strip().splitlines()[1:]
    assert [int(r.split(",")[0]) for r in rows] == [1, 2, 3, 4]
    with pytest.raises(ValueError, match="another config"):
        other = replace(cfg, train=replace(cfg.train, steps=5))
        train(other, data_dir, tmp_path / "resumed", progress=False)


def test_resume_mid_epoch_matches_uninterrupted_run(data_dir, tmp_path):
    # 8 samples at batch 4: two steps an epoch, so step 3 stops inside one. The new epoch
    # iterator's draw from the global RNG must not shift the noise the resumed steps see.
    cfg = _cfg("fm", steps=6)
    cfg = replace(cfg, train=replace(cfg.train, batch_size=4))
    train(cfg, data_dir, tmp_path / "straight", progress=False)
    train(cfg, data_dir, tmp_path / "resumed", stop_after=3, progress=False)
    train(cfg, data_dir, tmp_path / "resumed", progress=False)
    a = (tmp_path / "straight" / "loss.csv").read_text().strip().splitlines()[1:]
    b = (tmp_path / "resumed" / "loss.csv").read_text().strip().splitlines()[1:]
    assert [r.split(",")[:2] for r in a] == [r.split(",")[:2] for r in b]
    a = torch.load(tmp_path / "straight" / CHECKPOINT_NAME, weights_only=False)["model"]
    b = torch.load(tmp_path / "resumed" / CHECKPOINT_NAME, weights_only=False)["model"]
    for key in a:
        torch.testing.assert_close(a[key], b[key], rtol=0, atol=0)


def test_snapshots_keep_the_run_at_their_steps_and_leave_the_training_alone(data_dir, tmp_path):
    cfg = _cfg("faf", steps=4)
    train(cfg, data_dir, tmp_path / "plain", progress=False)
    train(cfg, data_dir, tmp_path / "run", progress=False, snapshot_steps=(1, 3))
    plain = torch.load(tmp_path / "plain" / CHECKPOINT_NAME, weights_only=False)
    final = torch.load(tmp_path / "run" / CHECKPOINT_NAME, weights_only=False)
    for key in plain["model"]:
        assert torch.equal(plain["model"][key], final["model"][key]), key
    snaps = sorted(p.name for p in (tmp_path / "run" / "snapshots").iterdir())
    assert snaps == ["run_step1", "run_step3"]
    snap = tmp_path / "run" / "snapshots" / "run_step3"
    state = torch.load(snap / CHECKPOINT_NAME, weights_only=False)
    assert state["step"] == 3
    assert any(not torch.equal(state["ema"][k], final["ema"][k]) for k in final["ema"])
    model, snap_cfg = load_run(snap)
    assert snap_cfg == cfg
    summary = run_summary(snap, snap_cfg)
    assert summary["trained_steps"] == 3 and summary["data"]["samples"] == 8
    with pytest.raises(ValueError, match=r"snapshot steps \[4\]"):
        train(cfg, data_dir, tmp_path / "bad", progress=False, snapshot_steps=(2, 4))


def _log_steps_and_losses(path: Path) -> list[tuple[int, float]]:
    rows = path.read_text().strip().splitlines()[1:]
    return [(int(r.split(",")[0]), float(r.split(",")[1])) for r in rows]


def test_snapshot_between_log_and_checkpoint_steps_keeps_the_runs_log_and_saves(
    data_dir, tmp_path, monkeypatch
):
    """A snapshot at a step that is neither a log nor a checkpoint step: the run's loss.csv is
    that of a run without snapshots, the run's checkpoint is written only at its own steps, and
    the snapshot's log ends with a row for the steps since the last logged one."""
    import faf_sim.agents.common.train as train_module

    cfg = _cfg("faf", steps=4)
    cfg = replace(cfg, train=replace(cfg.train, log_every=2, ckpt_every=2))
    train(cfg, data_dir, tmp_path / "plain", progress=False)
    saved_at = []
    real_save = train_module.save_checkpoint

    def counting_save(run_dir, state):
        saved_at.append(state["step"])
        return real_save(run_dir, state)

    monkeypatch.setattr(train_module, "save_checkpoint", counting_save)
    train(cfg, data_dir, tmp_path / "run", progress=False, snapshot_steps=(3,))
    assert saved_at == [2, 4]  # the snapshot at 3 saved only itself
    plain_log = _log_steps_and_losses(tmp_path / "plain" / "loss.csv")
    assert [step for step, _ in plain_log] == [2, 4]
    assert _log_steps_and_losses(tmp_path / "run" / "loss.csv") == plain_log
    snap_log = _log_steps_and_losses(tmp_path / "run" / "snapshots" / "run_step3" / "loss.csv")
    assert [step for step, _ in snap_log] == [2, 3] and snap_log[0] == plain_log[0]
    snap = torch.load(
        tmp_path / "run" / "snapshots" / "run_step3" / CHECKPOINT_NAME, weights_only=False
    )
    assert snap["step"] == 3


def test_checkpoint_steps_between_log_rows_train_through(data_dir, tmp_path):
    """Checkpoints more often than loss rows (no snapshots): every step saves, rows at 3, 4."""
    cfg = _cfg("faf", steps=4)
    cfg = replace(cfg, train=replace(cfg.train, log_every=3, ckpt_every=1))
    assert train(cfg, data_dir, tmp_path / "run", progress=False)["step"] == 4
    assert [s for s, _ in _log_steps_and_losses(tmp_path / "run" / "loss.csv")] == [3, 4]


def test_cli_stop_after_ends_the_call_and_a_rerun_goes_on(tmp_path, monkeypatch, capsys):
    """--stop-after: the call ends at that step of the --steps schedule, checkpointed and
    saying so; the same command without it trains on to the schedule's end."""
    monkeypatch.setenv("FAF_SIM_CACHE", str(tmp_path / "cache"))
    run = tmp_path / "faf"
    argv = ["train-flow", "--method", "faf", "--data", "synthetic:32:3", "--preset", "tiny"]
    argv += ["--steps", "3", "--no-progress", "--out", str(run)]
    assert main([*argv, "--stop-after", "2"]) == 0
    assert "stopped at step 2 of 3, rerun without --stop-after" in capsys.readouterr().out
    assert torch.load(run / CHECKPOINT_NAME, weights_only=False)["step"] == 2
    assert json.loads((run / "train_summary.json").read_text())["steps"] == 3
    assert main(argv) == 0
    assert "trained faf to step 3, last loss" in capsys.readouterr().out
    assert torch.load(run / CHECKPOINT_NAME, weights_only=False)["step"] == 3


def test_cli_image_size_sets_the_models_input_side(tmp_path, monkeypatch, capsys):
    """--image-size: the run's encoders see images of that side (recorded in its config),
    resized from the data's; resuming without the option is refused, not trained at another."""
    monkeypatch.setenv("FAF_SIM_CACHE", str(tmp_path / "cache"))
    run = tmp_path / "faf"
    argv = ["train-flow", "--data", "synthetic:32:3", "--preset", "tiny", "--steps", "2"]
    argv += ["--no-progress", "--out", str(run)]
    assert main([*argv, "--image-size", "32"]) == 0
    assert json.loads((run / "config.json").read_text())["model"]["image_size"] == 32
    assert preset("tiny").model.image_size == 16  # so the option, not the preset, gave 32
    capsys.readouterr()
    assert main(argv) == 2
    assert "model.image_size 16 (the run's: 32)" in capsys.readouterr().err


def test_cli_train_eval_show_end_to_end(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("FAF_SIM_CACHE", str(tmp_path / "cache"))
    data = "synthetic:32:3"
    run = tmp_path / "faf"
    common = ["--data", data, "--preset", "tiny", "--steps", "2", "--no-progress"]
    assert main(["train-flow", "--method", "faf", "--out", str(run), *common]) == 0
    assert (run / "config.json").exists() and (run / "loss.csv").exists()
    out = tmp_path / "results" / "flow.json"
    args = ["eval-flow", "--runs", str(run), "--data", data, "--json", str(out)]
    assert main([*args, "--timing-repeats", "2", "--no-curve"]) == 0
    results = json.loads(out.read_text())
    assert set(results["methods"]) == {"faf", "static"}
    for entry in results["methods"].values():
        assert isinstance(entry["ms"], float)
        for split in ("in_domain", "zero_shot"):
            for region in ("all", "ee_exact", "ee_heuristic"):
                assert set(entry[split][region]) >= {"ade", "fde", "ltdr"}
    assert results["meta"]["samples"]["zero_shot"] == 9  # 3 held-out tasks x 3 demos
    assert results["meta"]["command"].startswith("faf-sim ")  # sys.argv of the real CLI
    assert results["methods"]["faf"]["train"]["trained_steps"] == 2
    assert results["methods"]["faf"]["train"]["preset"] == "tiny"
    assert "| faf |" in out.with_suffix(".md").read_text()
    png = tmp_path / "flow.png"
    assert main(["show-flow", "--runs", str(run), "--data", data, "--out", str(png)]) == 0
    picture = cv2.imread(str(png))
    assert picture.shape == (2 * R * 4, 7 * R * 4, 3)  # I, G, GT, faf | 7 intermediate steps
    # one input image for every run: a run trained on another image size is refused
    other = copy_run_with(run, tmp_path / "faf_64", "model", image_size=2 * R)
    png.unlink()
    capsys.readouterr()
    assert main(["show-flow", "--runs", f"{run},{other}", "--data", data, "--out", str(png)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"faf-sim show-flow: error: {other} cannot be compared with {run}")
    assert "model.image_size" in err
    assert not png.exists()


@pytest.mark.slow
def test_bench_flow_prints_one_json_line(capsys):
    assert main(["bench-flow", "--preset", "tiny", "--repeats", "2", "--warmup", "1"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    result = json.loads(line)
    assert set(result) == {"faf_ms", "fm_ms", "diffusion_ms"}
    assert result["faf_ms"] < result["diffusion_ms"]


def _ddp_worker(rank: int, world: int, data_dir: str, out: str, port: int):
    set_ddp_env(rank, world, port)
    torch.set_num_threads(1)
    cfg = _cfg("faf", steps=2)
    train(cfg, data_dir, out, device="cpu", progress=False)
    torch.distributed.barrier()
    torch.distributed.destroy_process_group()


@pytest.mark.slow
def test_ddp_training_with_two_processes(data_dir, tmp_path):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    torch.multiprocessing.spawn(
        _ddp_worker, args=(2, str(data_dir), str(tmp_path / "ddp"), port), nprocs=2, join=True
    )
    state = torch.load(tmp_path / "ddp" / CHECKPOINT_NAME, weights_only=False)
    assert state["step"] == 2 and len(state["rng"]) == 2
    assert not torch.equal(state["rng"][0], state["rng"][1])  # ranks draw their own noise


@pytest.mark.slow  # ~1 min: bench-flow, three short trainings and the policy benches (tiny preset)
def test_device_paper_check_script_runs_its_cpu_smoke_path(tmp_path):
    import subprocess

    script = Path(__file__).resolve().parents[1] / "scripts" / "device_paper_check.sh"
    env = dict(os.environ, OUT=str(tmp_path), PRESET="tiny", DEVICE="cpu", STEPS="3")
    env.update(BATCH="8", DIFFUSION_BATCH="4", POLICY_GOAL_BATCH="4")
    env.update(FAF_SIM_CACHE=str(tmp_path / "cache"))
    subprocess.run(["bash", str(script)], env=env, check=True, capture_output=True)
    bench = json.loads((tmp_path / "bench_flow.json").read_text())
    assert set(bench) == {"faf_ms", "fm_ms", "diffusion_ms"}
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary) == {"faf", "fm", "diffusion"}
    assert summary["diffusion"]["batch_size"] == 4 and summary["faf"]["batch_size"] == 8
    assert all(entry["timed_steps"] == 3 and entry["s_per_step"] > 0 for entry in summary.values())
    # the policy's figures: a call at batch 1, training steps of the flow and goal policies
    assert not list(tmp_path.glob("*.failed"))
    assert json.loads((tmp_path / "bench_policy.json").read_text())["policy_ms"] > 0
    for cond, batch in (("flow", 8), ("goal", 4)):
        train = json.loads((tmp_path / f"bench_train_{cond}.json").read_text())
        assert train["cond"] == cond and train["batch"] == batch and train["image_px"] == 32
        assert train["hours_for_preset_steps"] > 0
