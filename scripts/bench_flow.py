"""Inference benchmark of the flow models: `python scripts/bench_flow.py [--preset cpu] ...`.

The same as `faf-sim bench-flow`; prints one JSON line {"faf_ms", "fm_ms", "diffusion_ms"}.
"""

from __future__ import annotations

import sys

from faf_sim.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench-flow", *sys.argv[1:]]))
