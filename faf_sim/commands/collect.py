"""`faf-sim collect`: scripted-expert demos with exact flows into DIR/<Name>.hdf5."""

from __future__ import annotations


def _shard(text: str) -> tuple[int, int]:
    import argparse

    try:
        i, n = (int(x) for x in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--shard {text!r}: expected i/n, e.g. 0/4") from None
    if not (n >= 1 and 0 <= i < n):
        raise argparse.ArgumentTypeError(f"--shard {text!r}: expected 0 <= i < n")
    return i, n


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "collect", help="run the scripted experts and write HDF5 demos with exact point tracks"
    )
    p.add_argument("--tasks", default="all", help='"all" (the 13 benchmark tasks) or Name,Name')
    p.add_argument("--episodes", type=int, default=30, help="successful demos per task")
    p.add_argument("--out", required=True, help="output directory (one <Name>.hdf5 per task)")
    p.add_argument("--seed-start", type=int, default=0, help="first seed tried")
    p.add_argument("--workers", type=int, default=1, help="processes collecting episodes")
    p.add_argument("--shard", type=_shard, default=(0, 1), help="i/n: this machine's share")
    p.add_argument("--merge", action="store_true", help="merge finished shard files and exit")
    p.add_argument("--image-size", type=int, default=128, help="stored image side [px]")
    p.add_argument("--grid-size", type=int, default=10, help="query grid side (N = size²)")
    p.add_argument(
        "--cameras", default="head_fixed,hand_camera", help="cameras stored (head_fixed first)"
    )
    p.add_argument("--post-success-steps", type=int, default=0, help="steps kept after success")
    p.add_argument("--compression", default="gzip", choices=("gzip", "lzf", "none"))
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    import json
    import time

    from faf_sim.data.collect import collect
    from faf_sim.data.config import CollectConfig
    from faf_sim.data.merge import merge_shards
    from faf_sim.registry import resolve_task_names
    from faf_sim.tracking.episode import RecordConfig
    from faf_sim.tracking.tracker import TrackConfig

    names = resolve_task_names(args.tasks)
    if args.merge:
        for name in names:
            print(f"merged {merge_shards(args.out, name)}")
        return 0
    config = CollectConfig(
        record=RecordConfig(
            image_size=args.image_size,
            cameras=tuple(c.strip() for c in args.cameras.split(",")),
            track=TrackConfig(grid_size=args.grid_size),
            post_success_steps=args.post_success_steps,
        ),
        compression=args.compression,
    )
    start = time.perf_counter()
    summary = collect(
        names,
        args.episodes,
        args.out,
        args.seed_start,
        args.workers,
        args.shard,
        config,
        progress=not args.quiet,
    )
    minutes = (time.perf_counter() - start) / 60.0
    print(json.dumps({"minutes": round(minutes, 3), "tasks": summary}, indent=1))
    short = [name for name, s in summary.items() if s["demos"] < s.get("needed", 0)]
    return 1 if short else 0
