"""Rewrite tests/golden/expert_steps.json: each task's first expert steps of a fixed seed,
hashed, with the MuJoCo version and the commit that made them.

    python scripts/update_goldens.py

Run it after an intended change of physics (MuJoCo, mink or daqp versions, the scene, the
controller) and commit the file with the change; tests/test_golden.py fails by name on any
unintended one. The digest is the SHA-256 of `data.qpos` (float64: the robot's joints and
every object's pose) after reset and after each of `STEPS` `env.step(expert.act(obs))` in
`obs_mode="state"`, for each physics setting of `PHYSICS`: the env's defaults, and the
`legacy` setting the flow studies' data of results/ was collected with (no gaze control, IK
from the measured joints), whose goldens must never change while those results stand.
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

from faf_sim import registry
from faf_sim.eval.provenance import software_versions

GOLDEN_PATH = Path(__file__).resolve().parents[1] / "tests" / "golden" / "expert_steps.json"
SEED = 0
STEPS = 50  # control steps [0.1 s each]
# name -> env kwargs of a physics setting the goldens cover
PHYSICS = {"default": {}, "legacy": {"gaze": False, "ik_feedback": "measured"}}


def golden_tasks() -> list[str]:
    """Every registered task: the 13 benchmark tasks and the warm-up ReachTarget."""
    return list(registry.tasks())


def expert_steps_digest(
    name: str, seed: int = SEED, steps: int = STEPS, env_kwargs: dict | None = None
) -> dict:
    """`{"steps", "sha256"}` of task `name`'s first `steps` expert steps from `reset(seed)`
    (the env made with `env_kwargs`); `steps` is fewer if the episode ends before."""
    env = gym.make(registry.env_id(name), obs_mode="state", **(env_kwargs or {}))
    try:
        obs, _ = env.reset(seed=seed)
        expert = registry.make_expert(env, seed)
        data = env.unwrapped.data
        h = hashlib.sha256(np.ascontiguousarray(data.qpos, dtype=np.float64).tobytes())
        done = 0
        while done < steps:
            obs, _, terminated, truncated, _ = env.step(expert.act(obs))
            h.update(np.ascontiguousarray(data.qpos, dtype=np.float64).tobytes())
            done += 1
            if terminated or truncated:
                break
    finally:
        env.close()
    return {"steps": done, "sha256": h.hexdigest()}


def main() -> None:
    versions = software_versions()
    physics = {}
    for setting, kwargs in PHYSICS.items():
        goldens = {}
        for name in golden_tasks():
            start = time.perf_counter()
            goldens[name] = expert_steps_digest(name, env_kwargs=kwargs)
            took = time.perf_counter() - start
            print(f"{setting} {name}: {goldens[name]['sha256'][:12]} ({took:.2f} s)")
        physics[setting] = {"env_kwargs": kwargs, "tasks": goldens}
    record = {
        "what": f"sha256 of data.qpos (float64) after reset(seed={SEED}) and after each of the "
        f"first {STEPS} expert steps, obs_mode='state' (scripts/update_goldens.py)",
        "seed": SEED,
        "mujoco": versions["mujoco"],
        "commit": versions["commit"],
        "software": versions,
        "physics": physics,
    }
    GOLDEN_PATH.parent.mkdir(parents=True, exist_ok=True)
    GOLDEN_PATH.write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {GOLDEN_PATH} (mujoco {versions['mujoco']}, commit {versions['commit']})")


if __name__ == "__main__":
    main()
