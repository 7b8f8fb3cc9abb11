"""Would the other run close here? One run drives the Oracle's episodes (`--driver`, e.g. the
single-task run, which closes); at each of its policy calls before its first close, both the
driver and `--other` (e.g. the 13-task run, whose hand stops open near the fruit) predict
`--draws` chunks from the same observation, and each draw counts as a close if any of its
executed actions commands one (gripper > 0.5). Binned by the grasp site's distance from the
carried object's centre then, the two runs' close shares at the same states separate the
gripper's decision from the approach: if the other run closes as often as the driver where the
driver's hand is, its open hand stops because it never gets there (the approach); if it closes
much less, it does not decide to close where it is (the gripper).

The extra draws use their own generator, so the driver's episode is the one `faf-sim eval`
runs (the same seed, the same chunks).

python scripts/gripper_cross.py --driver runs/policy_single_PutFruitOnPlate \
    --other runs/policy_flow_firm_20k/snapshots/policy_flow_firm_20k_step7200 \
    --tasks PutFruitOnPlate --seeds 2000-2009 --goal-cache runs/goals --json cross.json
"""

from __future__ import annotations

import argparse
import itertools
import statistics
from pathlib import Path

import numpy as np
import torch
from grasp_diagnosis import (
    C_GRIPPER,
    CLOSE_COMMAND,
    carrying_tasks,
    grasp_offset_cm,
    seed_range,
    write_report,
)

BINS_CM = (0.0, 2.0, 3.0, 4.0, 6.0, 10.0)  # the grasp site's 3-D distance from the object
DRAW_SEED = 10_007  # the extra draws' generator: seed * DRAW_SEED, apart from the episode's own


def close_share(actor, obs: dict, draws: int, generator: torch.Generator) -> float:
    """The share of `draws` chunks of `actor` from `obs` whose executed part commands a close."""
    own = actor.generator
    actor.generator = generator  # not the episode's: its chunks stay those of a plain eval
    try:
        chunks = [actor.predict_chunk(obs)[: actor.cfg.execute] for _ in range(draws)]
    finally:
        actor.generator = own
    return float(np.mean([(c[:, C_GRIPPER] > CLOSE_COMMAND).any() for c in chunks]))


def episode(driver, other, env, seed: int, draws: int) -> dict:
    """The driver's episode from `reset(seed)`; both runs' close shares at its calls."""
    obs, info = env.reset(seed=seed, options=driver.reset_options() or None)
    actor = driver.episode(env, seed, obs, info)
    peer = other.episode(env, seed, obs, info)
    generators = [torch.Generator().manual_seed(seed * DRAW_SEED + i) for i in range(2)]
    u = env.unwrapped
    body = u.carried_body()
    calls, closed, success = [], None, False
    for step in itertools.count():  # until the env ends the episode
        if closed is None and not actor.queue:  # a call of the driver's, before its close
            calls.append(
                {
                    "step": step,
                    **grasp_offset_cm(u, body),
                    "driver": close_share(actor, obs, draws, generators[0]),
                    "other": close_share(peer, obs, draws, generators[1]),
                }
            )
        action = actor.act(obs)
        if closed is None and float(action[C_GRIPPER]) > CLOSE_COMMAND:
            closed = step
        obs, _, terminated, truncated, info = env.step(action)
        success = bool(info.get("success"))
        if terminated or truncated:
            break
    return {"seed": seed, "success": success, "close_step": closed, "calls": calls}


def binned(rows: list[dict]) -> list[dict]:
    """Per distance bin: the calls in it and the two runs' mean close shares."""
    calls = [c for r in rows for c in r["calls"]]
    out = []
    for lo, hi in zip(BINS_CM, BINS_CM[1:], strict=False):
        inside = [c for c in calls if lo <= c["d3_cm"] < hi]
        mean = {
            k: statistics.fmean(c[k] for c in inside) if inside else None
            for k in ("driver", "other")
        }
        out.append({"d3_cm": [lo, hi], "calls": len(inside), **mean})
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--driver", required=True, help="policy run that drives the episodes")
    p.add_argument("--other", required=True, help="policy run asked at the driver's states")
    p.add_argument("--goal-cache", default=None)
    p.add_argument("--tasks", default="PutFruitOnPlate")
    p.add_argument("--seeds", type=seed_range, default=seed_range("2000-2009"))
    p.add_argument("--draws", type=int, default=5, help="chunks per run and call")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--json", type=Path, required=True)
    args = p.parse_args(argv)
    tasks = carrying_tasks(p, args.tasks)
    if args.draws < 1:
        p.error(f"--draws {args.draws}: must be at least 1")

    import gymnasium as gym

    import faf_sim  # noqa: F401  (registers the tasks)
    from faf_sim.eval.rollout import PolicyRequest, load_policy
    from faf_sim.registry import env_id

    def source(run):
        return load_policy(
            PolicyRequest("oracle", run, threads=args.threads, goal_cache=args.goal_cache)
        )

    driver, other = source(args.driver), source(args.other)
    if driver.env_kwargs() != other.env_kwargs():
        p.error("--driver and --other need different envs (cameras, image size or physics)")
    rows, summary = {}, {}
    for task in tasks:
        env = gym.make(env_id(task), **driver.env_kwargs())
        rows[task] = [episode(driver, other, env, s, args.draws) for s in args.seeds]
        env.close()
        summary[task] = binned(rows[task])
        closed = sum(r["close_step"] is not None for r in rows[task])
        print(f"{task}: the driver closed in {closed}/{len(rows[task])}; "
              "close share by distance (driver / other):")  # fmt: skip
        for b in summary[task]:
            if b["calls"]:
                print(f"  {b['d3_cm'][0]:g}-{b['d3_cm'][1]:g} cm: {b['calls']:3d} calls, "
                      f"{b['driver']:.2f} / {b['other']:.2f}", flush=True)  # fmt: skip
    write_report(
        args.json,
        driver=args.driver,
        other=args.other,
        draws=args.draws,
        summary=summary,
        tasks=rows,
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
