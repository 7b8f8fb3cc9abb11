"""Every faf-sim command answers a user's mistake with one line, `faf-sim <command>: error:
...`, and exit status 2, writes nothing, and shows no traceback (issue 21); a bug still does.

One row per mistake in `MISTAKES`: the argv (paths in braces are the workspace's, below) and a
piece of the message. A new command gets its rows there; `test_every_command_has_rows` fails
until it does. Each row runs in-process and stops before any simulation or training.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import replace
from pathlib import Path

import h5py
import pytest

from faf_sim import __version__
from faf_sim.agents.common.data_record import TRAIN_DATA_NAME
from faf_sim.agents.flow.config import FlowGenConfig
from faf_sim.agents.flow.synthetic_data import write_task_file
from faf_sim.agents.flow.training import training_data
from faf_sim.agents.policy.config import PolicyConfig
from faf_sim.cli import build_parser, main
from faf_sim.commands import bench
from faf_sim.commands.errors import UserError
from faf_sim.commands.train_flow import build_config
from faf_sim.data.writer import VERSIONS_ATTR

R = 16  # image side of the synthetic demos [px]

# (argv, a piece of the error line). argparse's own errors print its usage first.
MISTAKES = [
    # collect
    ("collect --tasks NoSuchTask --out {new}", "unknown task 'NoSuchTask'; known tasks: "),
    ("collect --episodes 0 --out {new}", "argument --episodes: 0 is not >= 1"),
    ("collect --episodes -3 --out {new}", "argument --episodes: -3 is not >= 1"),
    ("collect --prop-contacts stiff --out {new}", "argument --prop-contacts: invalid choice"),
    ("collect --episodes x --out {new}", "'x' is not an integer"),
    ("collect --workers 0 --out {new}", "argument --workers: 0 is not >= 1"),
    ("collect --action-noise -0.01 --out {new}", "argument --action-noise: -0.01 is not >= 0"),
    ("collect --action-noise-tau 0 --out {new}", "argument --action-noise-tau: 0 is not > 0"),
    ("collect --shard 3/2 --out {new}", "shard '3/2' needs n >= 1 and 0 <= i < n"),
    ("collect --shard x --out {new}", "shard 'x' is not of the form i/n"),
    ("collect --shard 3/4 --episodes 2 --out {new}", "--shard 3/4 of --episodes 2 keeps no demos"),
    ("collect --image-size 0 --out {new}", "argument --image-size: 0 is not >= 1"),
    ("collect --grid-size 0 --out {new}", "argument --grid-size: 0 is not >= 1"),
    ("collect --seed-start -1 --out {new}", "argument --seed-start: -1 is not >= 0"),
    ("collect --cameras head_fixed,eye --out {new}", "unknown camera 'eye'; cameras: head_fixed"),
    ("collect --cameras hand_camera,head_fixed --out {new}", "does not start with head_fixed"),
    ("collect --cameras head_fixed,head_fixed --out {new}", "names a camera twice"),
    ("collect --tasks ReachTarget --out {file}", "--out {file}: is a file, not a directory"),
    ("collect --tasks ReachTarget --out {file}/sub", "{file} is a file, not a directory"),
    ("collect --tasks BinPicking --out {data}", "was collected with other settings"),
    ("collect --tasks ReachTarget --out {corrupt_out}", "ReachTarget.hdf5: is not an HDF5 file"),
    ("collect --merge --tasks ReachTarget --out {empty}", "no shard files ReachTarget.shard<i>of"),
    ("collect --merge --tasks ReachTarget --out {shards}", "lacks shard 1/2 of ReachTarget"),
    (
        "collect --merge --tasks BinPicking --out {mujoco_shards}",
        "--merge: refusing to merge data made with different MuJoCo versions (mujoco 9.9.8",
    ),
    # show
    ("show {new}/x.hdf5", "x.hdf5: no such file"),
    ("show {empty}", "{empty}: is a directory, not a file"),
    ("show {notes}", "notes.txt: is not an HDF5 file"),
    ("show {corrupt_out}/ReachTarget.hdf5", "ReachTarget.hdf5: is not an HDF5 file"),
    ("show {plain}", "has no 'data' group, so it is not a demo file of `faf-sim collect`"),
    ("show {data}/BinPicking.hdf5 --demo 99", "--demo 99: {data}/BinPicking.hdf5 has no demo_99"),
    ("show {data}/BinPicking.hdf5 --demo -1", "argument --demo: -1 is not >= 0"),
    ("show {hollow}", "demo_0 has no obs/head_fixed_rgb"),
    ("show {data}/BinPicking.hdf5 --out {file}/x", "{file} is a file, not a directory"),
    # train-flow
    ("train-flow --data {new}/d --out {new}", "argument --data: no such directory"),
    ("train-flow --data {file} --out {new}", "argument --data: {file} is a file, not a directory"),
    ("train-flow --data {empty} --out {new}", "--data {empty}: holds no <Task>.hdf5 files"),
    ("train-flow --data {corrupt_out} --out {new}", "ReachTarget.hdf5: is not an HDF5 file"),
    ("train-flow --data {shards} --out {new}", "holds shard files (ReachTarget.shard0of2.hdf5)"),
    ("train-flow --data {nodemos} --out {new}", "hold no demos"),
    ("train-flow --data synthetic:x --out {new}", "is not synthetic:R[:D]"),
    ("train-flow --data {data} --steps 0 --out {new}", "argument --steps: 0 is not >= 1"),
    ("train-flow --data {data} --batch-size 0 --out {new}", "argument --batch-size: 0 is not >="),
    ("train-flow --data {data} --lr 0 --out {new}", "argument --lr: 0 is not > 0"),
    ("train-flow --data {data} --lr nan --out {new}", "'nan' is not a finite number"),
    ("train-flow --data {data} --sigma0 -1 --out {new}", "argument --sigma0: -1 is not >= 0"),
    ("train-flow --data {data} --snapshot-steps 1,x --out {new}", "'x' is not an integer"),
    ("train-flow --data {data} --snapshot-steps 0 --out {new}", "0 is not >= 1"),
    ("train-flow --data {data} --snapshot-steps , --out {new}", "names no value"),
    (
        "train-flow --data {data} --preset tiny --steps 4 --snapshot-steps 2,4 --out {new}",
        "--snapshot-steps 4: not in 1..3",
    ),
    (
        "train-flow --data {data} --preset tiny --steps 4 --stop-after 5 --out {new}",
        "--stop-after 5: beyond the run's 4 steps",
    ),
    ("train-flow --data {data} --image-size 8 --out {new}", "--image-size: 8 px is not in 16..512"),
    (
        "train-flow --data {data} --image-size 32 --out {new}",
        "--image-size 32: {data}/BinPicking.hdf5 stores 16 px images; train at 16 px or less",
    ),
    ("train-flow --data {data} --zero-shot-tasks Nope --out {new}", "unknown task 'Nope'"),
    ("train-flow --data {data} --zero-shot-tasks BinPicking --out {new}", "none is left to train"),
    ("train-flow --data {data} --resnet-weights {new}/w.pt --out {new}", "no such file"),
    ("train-flow --data {data} --device nowhere --out {new}", "'nowhere' is not a torch device"),
    ("train-flow --data {data} --out {file}", "--out {file}: is a file, not a directory"),
    ("train-flow --data {data} --out {corrupt_out}", "holds other files and no run (config.json)"),
    ("train-flow --data {data} --preset tiny --out {run}", "holds a run of another config (model."),
    ("train-flow --method nope --data {data} --out {new}", "argument --method: invalid choice"),
    ("train-flow --data {data} --preset tiny --out {resumed}", "{resumed} was trained on /elsew"),
    (
        "train-flow --data {data} --preset tiny --out {resumed_corrupt}",
        "--out {resumed_corrupt}: its checkpoint.pt is not a torch checkpoint",
    ),
    ("train-flow --data {mujoco_mixed} --out {new}", "refusing to train on data made with diff"),
    # eval-flow
    ("eval-flow --runs {new}/r --data {data} --json {new}.json", "no such run directory"),
    ("eval-flow --runs {empty} --data {data} --json {new}.json", "has no config.json and no chec"),
    ("eval-flow --runs {config_only} --data {data} --json {new}.json", "has no checkpoint.pt, so"),
    ("eval-flow --runs {file} --data {data} --json {new}.json", "is a file, not a run directory"),
    ("eval-flow --runs {bad_config} --data {data} --json {new}.json", "is not valid JSON"),
    ("eval-flow --runs , --data {data} --json {new}.json", "--runs ',' names no run directory"),
    ("eval-flow --runs {run} --data {new}/d --json {new}.json", "argument --data: no such direc"),
    ("eval-flow --runs {run} --data {empty} --json {new}.json", "holds no <Task>.hdf5 files"),
    ("eval-flow --runs {run} --data {data} --test-data {new}/t --json {new}.json", "no such dir"),
    ("eval-flow --runs {run} --data {data} --json {empty}", "--json {empty}: is a directory"),
    ("eval-flow --runs {run} --data {data} --json {new}.json --batch-size 0", "0 is not >= 1"),
    ("eval-flow --runs {run} --data {data} --json {new}.json", "has no zero_shot samples: none"),
    ("eval-flow --runs {run} --data {data} --json {new}.json --device x", "not a torch device"),
    (
        "eval-flow --runs {run} --data {pair} --test-data {pair} --json {new}.json",
        "test set {pair} repeats seeds of {pair} (BinPicking: [0, 1, 2, 3, 4]",
    ),
    (
        "eval-flow --runs {run},{run_held_out} --data {pair} --json {new}.json",
        "{run_held_out} cannot be compared with {run}: it is scored on other samples or units "
        "(data.zero_shot_tasks ('BinPicking',)",
    ),
    (
        "eval-flow --runs {run},{run_horizon} --data {pair} --json {new}.json",
        "{run_horizon} cannot be compared with {run}: it is scored on other samples or units "
        "(flow.horizon",
    ),
    (
        "eval-flow --runs {run} --data {mujoco_mixed} --json {new}.json",
        "refusing to score together data made with different MuJoCo versions (mujoco 9.9.8",
    ),
    (
        "eval-flow --runs {run} --data {pair} --json {new}.json",
        "--runs {run}: its checkpoint.pt is not a torch checkpoint (corrupt, truncated or",
    ),
    (
        "eval-flow --runs {zip_run} --data {pair} --json {new}.json",
        "--runs {zip_run}: its checkpoint.pt cannot be read (",
    ),
    # show-flow
    ("show-flow --runs {new}/r --data {data} --out {new}.png", "no such run directory"),
    ("show-flow --runs {empty} --data {data} --out {new}.png", "has no config.json and no chec"),
    ("show-flow --runs {config_only} --data {data} --out {new}.png", "has no checkpoint.pt"),
    ("show-flow --data {new}/d --out {new}.png", "argument --data: no such directory"),
    ("show-flow --data {data} --out {empty}", "--out {empty}: is a directory"),
    ("show-flow --data {data} --out {new}.png --index -1", "argument --index: -1 is not >= 0"),
    ("show-flow --data {data} --out {new}.png --index 99", "--index 99: the in_domain split of"),
    ("show-flow --data {data} --out {new}.png --split zero_shot", "has no zero_shot samples"),
    ("show-flow --runs {run},{run_big} --data {data} --out {new}.png", "(model.image_size 128"),
    ("show-flow --runs {run},{run_held_out} --data {data} --out {new}.png", "data.zero_shot_t"),
    ("show-flow --runs {run} --data {data} --out {new}.png", "is not a torch checkpoint"),
    # flow-report
    ("flow-report {new}.json", "no such file"),
    ("flow-report {notes}", "notes.txt: is not valid JSON"),
    ("flow-report {data}/BinPicking.hdf5", "is not a JSON file (not text)"),
    ("flow-report {other_json}", "is not an eval-flow JSON (no 'methods')"),
    ("flow-report {list_json}", "is not an eval-flow JSON (no 'methods')"),
    ("flow-report {flow_json} --markdown {empty}", "--markdown {empty}: is a directory"),
    # eval-table
    ("eval-table {new}.json --json {new}.json", "no such file"),
    ("eval-table {notes} --json {new}.json", "is not valid JSON"),
    ("eval-table {other_json} --json {new}.json", "is not a `faf-sim eval` report"),
    ("eval-table {flow_json} --json {new}.json", "is not a `faf-sim eval` report"),
    ("eval-table {other_json} --json {empty}", "--json {empty}: is a directory"),
    ("eval-table {other_json} --json {new}.json --png {empty}", "--png {empty}: is a directory"),
    ("eval-table {other_json} --json {new}.json --ade-png {file}/a.png", "{file} is a file, not"),
    ("eval-table {other_json} --json {new}.json --curve-png {new}.jpg", "is not a .png file"),
    ("eval-table {other_json} --json {new}.json --ade-png {new}.png", "is the same file as --png"),
    # eval
    ("eval --policy expert --episodes 0 --json {new}.json", "argument --episodes: 0 is not >="),
    ("eval --policy expert --shard x --json {new}.json", "is not of the form i/n"),
    ("eval --policy expert --tasks NoSuchTask --json {new}.json", "unknown task 'NoSuchTask'"),
    ("eval --policy expert --json {empty}", "--json {empty}: is a directory"),
    ("eval --policy expert --policy-run {policy_run} --json {new}.json", "takes no --policy-run"),
    ("eval --policy expert --ode-steps 2 --json {new}.json", "takes no --policy-run, --flow-"),
    (
        "eval --policy expert --execute 2 --json {new}.json",
        "--gripper-draws or --temporal-ensemble",
    ),
    (
        "eval --policy expert --noise-scale 0 --json {new}.json",
        "--gripper-draws or --temporal-ensemble",
    ),
    (
        "eval --policy expert --gripper-draws 3 --json {new}.json",
        "--gripper-draws or --temporal-ensemble",
    ),
    ("eval --policy oracle --gripper-draws 0 --json {new}.json", "--gripper-draws: 0 is not"),
    ("eval --policy oracle --noise-scale -1 --json {new}.json", "--noise-scale: -1 is not >= 0"),
    (
        "eval --policy expert --temporal-ensemble 0.01 --json {new}.json",
        "--gripper-draws or --temporal-ensemble",
    ),
    (
        "eval --policy oracle --temporal-ensemble -1 --json {new}.json",
        "--temporal-ensemble: -1 is not >= 0",
    ),
    ("eval --policy oracle --execute 0 --json {new}.json", "argument --execute: 0 is not >="),
    ("eval --policy expert --prop-contacts hard --json {new}.json", "--prop-contacts: invalid"),
    (
        "eval --policy oracle --policy-run {policy_run} --execute 17 --json {new}.json",
        "--execute 17: more than the 16 actions of a chunk",
    ),
    ("eval --policy oracle --ode-steps 0 --json {new}.json", "argument --ode-steps: 0 is not >="),
    ("eval --policy oracle --json {new}.json", "--policy oracle needs --policy-run RUN"),
    (
        "eval --policy oracle --policy-run {policy_run} --goal-cache {file} --json {new}.json",
        "--goal-cache {file}: is a file",
    ),
    ("eval --policy oracle --policy-run {new}/r --json {new}.json", "no such run directory"),
    ("eval --policy oracle --policy-run {empty} --json {new}.json", "has no config.json and no"),
    ("eval --policy oracle --policy-run {run} --json {new}.json", "is a flow-generation run"),
    ("eval --policy dp-goal --policy-run {policy_run} --json {new}.json", "with --cond goal"),
    ("eval --policy faf --policy-run {policy_run} --json {new}.json", "needs --flow-run"),
    (
        "eval --policy faf --policy-run {policy_run} --flow-run {policy_run} --json {new}.json",
        "is a policy run, not a flow-generation run",
    ),
    (
        "eval --policy fm --policy-run {policy_run} --flow-run {run} --json {new}.json",
        "needs a fm flow run; {run} is faf",
    ),
    (
        "eval --policy oracle --policy-run {policy_run} --flow-run {run} --json {new}.json",
        "generates no flow: leave out --flow-run",
    ),
    # bench-policy
    ("bench-policy --repeats 0", "argument --repeats: 0 is not >= 1"),
    ("bench-policy --ode-steps 0", "argument --ode-steps: 0 is not >= 1"),
    ("bench-policy --preset big", "argument --preset: invalid choice"),
    ("bench-policy --device gpu0", "--device 'gpu0' is not a torch device"),
    # bench-train
    ("bench-train --repeats 0", "argument --repeats: 0 is not >= 1"),
    ("bench-train --preset tiny", "bf16 needs images of at least 32 px, not 16"),
    ("bench-train --cond image", "argument --cond: invalid choice"),
    ("bench-train --device gpu0", "--device 'gpu0' is not a torch device"),
    # train --precision
    ("train-policy --data {data} --out {new} --precision fp16", "argument --precision: invalid"),
    ("train-flow --data {data} --out {new} --precision fp16", "argument --precision: invalid"),
    # train --divergence-factor
    ("train-policy --data {data} --out {new} --divergence-factor 1", "0 (off) or a number above 1"),
    ("train-flow --data {data} --out {new} --divergence-factor x", "expected a number, got 'x'"),
    # show-loss
    ("show-loss --runs {new}/r --out {new}/l.png", "--runs {new}/r: no such run directory"),
    ("show-loss --runs {empty} --out {new}/l.png", "has no loss.csv"),
    ("show-loss --runs {file} --out {new}/l.png", "no step and loss columns"),
    ("show-loss --runs , --out {new}/l.png", "names no run"),
    # train-policy
    ("train-policy --data {new}/d --out {new}", "--data {new}/d: no such directory"),
    ("train-policy --data {file} --out {new}", "is a file, not a directory"),
    ("train-policy --data {empty} --out {new}", "holds no <Task>.hdf5 files"),
    ("train-policy --data {data} --out {new}", "has no obs/head_rgbd_sensor_rgb: collect"),
    ("train-policy --data {data} --tasks StackCup --out {new}", "has no demo file for --tasks"),
    ("train-policy --data {data} --extra-data {new}/r --out {new}", "--extra-data {new}/r: no"),
    ("train-policy --data {data} --extra-data {empty} --out {new}", "holds no <Task>.hdf5 files"),
    ("train-policy --data {data} --tasks NoSuchTask --out {new}", "unknown task 'NoSuchTask'"),
    ("train-policy --data {data} --cond image --out {new}", "argument --cond: invalid choice"),
    ("train-policy --data {data} --steps 0 --out {new}", "argument --steps: 0 is not >= 1"),
    ("train-policy --data {data} --batch-size 0 --out {new}", "argument --batch-size: 0 is not"),
    ("train-policy --data {data} --flow-noise-prob 2 --out {new}", "2.0 is not in [0, 1]"),
    ("train-policy --data {data} --flow-noise-offset -1 --out {new}", "-1.0 px is not in"),
    (
        "train-policy --data {data} --cond goal --flow-noise-offset 9 --out {new}",
        "is for --cond flow",
    ),
    ("train-policy --data {data} --steps 5 --snapshot-steps 9 --out {new}", "not in 1..4"),
    ("train-policy --data {data} --steps 5 --stop-after 6 --out {new}", "beyond the run's 5"),
    ("train-policy --data {data} --out {file}", "--out {file}: is a file, not a directory"),
    ("train-policy --data {data} --cameras eye --out {new}", "name distinct cameras of"),
    ("train-policy --data {data} --resnet-weights {new}/w.pt --out {new}", "no such file"),
    ("train-policy --data {data} --image-size 8 --out {new}", "argument --image-size: 8 px is no"),
    # bench, bench-flow
    ("bench --steps 0", "argument --steps: 0 is not >= 1"),
    ("bench --runs -1", "argument --runs: -1 is not >= 1"),
    ("bench-flow --preset bad", "argument --preset: invalid choice: 'bad'"),
    ("bench-flow --repeats 0", "argument --repeats: 0 is not >= 1"),
    ("bench-flow --device nowhere", "'nowhere' is not a torch device"),
]


def _write_workspace(root: Path) -> dict[str, str]:
    """The inputs of the rows, under `root`; returns the braces' paths."""
    paths = {"new": root / "new", "empty": root / "empty", "file": root / "file.txt"}
    paths["empty"].mkdir()
    paths["file"].write_text("not a directory\n")
    paths["notes"] = root / "notes.txt"
    paths["notes"].write_text("some notes\n")
    paths["data"] = root / "data"  # one synthetic task file, in collect's layout
    paths["data"].mkdir()
    write_task_file(paths["data"] / "BinPicking.hdf5", "BinPicking", 5, R)
    paths["corrupt_out"] = root / "corrupt_out"  # a task file of bytes that are not HDF5
    paths["corrupt_out"].mkdir()
    (paths["corrupt_out"] / "ReachTarget.hdf5").write_bytes(b"\x00\x01 not hdf5" * 10)
    paths["shards"] = root / "shards"  # shard 0 of 2 only
    paths["shards"].mkdir()
    write_task_file(paths["shards"] / "ReachTarget.shard0of2.hdf5", "ReachTarget", 2, R)
    paths["nodemos"] = root / "nodemos"
    paths["nodemos"].mkdir()
    with h5py.File(paths["nodemos"] / "BinPicking.hdf5", "w") as f:
        f.create_group("data")
        f.create_group("mask")
    paths["plain"] = root / "plain.hdf5"  # HDF5, but not the demo layout
    with h5py.File(paths["plain"], "w") as f:
        f.create_dataset("x", data=[1, 2, 3])
    paths["hollow"] = root / "hollow.hdf5"  # the demo layout, but a demo without images
    with h5py.File(paths["hollow"], "w") as f:
        f.create_group("data/demo_0")
    paths["config_only"] = root / "config_only"
    paths["config_only"].mkdir()
    FlowGenConfig().to_json(paths["config_only"] / "config.json")
    paths["run"] = root / "run"  # passes as a run until its checkpoint would be loaded
    paths["run"].mkdir()
    FlowGenConfig().to_json(paths["run"] / "config.json")
    (paths["run"] / "checkpoint.pt").write_bytes(b"not loaded by any row")
    paths["bad_config"] = root / "bad_config"
    paths["bad_config"].mkdir()
    (paths["bad_config"] / "config.json").write_text("{not json")
    (paths["bad_config"] / "checkpoint.pt").write_bytes(b"x")
    paths["policy_run"] = root / "policy_run"  # a policy run's config, a checkpoint not loaded
    paths["policy_run"].mkdir()
    PolicyConfig().to_json(paths["policy_run"] / "config.json")
    (paths["policy_run"] / "checkpoint.pt").write_bytes(b"not loaded by any row")
    paths["other_json"] = root / "other.json"
    paths["other_json"].write_text(json.dumps({"a": 1}))
    paths["list_json"] = root / "list.json"
    paths["list_json"].write_text("[1, 2]")
    paths["flow_json"] = root / "flow.json"
    paths["flow_json"].write_text(json.dumps({"methods": {}}))
    paths["pair"] = root / "pair"  # a training task with a test demo, and a held-out task
    paths["pair"].mkdir()
    write_task_file(paths["pair"] / "BinPicking.hdf5", "BinPicking", 5, R)
    write_task_file(paths["pair"] / "StackCup.hdf5", "StackCup", 2, R)
    cfg = FlowGenConfig()
    for name, other in (  # runs scored on other samples than {run}'s, or on another image
        ("run_held_out", replace(cfg, data=replace(cfg.data, zero_shot_tasks=("BinPicking",)))),
        ("run_horizon", replace(cfg, flow=replace(cfg.flow, horizon=cfg.flow.horizon + 1))),
        ("run_big", replace(cfg, model=replace(cfg.model, image_size=2 * cfg.model.image_size))),
    ):
        paths[name] = root / name
        paths[name].mkdir()
        other.to_json(paths[name] / "config.json")
        (paths[name] / "checkpoint.pt").write_bytes(b"not loaded by any row")
    paths["zip_run"] = root / "zip_run"  # a zip archive, but not one of torch.save
    paths["zip_run"].mkdir()
    cfg.to_json(paths["zip_run"] / "config.json")
    with zipfile.ZipFile(paths["zip_run"] / "checkpoint.pt", "w") as archive:
        archive.writestr("notes.txt", "not a checkpoint")
    # a run of `train-flow --data {data} --preset tiny`'s config, trained on other data
    paths["resumed"] = root / "resumed"
    paths["resumed"].mkdir()
    args = ["train-flow", "--data", str(paths["data"]), "--preset", "tiny", "--out", "x"]
    build_config(build_parser().parse_args(args)).to_json(paths["resumed"] / "config.json")
    record = {"data_dir": "/elsewhere", "samples": 8, "tasks": {}, "sha256": "0" * 64}
    (paths["resumed"] / TRAIN_DATA_NAME).write_text(json.dumps({**record, "data_mujoco": None}))
    (paths["resumed"] / "checkpoint.pt").write_bytes(b"never loaded: the data is refused first")
    paths["resumed_corrupt"] = root / "resumed_corrupt"  # the same data, a corrupt checkpoint
    paths["resumed_corrupt"].mkdir()
    cfg = build_config(build_parser().parse_args(args))
    cfg.to_json(paths["resumed_corrupt"] / "config.json")
    _, same = training_data(cfg, paths["data"])
    (paths["resumed_corrupt"] / TRAIN_DATA_NAME).write_text(json.dumps(same))
    (paths["resumed_corrupt"] / "checkpoint.pt").write_bytes(b"not a torch checkpoint")
    paths["mujoco_mixed"] = root / "mujoco_mixed"  # two tasks of two MuJoCo versions
    paths["mujoco_mixed"].mkdir()
    for task, demos, version in (("BinPicking", 5, "9.9.8"), ("StackCup", 2, "9.9.9")):
        write_task_file(paths["mujoco_mixed"] / f"{task}.hdf5", task, demos, R)
        with h5py.File(paths["mujoco_mixed"] / f"{task}.hdf5", "a") as f:
            f["data"].attrs[VERSIONS_ATTR] = json.dumps({"mujoco": version})
    paths["mujoco_shards"] = root / "mujoco_shards"  # shards 0/2 and 1/2, two MuJoCo versions
    paths["mujoco_shards"].mkdir()
    for i, version in enumerate(("9.9.8", "9.9.9")):
        shard_path = paths["mujoco_shards"] / f"BinPicking.shard{i}of2.hdf5"
        write_task_file(shard_path, "BinPicking", 2, R, seed_start=2 * i)
        with h5py.File(shard_path, "a") as f:
            f["data"].attrs.update(seed_start=0, shard=[i, 2])
            f["data"].attrs[VERSIONS_ATTR] = json.dumps({"mujoco": version})
    (root / "cwd").mkdir()
    return {name: str(path) for name, path in paths.items()}


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> tuple[Path, dict[str, str]]:
    root = tmp_path_factory.mktemp("mistakes")
    return root, _write_workspace(root)


def _tree(root: Path) -> dict[str, int]:
    return {str(p.relative_to(root)): p.stat().st_mtime_ns for p in sorted(root.rglob("*"))}


def _run(argv: list[str], capsys) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as exit_:  # argparse's own errors and --version
        code = exit_.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize(("argv", "message"), MISTAKES, ids=[row[0] for row in MISTAKES])
def test_mistake_is_refused_in_one_line_and_writes_nothing(
    argv, message, workspace, capsys, monkeypatch
):
    root, paths = workspace
    monkeypatch.chdir(root / "cwd")
    monkeypatch.setenv("FAF_SIM_CACHE", str(root / "cache"))
    args = [arg.format(**paths) for arg in argv.split()]
    before = _tree(root)
    code, _, err = _run(args, capsys)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert "Traceback" not in err
    assert lines and lines[-1].startswith(f"faf-sim {args[0]}: error: "), err
    assert message.format(**paths) in lines[-1]
    usage = lines[:-1]  # argparse prints its usage before its own errors; UserError alone
    assert all(line.startswith(("usage: faf-sim", " ")) for line in usage), err
    assert _tree(root) == before, "a refused command wrote something"


def test_every_command_has_rows():
    choices = next(action.choices for action in build_parser()._actions if action.dest == "command")
    covered = {row[0].split()[0] for row in MISTAKES}
    assert set(choices) <= covered, f"commands without rows: {sorted(set(choices) - covered)}"


def test_version(capsys):
    code, out, _ = _run(["--version"], capsys)
    assert code == 0 and out.strip() == f"faf-sim {__version__}"


def test_a_user_error_is_one_line_but_a_bug_keeps_its_traceback(monkeypatch, capsys):
    def refuse(args):
        raise UserError("--steps 7: too few (give at least 8)")

    monkeypatch.setattr(bench, "run", refuse)
    assert main(["bench"]) == 2
    assert capsys.readouterr().err == "faf-sim bench: error: --steps 7: too few (give at least 8)\n"

    def crash(args):
        raise KeyError("a bug of faf-sim")

    monkeypatch.setattr(bench, "run", crash)
    with pytest.raises(KeyError, match="a bug of faf-sim"):
        main(["bench"])


def test_a_finished_run_rerun_says_it_had_nothing_to_train_not_a_nan_loss():
    from faf_sim.commands.training_args import summary_line

    assert summary_line("faf", {"step": 30, "loss": 0.0123456, "steps_run": 10}) == (
        "trained faf to step 30, last loss 0.01235"
    )
    again = summary_line("faf", {"step": 30, "loss": float("nan"), "steps_run": 0})
    assert again == "faf: trained to step 30 already, nothing left to train"
    stopped = summary_line("faf", {"step": 20, "steps": 30, "loss": 0.5, "steps_run": 20})
    assert stopped.endswith("stopped at step 20 of 30, rerun without --stop-after to go on")
