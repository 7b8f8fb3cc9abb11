"""Control steps per second of ReachTarget, state-only and with two 128 px cameras.

Prints one JSON line: {"state_steps_per_s": ..., "rgb_steps_per_s": ..., "import_s": ...}: the
first two are the median of several runs of random ee_pose actions near the robot (one
process), the last the median wall time of `import faf_sim` in a fresh interpreter.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np


def steps_per_second(obs_mode: str, steps: int, runs: int, seed: int = 0) -> float:
    import gymnasium as gym

    import faf_sim  # noqa: F401  (registers the envs)

    env = gym.make("faf_sim/ReachTarget-v0", obs_mode=obs_mode, image_size=128)
    rng = np.random.default_rng(seed)
    rates = []
    for run in range(runs):
        obs, _ = env.reset(seed=seed + run)
        start_pose = obs["ee_pose"]
        actions = []
        for _ in range(steps):  # targets within 10 cm of the start: a manipulation-like load
            pose = start_pose.copy()
            pose[:3] += rng.uniform(-0.1, 0.1, size=3)
            actions.append(np.concatenate([pose, [rng.uniform()]]).astype(np.float32))
        t0 = time.perf_counter()
        for action in actions:
            env.step(action)
        rates.append(steps / (time.perf_counter() - t0))
    env.close()
    return statistics.median(rates)


def import_seconds(runs: int) -> float:
    """Median wall time of `import faf_sim` in a new Python process [s]."""
    code = "import time; t = time.perf_counter(); import faf_sim; print(time.perf_counter() - t)"
    times = [
        float(
            subprocess.run(
                [sys.executable, "-c", code], capture_output=True, text=True, check=True
            ).stdout
        )
        for _ in range(runs)
    ]
    return statistics.median(times)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=200, help="control steps per run")
    parser.add_argument("--runs", type=int, default=5, help="runs per mode; the median is printed")
    args = parser.parse_args(argv)
    result = {
        "state_steps_per_s": round(steps_per_second("state", args.steps, args.runs), 1),
        "rgb_steps_per_s": round(steps_per_second("rgb", args.steps, args.runs), 1),
        "import_s": round(import_seconds(args.runs), 3),
    }
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
