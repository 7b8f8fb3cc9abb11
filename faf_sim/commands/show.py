"""`faf-sim show`: a PNG of I, G and the tracks over I, and an mp4 of the episode."""

from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser("show", help="pictures of a demo: I, G, tracks (PNG) and an mp4")
    p.add_argument("file", help="a demo file DIR/<Name>.hdf5")
    p.add_argument("--demo", type=int, default=0, help="demo index K (data/demo_K)")
    p.add_argument("--out", default=None, help="output stem (default: next to the file)")
    p.add_argument("--no-video", action="store_true", help="write the PNG only")
    p.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path

    import imageio.v2 as imageio

    from faf_sim.data.pictures import episode_frames, overview
    from faf_sim.data.reader import DemoReader

    path = Path(args.file)
    stem = Path(args.out) if args.out else path.with_name(f"{path.stem}_demo{args.demo}")
    stem.parent.mkdir(parents=True, exist_ok=True)
    with DemoReader(path) as reader:
        demo = reader.episode(args.demo)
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
