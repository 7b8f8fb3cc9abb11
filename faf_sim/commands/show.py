"""`faf-sim show`: a PNG of I, G and the tracks over I, and an mp4 of the episode."""

from __future__ import annotations

from faf_sim.commands.errors import UserError, non_negative_int, output_file, require_demo_file

# What the pictures draw (faf_sim.data.pictures), per demo group.
SHOWN = (
    "obs/head_fixed_rgb",
    "ee_mask",
    "goal_rgb",
    "flow/tracks",
    "flow/visible",
    "flow/point_is_ee",
)


def register(subparsers) -> None:
    p = subparsers.add_parser("show", help="pictures of a demo: I, G, tracks (PNG) and an mp4")
    p.add_argument("file", help="a demo file DIR/<Name>.hdf5")
    p.add_argument("--demo", type=non_negative_int, default=0, help="demo index K (data/demo_K)")
    p.add_argument("--out", default=None, help="output stem (default: next to the file)")
    p.add_argument("--no-video", action="store_true", help="write the PNG only")
    p.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path

    import imageio.v2 as imageio

    from faf_sim.data.pictures import episode_frames, overview
    from faf_sim.data.reader import DemoReader, demo_sort_key

    path = require_demo_file(args.file)
    stem = Path(args.out) if args.out else path.with_name(f"{path.stem}_demo{args.demo}")
    for suffix in (".png", ".mp4"):
        output_file(stem.with_suffix(suffix), "--out")
    with DemoReader(path) as reader:
        name = f"demo_{args.demo}"
        if name not in reader.data:
            names = sorted(reader.data.keys(), key=demo_sort_key)
            held = f"{names[0]}..{names[-1]}" if names else "no demos"
            raise UserError(f"--demo {args.demo}: {path} has no {name} (it holds {held})")
        missing = [key for key in SHOWN if key not in reader.data[name]]
        if missing:
            raise UserError(
                f"{path}: {name} has no {', '.join(missing)}, so there are no tracks over "
                "head_fixed to draw (not a demo of faf-sim collect?)"
            )
        demo = reader.episode(args.demo)
    stem.parent.mkdir(parents=True, exist_ok=True)
    png = stem.with_suffix(".png")
    imageio.imwrite(png, overview(demo))
    print(f"wrote {png}")
    if not args.no_video:
        mp4 = stem.with_suffix(".mp4")
        with imageio.get_writer(mp4, fps=10, macro_block_size=1) as writer:
            for frame in episode_frames(demo):
                writer.append_data(frame)
        print(f"wrote {mp4}")
    return 0
