"""`faf-sim train-flow`: train Flow as Flow, a baseline or an ablation (resumes in --out)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "train-flow",
        help="train a flow-generation model (faf | fm | diffusion)",
        description="Train a flow-generation model on demo HDF5 files. Re-running with the same "
        "--out resumes from its checkpoint. Works unchanged under torchrun (DDP).",
    )
    p.add_argument("--method", choices=("faf", "fm", "diffusion"), default="faf")
    p.add_argument("--k", type=float, default=None, help="feedback gain k (0: ablation)")
    p.add_argument("--sigma0", type=float, default=None, help="noise std sigma0 (0: ablation)")
    p.add_argument(
        "--query-fourier-bands",
        type=int,
        default=None,
        help="diffusion: Fourier bands of each token's query point (default 0)",
    )
    p.add_argument(
        "--data", required=True, help="directory of <Task>.hdf5, or synthetic:R[:D] (generated)"
    )
    p.add_argument("--preset", choices=("cpu", "paper", "tiny"), default="cpu", help="tiny: tests")
    p.add_argument("--out", required=True, help="run directory (config, checkpoint, loss.csv)")
    p.add_argument("--steps", type=int, default=None, help="override the preset's steps")
    p.add_argument("--batch-size", type=int, default=None, help="override the global batch")
    p.add_argument("--lr", type=float, default=None, help="override the peak learning rate")
    p.add_argument("--warmup-steps", type=int, default=None)
    p.add_argument(
        "--shift-px", type=int, default=None, help="random-shift augmentation [model px]"
    )
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--num-workers", type=int, default=None)
    p.add_argument("--zero-shot-tasks", default=None, help="comma list of held-out tasks")
    p.add_argument("--resnet-weights", default=None, help="local ResNet-18 state dict to load")
    p.add_argument("--device", default=None, help="default: cuda if available, else cpu")
    p.add_argument("--threads", type=int, default=None, help="torch CPU threads")
    p.add_argument(
        "--snapshot-steps",
        type=_step_list,
        default=(),
        help="comma list of steps at which to keep the run as it is then, in OUT/snapshots/ "
        "(a learning curve from one run: eval-flow scores each like a run)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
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
    train_overrides = {
        "steps": args.steps,
        "batch_size": args.batch_size,
        "lr": args.lr,
        "warmup_steps": args.warmup_steps,
        "seed": args.seed,
        "num_workers": args.num_workers,
        "shift_px": args.shift_px,
    }
    train = replace(cfg.train, **{k: v for k, v in train_overrides.items() if v is not None})
    cfg = replace(cfg, train=train)
    if args.zero_shot_tasks is not None:
        tasks = tuple(t.strip() for t in args.zero_shot_tasks.split(",") if t.strip())
        cfg = replace(cfg, data=replace(cfg.data, zero_shot_tasks=tasks))
    if args.resnet_weights:
        cfg = replace(cfg, model=replace(cfg.model, resnet_weights=args.resnet_weights))
    return cfg


def _step_list(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(s) for s in text.split(",") if s.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a comma list of steps: {text!r}") from None


def run(args: argparse.Namespace) -> int:
    import torch

    from faf_sim.agents.flow.synthetic_data import resolve_data_dir
    from faf_sim.agents.flow.training import train_flow

    if args.threads:
        torch.set_num_threads(args.threads)
    cfg = build_config(args)
    data_dir = resolve_data_dir(args.data)
    summary = train_flow(
        cfg,
        data_dir,
        args.out,
        device=args.device,
        progress=not args.no_progress,
        snapshot_steps=args.snapshot_steps,
    )
    print(f"trained {args.method} to step {summary['step']}, last loss {summary['loss']:.5f}")
    return 0
