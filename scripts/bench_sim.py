"""Simulation benchmark; the same as `faf-sim bench` (faf_sim/eval/bench_sim.py)."""

from faf_sim.eval.bench_sim import main

if __name__ == "__main__":
    main()
