"""Rewrite tests/golden/expert_steps.json: each task's first expert steps of a fixed seed,
with the MuJoCo version and the commit that made them.

    python scripts/update_goldens.py            # after an intended change of physics
    python scripts/update_goldens.py --add-cpu  # on a new kind of CPU, physics unchanged
    python scripts/update_goldens.py --changed BinPicking,BussingTable  # only these changed

Run it after an intended change of physics (MuJoCo, mink or daqp versions, the scene, the
controller) and commit the file with the change; tests/test_golden.py fails by name on any
unintended one. Two goldens per task and physics setting of `PHYSICS` (the env's defaults,
and the `legacy` setting the flow studies' data of results/ was collected with: no gaze
control, IK from the measured joints, whose goldens must never change while those results
stand; since the firm prop contacts it also sets `prop_contacts="soft"`):

- `qpos`: `data.qpos` (float64: the robot's joints and every object's pose) after
  `CHECK_STEP` `env.step(expert.act(obs))` from `reset(seed)` in `obs_mode="state"`, checked
  to `QPOS_ATOL` on any machine. Two CPUs round differently (OpenBLAS picks its kernels by
  CPU): at step 10 the trajectories of two kernels differ by ~1e-15, by step 50 of a contact-
  rich task by up to 5e-4, so only an early step can be compared across machines.
- `sha256`: the SHA-256 of `data.qpos` after reset and after each of `STEPS` steps, per
  kind of CPU (`cpu_kind()`), bit for bit: the same seed gives the same episode on the same
  machine. A CPU kind without a digest is not checked bit for bit; `--add-cpu` adds its
  digests after checking its `qpos` against the file's. Two machines that report the same
  CPU model can still round differently (two "AMD EPYC" hosts gave BussingTable's steps
  other bits, every other task's the same): there `--add-cpu` adds the
  second machine's digest beside the first, a list (`accepted_digests`). A full rewrite drops
  other CPUs' digests, since a change of physics makes them stale.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

from faf_sim import registry
from faf_sim.eval.provenance import software_versions

GOLDEN_PATH = Path(__file__).resolve().parents[1] / "tests" / "golden" / "expert_steps.json"
SEED = 0
STEPS = 50  # control steps [0.1 s each]
CHECK_STEP = 10  # the step whose qpos is compared on any machine
QPOS_ATOL = 1e-9  # CPUs differ by ~1e-15 at CHECK_STEP; a change of physics by far more
# name -> env kwargs of a physics setting the goldens cover
PHYSICS = {
    "default": {},
    "legacy": {"gaze": False, "ik_feedback": "measured", "prop_contacts": "soft"},
}


def golden_tasks() -> list[str]:
    """Every registered task: the 13 benchmark tasks and the warm-up ReachTarget."""
    return list(registry.tasks())


def cpu_kind() -> str:
    """The machine's architecture and CPU model: what decides the rounding of the physics."""
    model = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.machine()} {model}"


def accepted_digests(digests: dict, cpu: str) -> list[str]:
    """The digests recorded for CPU kind `cpu`: one machine's (a string) or several (a list)."""
    known = digests.get(cpu, [])
    return [known] if isinstance(known, str) else list(known)


def expert_steps_digest(
    name: str, seed: int = SEED, steps: int = STEPS, env_kwargs: dict | None = None
) -> dict:
    """`{"steps", "sha256", "qpos"}` of task `name`'s first `steps` expert steps from
    `reset(seed)` (the env made with `env_kwargs`): the digest of qpos over all of them, and
    qpos after `CHECK_STEP` (or the last, if fewer); `steps` is fewer if the episode ends
    before."""
    env = gym.make(registry.env_id(name), obs_mode="state", **(env_kwargs or {}))
    try:
        obs, _ = env.reset(seed=seed)
        expert = registry.make_expert(env, seed)
        data = env.unwrapped.data
        h = hashlib.sha256(np.ascontiguousarray(data.qpos, dtype=np.float64).tobytes())
        done, qpos = 0, data.qpos.tolist()
        while done < steps:
            obs, _, terminated, truncated, _ = env.step(expert.act(obs))
            h.update(np.ascontiguousarray(data.qpos, dtype=np.float64).tobytes())
            done += 1
            if done <= CHECK_STEP:
                qpos = data.qpos.tolist()
            if terminated or truncated:
                break
    finally:
        env.close()
    return {"steps": done, "sha256": h.hexdigest(), "qpos": qpos}


def qpos_mismatch(got: list[float], golden: list[float]) -> str | None:
    """Why qpos `got` is not `golden` to QPOS_ATOL, or None."""
    a, b = np.asarray(got, dtype=np.float64), np.asarray(golden, dtype=np.float64)
    if a.shape != b.shape:
        return f"qpos has {a.size} values, the goldens {b.size}"
    err = np.abs(a - b)
    if not np.all(err <= QPOS_ATOL):
        i = int(np.argmax(err))
        return f"qpos[{i}] differs by {err[i]:.3g} (> {QPOS_ATOL:g})"
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--add-cpu",
        action="store_true",
        help="keep the goldens; add this kind of CPU's digests (its qpos must match the file's)",
    )
    parser.add_argument(
        "--changed",
        default="",
        help="comma list of tasks whose expert changed on purpose: as --add-cpu for every other "
        "task and setting; these tasks' goldens are rewritten where their qpos differs (this "
        "CPU's digest only), kept where it does not",
    )
    args = parser.parse_args()
    changed = {t for t in args.changed.split(",") if t}
    unknown = changed - set(golden_tasks())
    if unknown:
        parser.error(f"--changed {','.join(sorted(unknown))}: not a task")
    old = json.loads(GOLDEN_PATH.read_text()) if args.add_cpu or changed else None
    cpu = cpu_kind()
    versions = software_versions()
    physics = {}
    for setting, kwargs in PHYSICS.items():
        goldens = {}
        for name in golden_tasks():
            start = time.perf_counter()
            got = expert_steps_digest(name, env_kwargs=kwargs)
            took = time.perf_counter() - start
            entry = {"steps": got["steps"], "sha256": {cpu: got["sha256"]}, "qpos": got["qpos"]}
            kept = None
            if old is not None:
                kept = old["physics"].get(setting, {"tasks": {}})["tasks"].get(name)
            rewrite = name in changed and (
                kept is None or "qpos" not in kept or qpos_mismatch(got["qpos"], kept["qpos"])
            )
            if rewrite:  # changed on purpose: this CPU's digest only, and the commit
                entry["commit"] = versions["commit"]
                print(f"{setting} {name}: changed")
            elif old is not None:
                if kept is None or kept["steps"] != got["steps"]:
                    raise SystemExit(f"{setting} {name}: not in the goldens, or other steps")
                if "qpos" in kept and (why := qpos_mismatch(got["qpos"], kept["qpos"])):
                    raise SystemExit(f"{setting} {name}: {why}: the physics changed, not the CPU")
                digests = kept["sha256"]
                if isinstance(digests, str):  # goldens from before the CPU kinds: one machine
                    digests = {"unrecorded CPU (the goldens' first machine)": digests}
                accepted = accepted_digests(digests, cpu)
                if accepted and got["sha256"] not in accepted:  # qpos agrees: another machine
                    print(f"{setting} {name}: another {cpu} machine's digest, kept beside")
                    accepted.append(got["sha256"])
                recorded = accepted or [got["sha256"]]
                recorded = recorded[0] if len(recorded) == 1 else recorded
                entry = {**kept, "sha256": {**digests, cpu: recorded}}
                entry.setdefault("qpos", got["qpos"])
            goldens[name] = entry
            print(f"{setting} {name}: {got['sha256'][:12]} ({took:.2f} s)")
        physics[setting] = {"env_kwargs": kwargs, "tasks": goldens}
    record = {
        "what": f"per task: qpos (float64) after {CHECK_STEP} expert steps from "
        f"reset(seed={SEED}), checked to {QPOS_ATOL:g} on any machine; sha256 of data.qpos "
        f"after reset and after each of the first {STEPS} expert steps, bit for bit, per kind "
        "of CPU; obs_mode='state' (scripts/update_goldens.py)",
        "seed": SEED,
        "mujoco": versions["mujoco"] if old is None else old["mujoco"],
        "commit": versions["commit"] if old is None else old["commit"],
        "software": versions if old is None else old["software"],
        "physics": physics,
    }
    GOLDEN_PATH.parent.mkdir(parents=True, exist_ok=True)
    GOLDEN_PATH.write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {GOLDEN_PATH} (mujoco {versions['mujoco']}, commit {versions['commit']}, {cpu})")


if __name__ == "__main__":
    main()
