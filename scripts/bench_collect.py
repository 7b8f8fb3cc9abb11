"""Benchmark of `faf-sim collect`: demos/min and MB per demo (a script, not a test).

python scripts/bench_collect.py --tasks all --episodes 30 --workers 2 --out /tmp/bench
"""

from __future__ import annotations

import argparse
import json
import shutil
import time
from pathlib import Path

from faf_sim.data.collect import collect
from faf_sim.data.config import CollectConfig
from faf_sim.registry import resolve_task_names
from faf_sim.tracking.episode import RecordConfig


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--tasks", default="all")
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--image-size", type=int, default=128)
    parser.add_argument("--out", default="/tmp/faf_sim_bench_collect")
    parser.add_argument("--keep", action="store_true", help="keep the files (default: fresh run)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    if out.exists() and not args.keep:
        shutil.rmtree(out)
    config = CollectConfig(record=RecordConfig(image_size=args.image_size))
    report = {}
    total_start = time.perf_counter()
    for task in resolve_task_names(args.tasks):
        start = time.perf_counter()
        summary = collect([task], args.episodes, out, 0, args.workers, config=config)[task]
        minutes = (time.perf_counter() - start) / 60.0
        size_mb = Path(summary["path"]).stat().st_size / 1e6 if summary["demos"] else 0.0
        report[task] = {
            **summary,
            "minutes": round(minutes, 3),
            "demos_per_min": round(summary["demos"] / minutes, 2) if minutes > 0 else None,
            "mb_per_demo": round(size_mb / max(summary["demos"], 1), 3),
        }
        print(json.dumps({task: report[task]}))
    demos = sum(r["demos"] for r in report.values())
    minutes = (time.perf_counter() - total_start) / 60.0
    report["_total"] = {"demos": demos, "minutes": round(minutes, 3),
                        "demos_per_min": round(demos / minutes, 2)}  # fmt: skip
    print(json.dumps(report["_total"]))
    return report


if __name__ == "__main__":
    main()
