"""Offline: how far from the demo's grasp does a policy's chunk put the close, on the demos
themselves? For each demo of the carrying tasks, the chunk predicted `--lead` steps before
the expert's first close command, with that step's recorded cameras, state and exact flow (as
the Oracle sees them). At the chunk index of the close it scores the predicted position against
the expert's commanded position:

- over `--samples` draws of the starting noise (noise scale 1, the learned distribution): the
  error of their mean (bias), their spread around it (RMS), the median error of one draw, and
  the share of draws that command a close there (gripper > 0.5; its mean over the demos in
  the summary, the distances' medians), and whether their median command closes (a vote of
  the draws, `eval --gripper-draws`; its mean over the demos in the summary);
- at each `--noise-scales` value below 1, the same from the same draws scaled (0: one chunk).

On the training demos this separates an underfit chunk (its mean misses the expert's grasp on
demos it was trained on) from one that is right on average but sampled too widely (small bias,
large spread), and both from a failure to generalize (on demos of other seeds, `--data` of a
held-out collection). No env is stepped: minutes, not an eval.

python scripts/chunk_at_close.py --policy-run runs/policy_flow --data data/ --json train.json
python scripts/chunk_at_close.py --policy-run runs/policy_flow --data data_val/ --json val.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
from grasp_diagnosis import CARRYING, CLOSE_COMMAND  # scripts/, beside this file

from faf_sim.agents.policy.actions import GRIPPER  # the gripper's index in the 10-vector action

MEANS = ("close_fraction", "vote_closes")  # summarized by their mean over the demos


def first_close(actions: np.ndarray) -> int | None:
    """Index of a demo's first action (T, 10) that commands a close, None if none does."""
    closing = np.flatnonzero(actions[:, GRIPPER] > CLOSE_COMMAND)
    return int(closing[0]) if len(closing) else None


def offsets_cm(pred: np.ndarray, true: np.ndarray) -> dict:
    """Horizontal and 3-D distances [cm] of positions `pred (..., 3)` from `true (3,)`."""
    d = pred - true
    return {
        "dxy_cm": 100.0 * np.linalg.norm(d[..., :2], axis=-1),
        "d3_cm": 100.0 * np.linalg.norm(d, axis=-1),
    }


def score_demo(model, sample: dict, j: int, true: np.ndarray, samples: int, scales, seed: int):
    """Scores of the chunks at one demo's close (see the module docstring)."""
    import torch

    batch = {k: v[None].expand(samples, *v.shape) for k, v in sample.items() if k != "actions"}
    out = {}
    for scale in (1.0, *scales):
        generator = torch.Generator().manual_seed(seed)  # the same draws at every scale
        chunk = model.predict(batch, generator=generator, noise_scale=scale).double().numpy()
        pos, grip = chunk[:, j, :3], chunk[:, j, GRIPPER]
        key = f"scale_{scale:g}"
        mean = pos.mean(0)
        out[key] = {
            "bias_dxy_cm": float(offsets_cm(mean, true)["dxy_cm"]),
            "bias_d3_cm": float(offsets_cm(mean, true)["d3_cm"]),
            "spread_cm": float(100.0 * np.sqrt(((pos - mean) ** 2).sum(-1).mean())),
            "draw_dxy_cm": float(np.median(offsets_cm(pos, true)["dxy_cm"])),
            "draw_d3_cm": float(np.median(offsets_cm(pos, true)["d3_cm"])),
            "close_fraction": float((grip > CLOSE_COMMAND).mean()),
            # whether the draws' median command closes (torch's median, the lower middle, as
            # `eval --gripper-draws` takes it): a vote of the draws
            "vote_closes": float(np.sort(grip)[(len(grip) - 1) // 2] > CLOSE_COMMAND),
        }
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy-run", required=True, help="a flow-conditioned train-policy run")
    p.add_argument("--data", required=True, help="demo files (faf-sim collect)")
    p.add_argument("--tasks", default=",".join(CARRYING))
    p.add_argument("--lead", type=int, default=4, help="steps before the close of the chunk")
    p.add_argument("--samples", type=int, default=16, help="noise draws per demo")
    p.add_argument("--noise-scales", default="0.5,0", help="scales scored beside 1")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--json", required=True)
    args = p.parse_args(argv)

    import torch

    from faf_sim.agents.policy.actor import load_policy
    from faf_sim.agents.policy.dataset import PolicyDataset, load_policy_demos
    from faf_sim.eval.provenance import software_versions

    torch.set_num_threads(args.threads)
    model, cfg = load_policy(args.policy_run)
    if cfg.cond != "flow":
        p.error(f"{args.policy_run} is a --cond {cfg.cond} run; this scores flow-conditioned ones")
    if cfg.action_frame != "episode":
        p.error(f"{args.policy_run} predicts in the {cfg.action_frame!r} frame; this scores "
                "episode-frame chunks")  # fmt: skip
    if not 0 <= args.lead < cfg.chunk:
        p.error(f"--lead {args.lead} must be in 0..{cfg.chunk - 1} (the run's chunk)")
    tasks = tuple(t for t in args.tasks.split(",") if t)
    scales = tuple(float(s) for s in args.noise_scales.split(",") if s)
    cfg = replace(cfg, tasks=tasks)
    demos = load_policy_demos(args.data, cfg)
    dataset = PolicyDataset(demos, cfg)  # sample action_start[d] + t is step t of demo d
    rows = []
    for d in range(len(demos)):
        start = int(demos.action_start[d])
        actions = demos.actions[start : start + int(demos.num_actions[d])]
        close = first_close(actions)
        if close is None:
            continue
        t = max(0, close - args.lead)
        sample = dataset[start + t]
        scores = score_demo(
            model, sample, close - t, actions[close, :3].astype(np.float64), args.samples,
            scales, seed=int(demos.seed[d]),
        )  # fmt: skip
        rows.append({"task": demos.task[d], "seed": int(demos.seed[d]), "close_step": close,
                     **scores})  # fmt: skip
        s1 = scores["scale_1"]
        others = ", ".join(f"{k[6:]}: {v['draw_dxy_cm']:5.1f}" for k, v in scores.items())
        print(f"{demos.task[d]:16s} seed {demos.seed[d]:5d}: bias {s1['bias_dxy_cm']:5.1f} cm, "
              f"spread {s1['spread_cm']:5.1f} cm; a draw's dxy [cm] at scale {others}",
              flush=True)  # fmt: skip
    summary = {}
    for key in rows[0]:
        if not key.startswith("scale_"):
            continue
        # medians of the distances; the close fraction's and the vote's means over the demos
        # (at scale 0 each demo's is 0 or 1)
        summary[key] = {
            name: (statistics.fmean if name in MEANS else statistics.median)(
                [r[key][name] for r in rows]
            )
            for name in rows[0][key]
        }
        summary[key]["within_2cm_dxy"] = sum(r[key]["draw_dxy_cm"] <= 2.0 for r in rows)
    per_task = {
        task: {
            key: statistics.median(r[key]["draw_dxy_cm"] for r in rows if r["task"] == task)
            for key in summary
        }
        for task in tasks
        if any(r["task"] == task for r in rows)
    }
    report = {
        "command_line": " ".join(sys.argv),
        **software_versions(),
        "policy_run": args.policy_run,
        "data": args.data,
        "lead": args.lead,
        "samples": args.samples,
        "demos": len(rows),
        "median": summary,
        "median_draw_dxy_cm_per_task": per_task,
        "demos_scored": rows,
    }
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps({"demos": len(rows), "median": summary}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
