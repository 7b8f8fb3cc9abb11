"""`faf-sim train-policy`: train the Action Generation module (resumes in --out)."""

from __future__ import annotations

import argparse
from pathlib import Path

from faf_sim.commands.errors import (
    UserError,
    check_device,
    image_side,
    output_dir,
    require_demo_dir,
    task_list,
)
from faf_sim.commands.training_args import (
    add_training_arguments,
    check_step_options,
    stopped_by_divergence,
    summary_line,
    train_overrides,
)


def _policy_cameras(text: str) -> tuple[str, ...]:
    from faf_sim.robot import constants as C

    cameras = tuple(c.strip() for c in text.split(",") if c.strip())
    unknown = [c for c in cameras if c not in C.CAMERAS]
    if not cameras or unknown or len(set(cameras)) < len(cameras):
        raise argparse.ArgumentTypeError(
            f"{text!r}: name distinct cameras of {', '.join(C.CAMERAS)}, e.g. "
            "head_rgbd_sensor,hand_camera"
        )
    return cameras


def _in_range(cast, low, high, interval: str):
    """An argparse type: `cast(text)` within [low, high], else the value and `interval`."""
    kind = "an integer" if cast is int else "a number"

    def parse(text: str):
        try:
            value = cast(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {kind}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{value} {interval}")
        return value

    return parse


_fraction = _in_range(float, 0.0, 1.0, "is not in [0, 1]")
_offset_px = _in_range(float, 0.0, 128.0, "px is not in [0, 128]")
FLOW_NOISE_PX = 256  # --flow-noise-offset is in px of a 256 px image, as the flows' ADE


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "train-policy",
        help="train a DiT policy conditioned on flows, goal images or instructions",
        description="Train one multi-task policy over the tasks of --data (demos of faf-sim "
        "collect, whose default cameras include the policy's head_rgbd_sensor and hand_camera). "
        "--cond flow trains on each demo's "
        "exact flow, with noise on it so that generated flows are tolerated (the config's "
        "flow_noise); goal on the goal frame G (DP-Goal); lang on the instruction (DP-Lang). "
        "Re-running with the same --out resumes from its checkpoint; works under torchrun.",
    )
    p.add_argument("--cond", choices=("flow", "goal", "lang"), default="flow")
    p.add_argument("--data", required=True, help="directory of <Task>.hdf5 demo files")
    p.add_argument(
        "--extra-data",
        action="append",
        default=[],
        metavar="DIR",
        help="another directory of <Task>.hdf5 demo files whose every demo of the trained tasks "
        "joins --data's, whatever --split (e.g. recovery demos, scripts/collect_recovery.py); "
        "repeatable",
    )
    p.add_argument("--preset", choices=("cpu", "paper", "tiny"), default="cpu", help="tiny: tests")
    p.add_argument("--out", required=True, help="run directory (config, checkpoint, loss.csv)")
    p.add_argument(
        "--tasks", type=task_list, default=None, help="comma list of tasks (default: every file)"
    )
    p.add_argument(
        "--split", default=None, help="train only on this mask/ split (default: every demo)"
    )
    p.add_argument(
        "--flow-noise-prob",
        type=_fraction,
        default=None,
        help="fraction of samples whose flow gets noise (0: exact flows only)",
    )
    p.add_argument(
        "--flow-noise-offset",
        type=_offset_px,
        default=None,
        metavar="PX",
        help="standard deviation of the whole-flow shift in that noise, in px of a 256 px "
        "image (the preset's: 5.12), e.g. a flow run's own error on validation seeds",
    )
    p.add_argument(
        "--cameras",
        type=_policy_cameras,
        default=None,
        help="the policy's cameras O_t (default head_rgbd_sensor,hand_camera; head_fixed is an "
        "option, though the arm covers much of it once the base drives)",
    )
    p.add_argument(
        "--flow-encoder",
        choices=("flat", "points"),
        default=None,
        help="--cond flow: how the flow is encoded: flat (one MLP over every point in grid order, "
        "the default) or points (each point's track through a shared MLP, pooled over the hand's "
        "points and over all)",
    )
    p.add_argument(
        "--image-pool",
        choices=("avg", "spatial_softmax"),
        default=None,
        help="how each camera's ResNet-18 map becomes a vector: avg (global average, the "
        "preset's) or spatial_softmax (the image positions of 32 learned keypoints, as "
        "Diffusion Policy's encoder)",
    )
    p.add_argument(
        "--action-frame",
        choices=("episode", "ee"),
        default=None,
        help="the frame of the predicted actions: episode (the base's frame at reset, the "
        "preset's) or ee (relative to the grasp site's pose when the chunk is predicted)",
    )
    p.add_argument(
        "--image-size",
        type=image_side,
        default=None,
        help="side of the observation images the encoders see [px] (the preset's: cpu 64, "
        "paper 256); at most the data's image size",
    )
    p.add_argument(
        "--privileged-object",
        action="store_true",
        help="a diagnostic, not a method: the policy state also gets the carried object's "
        "position, read from the simulator (in training from the demos' recorded states), to "
        "tell a perception limit of the picks from an action one",
    )
    add_training_arguments(p, "faf-sim eval takes each as a --policy-run")
    p.set_defaults(func=run)


def build_config(args: argparse.Namespace):
    from dataclasses import replace

    from faf_sim.agents.policy.config import preset, with_overrides

    cfg = preset(args.preset, args.cond)
    if args.image_size:  # first: the train overrides are checked against it (bf16's minimum)
        cfg = replace(cfg, model=replace(cfg.model, image_size=args.image_size))
    cfg = with_overrides(cfg, **train_overrides(args))
    if args.tasks:
        cfg = replace(cfg, tasks=tuple(args.tasks))
    for option, value in (
        ("--flow-noise-prob", args.flow_noise_prob),
        ("--flow-noise-offset", args.flow_noise_offset),
    ):
        if value is not None and args.cond != "flow":
            raise UserError(f"{option} is for --cond flow, not --cond {args.cond}")
    if args.flow_noise_prob is not None:
        cfg = replace(cfg, flow_noise=replace(cfg.flow_noise, prob=args.flow_noise_prob))
    if args.flow_noise_offset is not None:  # px of 256 to normalized coordinates (2 / R per px)
        offset_std = 2.0 * args.flow_noise_offset / FLOW_NOISE_PX
        cfg = replace(cfg, flow_noise=replace(cfg.flow_noise, offset_std=offset_std))
    if args.cameras:
        cfg = replace(cfg, model=replace(cfg.model, cameras=args.cameras))
    if args.action_frame:
        cfg = replace(cfg, action_frame=args.action_frame)
    if args.image_pool:
        cfg = replace(cfg, model=replace(cfg.model, image_pool=args.image_pool))
    if args.privileged_object:
        cfg = replace(cfg, privileged_object=True)
    if args.resnet_weights:
        cfg = replace(cfg, model=replace(cfg.model, resnet_weights=str(args.resnet_weights)))
    if args.flow_encoder:
        if args.cond != "flow":
            raise UserError(f"--flow-encoder is for --cond flow, not --cond {args.cond}")
        cfg = replace(cfg, model=replace(cfg.model, flow_encoder=args.flow_encoder))
    return cfg


def check_inputs(args: argparse.Namespace, cfg) -> None:
    """UserError, before the data is read, for --snapshot-steps or --stop-after outside the
    run, a --data that is no demo directory or lacks a --tasks task, and a --device that is
    not there."""
    output_dir(Path(args.out))
    check_step_options(args, cfg.train.steps)
    files = {f.stem for f in require_demo_dir(args.data, "--data", need_mask=bool(args.split))}
    missing = [task for task in cfg.tasks if task not in files]
    if missing:
        raise UserError(f"--data {args.data}: has no demo file for --tasks {', '.join(missing)}")
    for extra in args.extra_data:
        require_demo_dir(extra, "--extra-data", need_mask=False)
    if args.device:
        check_device(args.device)


def run(args: argparse.Namespace) -> int:
    import torch

    from faf_sim.agents.common.divergence import TrainingDiverged
    from faf_sim.agents.policy.config import from_dict
    from faf_sim.agents.policy.dataset import DataError
    from faf_sim.agents.policy.training import prepare, train_policy
    from faf_sim.commands.train_flow import check_out_dir, check_resumes_same_data

    if args.threads:
        torch.set_num_threads(args.threads)
    try:
        cfg = build_config(args)
    except ValueError as err:  # a combination of options no config allows, e.g. bf16 at 16 px
        raise UserError(str(err)) from None
    check_inputs(args, cfg)
    try:
        prepared = prepare(cfg, args.data, args.split, args.extra_data)
    except DataError as err:
        raise UserError(f"--data {args.data}: {err}") from None
    check_out_dir(
        Path(args.out), prepared[0], from_dict, "policy", precision_given=args.precision is not None
    )
    check_resumes_same_data(Path(args.out), prepared[2])
    try:
        summary = train_policy(
            prepared[0],
            args.data,
            args.out,
            device=args.device,
            progress=not args.no_progress,
            snapshot_steps=args.snapshot_steps,
            stop_after=args.stop_after,
            divergence_factor=args.divergence_factor,
            split=args.split,
            prepared=prepared,
            extra_dirs=args.extra_data,
        )
    except TrainingDiverged as err:
        return stopped_by_divergence("train-policy", err)
    print(summary_line(f"the {args.cond}-conditioned policy", summary))
    return 0
