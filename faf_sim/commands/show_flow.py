"""`faf-sim show-flow`: I, G, the ground-truth flow and each run's flow over I (paper Fig. 3)."""

from __future__ import annotations

import argparse
from pathlib import Path

from faf_sim.commands.errors import (
    UserError,
    data_spec,
    non_negative_int,
    output_file,
    positive_int,
    require_checkpoint,
    require_demo_dir,
    require_run_dir,
)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "show-flow",
        help="draw ground-truth and generated flows over I as a PNG",
        description="One held-out sample: I, G, the ground truth and each run's flow over I, "
        "plus Flow as Flow's intermediate steps (the paper's Fig. 3 layout).",
    )
    p.add_argument("--runs", default="", help="comma list of run directories (may be empty)")
    p.add_argument(
        "--data", type=data_spec, required=True, help="directory of <Task>.hdf5, or synthetic:R[:D]"
    )
    p.add_argument("--out", required=True, help="output PNG path")
    p.add_argument("--split", choices=("in_domain", "zero_shot", "train"), default="in_domain")
    p.add_argument("--index", type=non_negative_int, default=0, help="sample index in the split")
    p.add_argument("--scale", type=positive_int, default=4, help="upscaling of the data image")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import h5py
    import numpy as np
    import torch

    from faf_sim.agents.flow.config import (
        FlowGenConfig,
        check_comparable,
        load_config,
        method_name,
    )
    from faf_sim.agents.flow.dataset import load_demos, task_files, to_pixels
    from faf_sim.agents.flow.evaluate import batches
    from faf_sim.agents.flow.models import load_run
    from faf_sim.agents.flow.synthetic_data import resolve_data_dir
    from faf_sim.agents.flow.visualize import figure
    from faf_sim.commands.eval_flow import check_split_samples
    from faf_sim.eval.png import write_rgb_png

    names = [r.strip() for r in args.runs.split(",") if r.strip()]
    for name in names:
        require_run_dir(name)
    out = output_file(args.out, "--out")
    data_dir = resolve_data_dir(args.data)
    require_demo_dir(data_dir, "--data", need_mask=args.split != "zero_shot")
    configs = {name: load_config(Path(name) / "config.json") for name in names}
    try:  # one sample, one input batch for every run: same split, horizon and image size
        check_comparable(configs, ("flow.horizon", "data.zero_shot_tasks", "model.image_size"))
    except ValueError as err:
        raise UserError(str(err)) from None
    cfg = next(iter(configs.values())) if configs else FlowGenConfig()
    check_split_samples(data_dir, args.split, cfg.data.zero_shot_tasks, "--data")
    for name in names:
        require_checkpoint(name)
    runs = [load_run(r) for r in names]
    demos = load_demos(
        data_dir, args.split, cfg.flow.horizon, cfg.model.image_size, cfg.data.zero_shot_tasks
    )
    if args.index >= len(demos):
        raise UserError(
            f"--index {args.index}: the {args.split} split of {data_dir} has {len(demos)} "
            f"samples (0..{len(demos) - 1})"
        )
    i = args.index
    with h5py.File(task_files(data_dir)[demos.task[i]], "r") as f:
        g = f["data"][demos.demo[i]]
        image, goal = g["obs/head_fixed_rgb"][0], g["goal_rgb"][()]
    batch = next(batches(demos.subset(slice(i, i + 1)), 1, "cpu"))
    flows, faf_steps = {}, None
    generator = torch.Generator().manual_seed(0)
    for model, run_cfg in runs:
        pred = model.generate(batch, generator=generator)[0].double().numpy()
        pred_px = to_pixels(pred, float(demos.image_px[i]))
        flows[method_name(run_cfg)] = pred_px
        if run_cfg.flow.method == "faf" and faf_steps is None:
            faf_steps = pred_px
    picture = figure(
        image, goal, demos.tracks_px[i], flows, faf_steps, args.scale, demos.point_is_ee[i]
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    write_rgb_png(np.ascontiguousarray(picture), out)
    print(f"wrote {out} ({demos.task[i]}/{demos.demo[i]}, {len(flows)} methods)")
    return 0
