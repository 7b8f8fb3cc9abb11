"""`faf-sim train-flow`: train Flow as Flow, a baseline or an ablation (resumes in --out)."""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from faf_sim.commands.errors import (
    UserError,
    check_device,
    data_spec,
    image_side,
    non_negative_float,
    non_negative_int,
    output_dir,
    read_json,
    require_checkpoint,
    require_demo_dir,
)
from faf_sim.commands.training_args import (
    add_training_arguments,
    check_step_options,
    stopped_by_divergence,
    summary_line,
    train_overrides,
)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "train-flow",
        help="train a flow-generation model (faf | fm | diffusion)",
        description="Train a flow-generation model on demo HDF5 files. Re-running with the same "
        "--out resumes from its checkpoint. Works unchanged under torchrun (DDP).",
    )
    p.add_argument("--method", choices=("faf", "fm", "diffusion"), default="faf")
    p.add_argument(
        "--k", type=non_negative_float, default=None, help="feedback gain k (0: ablation)"
    )
    p.add_argument(
        "--sigma0", type=non_negative_float, default=None, help="noise std sigma0 (0: ablation)"
    )
    p.add_argument(
        "--query-fourier-bands",
        type=non_negative_int,
        default=None,
        help="diffusion: Fourier bands of each token's query point (default 0)",
    )
    p.add_argument(
        "--data",
        type=data_spec,
        required=True,
        help="directory of <Task>.hdf5, or synthetic:R[:D] (generated)",
    )
    p.add_argument("--preset", choices=("cpu", "paper", "tiny"), default="cpu", help="tiny: tests")
    p.add_argument("--out", required=True, help="run directory (config, checkpoint, loss.csv)")
    p.add_argument(
        "--zero-shot-tasks",
        type=held_out_tasks,
        default=None,
        help='comma list of held-out tasks ("": none)',
    )
    p.add_argument(
        "--image-size",
        type=image_side,
        default=None,
        help="side of the images the encoders see [px] (the preset's: cpu 64, paper 256); at "
        "most the data's stored size (collect --image-size, 128 by default). --shift-px is in "
        "these px: scale it with the image (the cpu preset's 4 px of 64 is 8 px of 128)",
    )
    add_training_arguments(p, "a learning curve from one run: eval-flow scores each like a run")
    p.set_defaults(func=run)


def build_config(args: argparse.Namespace):
    from dataclasses import replace

    from faf_sim.agents.flow.config import preset, with_method

    cfg = with_method(
        preset(args.preset),
        args.method,
        k=args.k,
        sigma0=args.sigma0,
        query_fourier_bands=args.query_fourier_bands,
    )
    if args.image_size:  # first: the train overrides are checked against it (bf16's minimum)
        cfg = replace(cfg, model=replace(cfg.model, image_size=args.image_size))
    overrides = train_overrides(args)
    train = replace(cfg.train, **{k: v for k, v in overrides.items() if v is not None})
    cfg = replace(cfg, train=train)
    if args.zero_shot_tasks is not None:
        cfg = replace(cfg, data=replace(cfg.data, zero_shot_tasks=tuple(args.zero_shot_tasks)))
    if args.resnet_weights:
        cfg = replace(cfg, model=replace(cfg.model, resnet_weights=str(args.resnet_weights)))
    return cfg


def held_out_tasks(text: str) -> tuple[str, ...]:
    """The registered tasks of "Name,Name" ("" holds out none)."""
    from faf_sim.registry import resolve_task_names

    if not text.strip():
        return ()
    if text.strip() == "all":
        raise argparse.ArgumentTypeError("holding out all tasks leaves none to train on")
    try:
        return tuple(resolve_task_names(text))
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def check_inputs(args: argparse.Namespace, cfg, data_dir: Path) -> None:
    """UserError, before anything is written, for --snapshot-steps or --stop-after outside the
    run, --data that is no demo directory or leaves nothing to train on, an --image-size above
    the data's, and an --out that holds something else than this run (other files, or a run of
    another config)."""
    check_step_options(args, cfg.train.steps)
    files = require_demo_dir(data_dir, "--data")
    held_out = set(cfg.data.zero_shot_tasks)
    if all(f.stem in held_out for f in files):
        raise UserError(
            f"--data {data_dir}: every task there ({', '.join(f.stem for f in files)}) is held "
            "out (--zero-shot-tasks), so none is left to train on"
        )
    if args.image_size:  # the presets' own sizes are left to the data's resizing, as before
        check_image_size(files, args.image_size)
    check_out_dir(Path(args.out), cfg, precision_given=args.precision is not None)


def check_image_size(files: list[Path], size: int) -> None:
    """UserError if the model's images are larger than those stored in `files`: upsampled,
    they would carry no detail the data has not, at the cost of a larger model's time."""
    import h5py

    for file in files:
        with h5py.File(file, "r") as f:
            demo = next(iter(f["data"].values()))
            stored = demo["obs/head_fixed_rgb"].shape[1]
        if size > stored:
            raise UserError(
                f"--image-size {size}: {file} stores {stored} px images; train at {stored} px "
                f"or less, or collect at --image-size {size}"
            )


def check_out_dir(
    out: Path, cfg, from_dict=None, kind: str = "flow", precision_given: bool = False
) -> None:
    """UserError unless `out` is new, empty, or a run of `cfg` (which training resumes);
    `from_dict` reads a saved config of the run's `kind` (default: a flow run's).
    `precision_given`: --precision was passed, so the run may go on in another arithmetic
    (agents/common/train.same_run); without it a resume keeps the run's own."""
    if from_dict is None:
        from faf_sim.agents.flow.config import from_dict

    output_dir(out)
    if not out.exists() or not any(out.iterdir()):
        return
    config = out / "config.json"
    if not config.exists():
        raise UserError(
            f"--out {out}: holds other files and no run (config.json); train into a new or "
            "empty directory"
        )
    try:
        saved = from_dict(read_json(config, "--out"))
    except (ValueError, TypeError) as err:
        raise UserError(f"--out {config}: is not the config of a {kind} run ({err})") from None
    differ = _differences(saved.to_dict(), cfg.to_dict())
    if precision_given:
        differ = [d for d in differ if not d.startswith("train.precision ")]
    if differ and (out / "checkpoint.pt").exists():
        raise UserError(
            f"--out {out}: holds a run of another config ({'; '.join(differ)}); resume it with "
            "its own arguments, or train into a new --out directory"
        )


def check_one_mujoco_data(data_dir: Path) -> None:
    """UserError if the task files of `data_dir` were collected with different MuJoCo
    versions (faf_sim.eval.provenance.check_one_mujoco)."""
    from faf_sim.agents.flow.dataset import task_files
    from faf_sim.data.writer import file_mujoco_versions
    from faf_sim.eval.provenance import check_one_mujoco

    with warnings.catch_warnings():  # loading the training data checks again and warns then
        warnings.simplefilter("ignore")
        try:
            check_one_mujoco(file_mujoco_versions(task_files(data_dir).values()), "train on")
        except ValueError as err:
            raise UserError(str(err)) from None


def check_resumes_same_data(out: Path, record: dict) -> None:
    """UserError if `out` holds a run trained on other data than `record`'s (the record of
    the training split about to be trained on): a resume must not mix two datasets; or if the
    checkpoint it would resume from cannot be read."""
    from faf_sim.agents.common.data_record import check_same_data

    with warnings.catch_warnings():  # training checks again and warns then
        warnings.simplefilter("ignore")
        try:
            check_same_data(out, record)
        except ValueError as err:
            raise UserError(str(err)) from None
    if (out / "checkpoint.pt").exists():
        require_checkpoint(out, "--out")


def _differences(saved: dict, new: dict, prefix: str = "") -> list[str]:
    """The dotted settings where two config dicts differ: "train.steps 4 (run: 2)"."""
    out = []
    for key in sorted(set(saved) | set(new)):
        a, b = saved.get(key), new.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{key}.")
        elif a != b:
            out.append(f"{prefix}{key} {b!r} (the run's: {a!r})")
    return out


def run(args: argparse.Namespace) -> int:
    import torch

    from faf_sim.agents.common.divergence import TrainingDiverged
    from faf_sim.agents.flow.synthetic_data import resolve_data_dir
    from faf_sim.agents.flow.training import train_flow, training_data

    if args.device is not None:
        check_device(args.device)
    try:
        cfg = build_config(args)
    except ValueError as err:  # a combination of options no config allows, e.g. bf16 at 16 px
        raise UserError(str(err)) from None
    data_dir = resolve_data_dir(args.data)
    check_inputs(args, cfg, data_dir)
    check_one_mujoco_data(data_dir)
    data = training_data(cfg, data_dir)
    check_resumes_same_data(Path(args.out), data[1])
    if args.threads:
        torch.set_num_threads(args.threads)
    try:
        summary = train_flow(
            cfg,
            data_dir,
            args.out,
            device=args.device,
            progress=not args.no_progress,
            snapshot_steps=args.snapshot_steps,
            stop_after=args.stop_after,
            divergence_factor=args.divergence_factor,
            data=data,
        )
    except TrainingDiverged as err:
        return stopped_by_divergence("train-flow", err)
    print(summary_line(args.method, summary))
    return 0
