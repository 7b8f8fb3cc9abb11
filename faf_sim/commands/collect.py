"""`faf-sim collect`: scripted-expert demos with exact flows into DIR/<Name>.hdf5."""

from __future__ import annotations

import argparse
import re
import warnings
from pathlib import Path

from faf_sim.commands.errors import (
    UserError,
    non_negative_float,
    non_negative_int,
    output_dir,
    positive_float,
    positive_int,
    require_demo_file,
    shard,
    task_list,
)


def camera_list(text: str) -> tuple[str, ...]:
    """The cameras of "head_fixed,cam,...": known, distinct, head_fixed first."""
    from faf_sim.robot.constants import CAMERAS, FIXED_CAMERA

    cameras = tuple(c.strip() for c in text.split(",") if c.strip())
    unknown = [c for c in cameras if c not in CAMERAS]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown camera {unknown[0]!r}; cameras: {', '.join(CAMERAS)}"
        )
    if not cameras or cameras[0] != FIXED_CAMERA:
        raise argparse.ArgumentTypeError(
            f"{text!r} does not start with {FIXED_CAMERA} (the camera of the flows), "
            f"e.g. {FIXED_CAMERA},hand_camera"
        )
    if len(set(cameras)) < len(cameras):
        raise argparse.ArgumentTypeError(f"{text!r} names a camera twice")
    return cameras


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "collect", help="run the scripted experts and write HDF5 demos with exact point tracks"
    )
    p.add_argument(
        "--tasks", type=task_list, default="all", help='"all" (the 13 benchmark tasks) or Name,Name'
    )
    p.add_argument("--episodes", type=positive_int, default=30, help="successful demos per task")
    p.add_argument("--out", required=True, help="output directory (one <Name>.hdf5 per task)")
    p.add_argument("--seed-start", type=non_negative_int, default=0, help="first seed tried")
    p.add_argument("--workers", type=positive_int, default=1, help="processes collecting episodes")
    p.add_argument(
        "--shard", type=shard, default=(0, 1), metavar="i/n", help="this machine's share"
    )
    p.add_argument("--merge", action="store_true", help="merge finished shard files and exit")
    p.add_argument("--image-size", type=positive_int, default=128, help="stored image side [px]")
    p.add_argument("--grid-size", type=positive_int, default=10, help="query grid side (N = size²)")
    p.add_argument(
        "--cameras",
        type=camera_list,
        default="head_fixed,head_rgbd_sensor,hand_camera",
        help="cameras stored (head_fixed first; a policy sees head_rgbd_sensor and hand_camera)",
    )
    p.add_argument(
        "--no-gaze",
        action="store_true",
        help="hold the head where reset put it (default: the gaze controller keeps the "
        "workspace in head_rgbd_sensor's view)",
    )
    p.add_argument(
        "--ik-feedback",
        choices=("split", "measured"),
        default="split",
        help="whole-body IK from commanded base and measured arm (split, default) or from "
        "every measured joint; --no-gaze --ik-feedback measured --cameras "
        "head_fixed,hand_camera --prop-contacts soft collects the flow studies' data of results/",
    )
    p.add_argument(
        "--prop-contacts",
        choices=("firm", "soft"),
        default="firm",
        help="contacts of the loose props under 0.5 kg: the finger pads' 4 ms time constant, so "
        "that a hand cannot press one into the table (firm, default), or MuJoCo's defaults "
        "(soft: the data of results/ made before this option)",
    )
    p.add_argument(
        "--post-success-steps", type=non_negative_int, default=0, help="steps kept after success"
    )
    p.add_argument(
        "--action-noise",
        type=non_negative_float,
        default=0.0,
        metavar="M",
        help="DART demos: noise of std M [m] per axis on the position of each action the "
        "expert executes, drifting over --action-noise-tau; the planned actions are recorded "
        "(default 0: the plan is executed)",
    )
    p.add_argument(
        "--action-noise-tau",
        type=positive_float,
        default=0.5,
        metavar="S",
        help="correlation time of --action-noise [s]",
    )
    p.add_argument("--compression", default="gzip", choices=("gzip", "lzf", "none"))
    p.add_argument(  # --no-progress as in eval and train-*; --quiet its older name
        "--no-progress", "--quiet", dest="quiet", action="store_true", help="no progress bar"
    )
    p.set_defaults(func=run)


def run(args) -> int:
    import json
    import time

    from faf_sim.data.collect import collect, shard_episodes
    from faf_sim.data.config import CollectConfig
    from faf_sim.data.merge import merge_shards
    from faf_sim.data.writer import DemoFileBusy
    from faf_sim.tracking.episode import RecordConfig
    from faf_sim.tracking.tracker import TrackConfig

    names = args.tasks
    out = output_dir(args.out)
    if args.merge:
        shards = {name: shard_files(out, name) for name in names}  # every task's, before any merge
        for name in shards:
            print(f"merged {merge_shards(out, name)}")
        return 0
    index, count = args.shard
    if not shard_episodes(args.episodes, args.shard):
        raise UserError(
            f"--shard {index}/{count} of --episodes {args.episodes} keeps no demos (only shards "
            f"0..{args.episodes - 1} do); use at most {args.episodes} shards"
        )
    config = CollectConfig(
        record=RecordConfig(
            image_size=args.image_size,
            cameras=args.cameras,
            track=TrackConfig(grid_size=args.grid_size),
            post_success_steps=args.post_success_steps,
            action_noise_m=args.action_noise,
            action_noise_tau_s=args.action_noise_tau,
        ),
        compression=args.compression,
        gaze=not args.no_gaze,
        ik_feedback=args.ik_feedback,
        prop_contacts=args.prop_contacts,
    )
    for name in names:
        check_resumable(out, name, args.seed_start, args.shard, config)
    start = time.perf_counter()
    try:
        summary = collect(
            names,
            args.episodes,
            out,
            args.seed_start,
            args.workers,
            args.shard,
            config,
            progress=not args.quiet,
        )
    except DemoFileBusy as err:
        raise UserError(str(err)) from None
    minutes = (time.perf_counter() - start) / 60.0
    print(json.dumps({"minutes": round(minutes, 3), "tasks": summary}, indent=1))
    short = [name for name, s in summary.items() if s["demos"] < s.get("needed", 0)]
    return 1 if short else 0


def check_resumable(out: Path, task: str, seed_start: int, shard_: tuple, config) -> None:
    """UserError unless the file this run would write for `task` is absent or a collection
    of the same settings, seed start and shard (which the run then resumes)."""
    from faf_sim.data.collect import shard_file
    from faf_sim.data.config import make_env_args
    from faf_sim.data.writer import DemoFile
    from faf_sim.registry import env_id

    path = shard_file(out, task, shard_)
    if not path.exists():
        return
    require_demo_file(path, "--out")
    try:
        with warnings.catch_warnings():  # collect() opens it again and warns then
            warnings.simplefilter("ignore")
            DemoFile(path, make_env_args(task, env_id(task), config), config, seed_start, shard_)
    except KeyError as err:  # a demo file of another program
        raise UserError(
            f"--out {path}: has no {err} record; it is not a file of faf-sim collect"
        ) from None
    except ValueError as err:  # other settings or seeds: DemoFile's message says which
        raise UserError(str(err)) from None


def shard_files(out: Path, task: str) -> list[Path]:
    """The shard files of `task` in `out`, shard 0 to n−1, each a demo file; UserError if there
    are none, if they come from splits into different n, if one of 0..n−1 is missing, or if
    they were collected with other settings or MuJoCo versions."""
    pattern = re.compile(rf"{re.escape(task)}\.shard(\d+)of(\d+)\.hdf5")
    found = {}
    for path in out.glob(f"{task}.shard*of*.hdf5"):
        match = pattern.fullmatch(path.name)
        if match:
            found[int(match[1]), int(match[2])] = path
    if not found:
        others = sorted({p.name.split(".shard")[0] for p in out.glob("*.shard*of*.hdf5")})
        hint = f"shards there are of {', '.join(others)}" if others else "it holds no shard files"
        raise UserError(
            f"--merge: no shard files {task}.shard<i>of<n>.hdf5 in {out} ({hint}); collect "
            "with --shard i/n first, or name the collected tasks with --tasks"
        )
    counts = sorted({n for _, n in found})
    if len(counts) > 1:
        raise UserError(
            f"--merge: {out} holds shards of {task} from splits into {counts} shards; keep "
            "the files of one --shard i/n split"
        )
    n = counts[0]
    missing = [f"{i}/{n}" for i in range(n) if (i, n) not in found]
    if missing:
        raise UserError(
            f"--merge: {out} lacks shard {', '.join(missing)} of {task}; collect it (--shard "
            f"{missing[0]}) before merging"
        )
    paths = [require_demo_file(found[i, n], "--merge") for i in range(n)]
    _check_alike(paths)
    _check_one_mujoco(paths)
    return paths


def _check_one_mujoco(paths: list[Path]) -> None:
    """UserError if the shard files `paths` were collected with different MuJoCo versions
    (faf_sim.eval.provenance.check_one_mujoco), which one merged file must not mix."""
    from faf_sim.data.writer import file_mujoco_versions
    from faf_sim.eval.provenance import check_one_mujoco

    with warnings.catch_warnings():  # merge_shards checks again and warns then
        warnings.simplefilter("ignore")
        try:
            check_one_mujoco(file_mujoco_versions(paths), "merge")
        except ValueError as err:
            raise UserError(f"--merge: {err}") from None


def _check_alike(paths: list[Path]) -> None:
    """UserError unless shard k of `paths` says it is shard k/n and all were collected with
    the same settings and --seed-start (else they are not one collection)."""
    import json

    import h5py

    first = None
    for k, path in enumerate(paths):
        with h5py.File(path, "r") as f:
            attrs = f["data"].attrs
            if not {"env_args", "seed_start", "shard"} <= set(attrs):
                raise UserError(f"--merge: {path} was not written by faf-sim collect")
            env_args = {
                key: val
                for key, val in json.loads(attrs["env_args"]).items()
                if key != "faf_sim_version"
            }
            here = (env_args, int(attrs["seed_start"]))
            stored = [int(x) for x in attrs["shard"]]
        if stored != [k, len(paths)]:
            raise UserError(
                f"--merge: {path} holds shard {stored[0]}/{stored[1]}, not {k}/{len(paths)}"
            )
        if first is None:
            first = here
        elif here != first:
            what = "settings" if here[0] != first[0] else "--seed-start"
            raise UserError(
                f"--merge: {path.name} was collected with other {what} than {paths[0].name}; "
                "collect every shard with the same arguments but --shard"
            )
