"""Where a generated conditioning flow is off, step by step: for each episode, the flow a
flow-conditioned eval gives the policy at reset (the same draw as `faf-sim eval`'s: the same
seed, goal and flow run), scored against the episode's reference flow over the exact EE
points, at each of its H steps, in px of a 256 px image:

- `error_px[h]`: the mean distance of the EE points at step h (their mean over h is the eval's
  `flow_ade_px`, recorded beside them);
- `offset_px`: the mean signed offset (x right, y down) of the EE points at the last step,
  and `reference_end_px` where the reference puts them then (their mean);
- `reference_motion_px` / `flow_motion_px`: how far the EE points move from step 0 to the
  last in the reference and in the flow (a flow that stops short moves less);
- `body_yaw_deg`: with `--body-yaw NAME`, that body's yaw at reset in the tasks that have it
  (e.g. `tabletop_drawer`, the drawers' chest), and in the table the Spearman correlation of
  the sideways offset with it;

joined with each `--episodes` report's success on the same seed (`faf-sim eval` JSONs, e.g.
FaF's and the Oracle's rows), so that the flows of the episodes the Oracle solves and FaF does
not can be set beside those both solve. No env is stepped: a reset and a flow per episode.
Beside the JSON, a Markdown table (`summary_rows`): per task, the flows' median errors and each
joined row's successes among the episodes whose flow ends within `--split-px` of the reference
(last step) and beyond it. `--png-seeds TASK:SEED,...` draws those episodes' EE tracks (I, G, the
reference's in green and the generated flow's in red over I, and the same closer around the
reference's end), one row each, into `--json`'s .png. `--pair A,B` (two joined rows' labels)
adds a table of the flows grouped by which of the two rows succeed in each episode.

python scripts/flow_error_steps.py --policy faf --policy-run RUN --flow-run FLOW \
    --tasks OpenDrawer --seeds 1000-1019 --goal-cache runs/goals \
    --episodes faf@step14400_OpenDrawer.json oracle@step14400_OpenDrawer.json --json out.json
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

import numpy as np
from grasp_diagnosis import seed_range, write_report  # scripts/, beside this file


def step_errors(flow_px: np.ndarray, reference_px: np.ndarray, is_ee: np.ndarray) -> dict:
    """Scores of one flow `(H, N, 2)` against its reference `(H, N, 2)` over the points `is_ee
    (N,)`, both in px of a 256 px image (see the module docstring)."""
    flow, ref = flow_px[:, is_ee], reference_px[:, is_ee]
    return {
        "error_px": np.linalg.norm(flow - ref, axis=-1).mean(axis=1).tolist(),
        "offset_px": (flow[-1] - ref[-1]).mean(axis=0).tolist(),
        "reference_end_px": ref[-1].mean(axis=0).tolist(),
        "reference_motion_px": float(np.linalg.norm(ref[-1] - ref[0], axis=-1).mean()),
        "flow_motion_px": float(np.linalg.norm(flow[-1] - flow[0], axis=-1).mean()),
    }


def overlay_row(first, goal, reference_px, flow_px, is_ee, title: str, zoom: int = 3):
    """One picture row, 256 px panels: I (head_fixed frame 0), G, the EE points' reference
    (green) and generated (red) tracks over I, and the same around the reference's last
    point, `zoom` times nearer. Flows in px of a 256 px image."""
    import cv2

    def up(image):
        return cv2.resize(image, (256, 256), interpolation=cv2.INTER_NEAREST)

    def tracks(image, offset=(0.0, 0.0), scale=1.0):
        out = (0.7 * image).astype(np.uint8)
        for flow, color in ((reference_px, (0, 255, 0)), (flow_px, (255, 60, 60))):
            pts = np.round((flow[:, is_ee] - offset) * scale).astype(int)
            for n in range(pts.shape[1]):
                for h in range(len(pts) - 1):
                    cv2.line(out, tuple(pts[h, n]), tuple(pts[h + 1, n]), color, 1, cv2.LINE_AA)
                cv2.circle(out, tuple(pts[-1, n]), 2, color, -1, cv2.LINE_AA)
        return out

    image = up(np.asarray(first))
    end = reference_px[-1, is_ee].mean(axis=0)
    half = 128 / zoom
    corner = np.clip(end - half, 0, 256 - 2 * half)
    x0, y0 = (int(round(c)) for c in corner)
    crop = up(image[y0 : y0 + int(2 * half), x0 : x0 + int(2 * half)])
    row = np.concatenate(
        [image, up(np.asarray(goal)), tracks(image), tracks(crop, (x0, y0), zoom)], axis=1
    )
    cv2.putText(row, title, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1,
                cv2.LINE_AA)  # fmt: skip
    return row


def body_yaw_deg(env, name: str | None) -> float | None:
    """The yaw [deg] of body `name` in `env` (None: no name, or no such body in this task)."""
    import mujoco

    body = -1 if name is None else mujoco.mj_name2id(env.model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body < 0:
        return None
    mat = env.data.xmat[body].reshape(3, 3)
    return float(np.degrees(np.arctan2(mat[1, 0], mat[0, 0])))


def successes(paths) -> dict:
    """{label: {(task, seed): success}} of `faf-sim eval` reports."""
    out: dict = {}
    for path in paths:
        report = json.loads(Path(path).read_text())
        rows = out.setdefault(report["label"], {})
        for e in report["episodes"]:
            rows[(e["task"], int(e["seed"]))] = bool(e["success"])
    return out


def summary_rows(tasks: dict, split_px: float) -> list[str]:
    """Markdown rows of the module docstring's table, from the JSON's `tasks`."""
    from scipy.stats import spearmanr

    labels = sorted({k[len("success_") :] for rows in tasks.values() for r in rows for k in r
                     if k.startswith("success_")})  # fmt: skip
    head = ["task", "flows", "ADE", "last step", "sideways", "sideways ~ yaw"]
    head += [f"{label} {side} {split_px:g} px" for label in labels for side in ("<", ">=")]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for task, rows in tasks.items():
        scored = [r for r in rows if "error_px" in r]
        if not scored:
            continue
        near = [r for r in scored if r["error_px"][-1] < split_px]
        far = [r for r in scored if r["error_px"][-1] >= split_px]
        cells = [
            task,
            str(len(scored)),
            f"{statistics.median(r['flow_ade_px'] for r in scored):.1f}",
            f"{statistics.median(r['error_px'][-1] for r in scored):.1f}",
            f"{statistics.median(abs(r['offset_px'][0]) for r in scored):.1f}",
        ]
        yawed = [r for r in scored if r.get("body_yaw_deg") is not None]
        if len(yawed) >= 3:
            rho = spearmanr([r["body_yaw_deg"] for r in yawed], [r["offset_px"][0] for r in yawed])
            cells.append(f"{rho.statistic:.2f} (p = {rho.pvalue:.2g})")
        else:
            cells.append("")
        for label in labels:
            ok = [sum(bool(r.get(f"success_{label}")) for r in part) for part in (near, far)]
            cells += [f"{ok[0]} / {len(near)}", f"{ok[1]} / {len(far)}"]
        out.append("| " + " | ".join(cells) + " |")
    return out


def outcome_rows(tasks: dict, pair: tuple[str, str]) -> list[str]:
    """Markdown rows: per task, the episodes grouped by which of the joined rows `pair` = (A, B)
    succeed (both, A only, B only, neither), and their flows' medians: ADE, the last step's
    error, the worst step's, the sideways offset. Which flows does B fail with where A does
    not (A: the Oracle, B: a generated flow's row)?"""
    a, b = pair
    head = ["task", "outcome", "episodes", "ADE", "last step", "worst step", "sideways"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    groups = (("both", True, True), (f"{a} only", True, False), (f"{b} only", False, True),
              ("neither", False, False))  # fmt: skip
    for task, rows in tasks.items():
        scored = [r for r in rows if "error_px" in r]
        for name, ok_a, ok_b in groups:
            part = [r for r in scored if bool(r.get(f"success_{a}")) == ok_a
                    and bool(r.get(f"success_{b}")) == ok_b]  # fmt: skip
            cells = [task, name, str(len(part))]
            for value in (
                lambda r: r["flow_ade_px"],
                lambda r: r["error_px"][-1],
                lambda r: max(r["error_px"]),
                lambda r: abs(r["offset_px"][0]),
            ):
                cells.append(f"{statistics.median(map(value, part)):.1f}" if part else "-")
            out.append("| " + " | ".join(cells) + " |")
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", default="faf", help="a generated flow's method: faf, fm, diffusion")
    p.add_argument("--policy-run")
    p.add_argument("--flow-run")
    p.add_argument("--goal-cache", default=None)
    p.add_argument("--tasks", help="comma-separated")
    p.add_argument("--seeds", type=seed_range, default=seed_range("1000-1019"))
    p.add_argument("--episodes", nargs="*", default=[], help="faf-sim eval reports to join")
    p.add_argument("--split-px", type=float, default=10.0, help="the table's last-step split")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--json", type=Path, required=True)
    p.add_argument("--summary-only", action="store_true", help="the table of an existing --json")
    p.add_argument("--png-seeds", default="", help="TASK:SEED,... to draw (see above)")
    p.add_argument("--body-yaw", default=None, help="a body whose yaw at reset to record")
    p.add_argument(
        "--pair",
        default=None,
        metavar="A,B",
        help="two joined rows' labels: a second table groups the episodes by which succeed",
    )
    args = p.parse_args(argv)
    pair = tuple(args.pair.split(",")) if args.pair else None
    if pair is not None and len(pair) != 2:
        p.error(f"--pair {args.pair!r}: name two rows' labels, e.g. oracle,faf")
    if not args.summary_only:
        if not (args.policy_run and args.flow_run and args.tasks):
            p.error("--policy-run, --flow-run and --tasks are needed (or --summary-only)")
        runs = {k: getattr(args, k) for k in ("policy", "policy_run", "flow_run", "goal_cache")}
        write_report(
            args.json, **runs, episodes=args.episodes, split_px=args.split_px, tasks=score(args)
        )
    tasks = json.loads(args.json.read_text())["tasks"]
    table = args.json.with_suffix(".md")
    table.write_text(
        f"Conditioning flows against their reference, EE points, px of a 256 px image "
        f"(`{Path(__file__).name}`): medians; last step and sideways (|x offset|) at step H-1; "
        f"Spearman's rank correlation of the x offset with --body-yaw's yaw where recorded; "
        f"successes [of episodes] with the last step's error below and above the split.\n\n"
        + "\n".join(summary_rows(tasks, args.split_px))
        + "\n"
        + (
            f"\nBy outcome: the episodes grouped by which of {pair[0]} and {pair[1]} succeed; "
            "the flows' medians (worst step: the step of largest error).\n\n"
            + "\n".join(outcome_rows(tasks, pair))
            + "\n"
            if pair
            else ""
        )
    )
    print(f"wrote {table}")
    return 0


def score(args) -> dict:
    """{task: [row per seed]} of the module docstring, printed as they come."""
    import gymnasium as gym

    import faf_sim  # noqa: F401  (registers the tasks)
    from faf_sim.agents.flow.dataset import to_pixels
    from faf_sim.agents.policy.actor import METRIC_IMAGE_PX
    from faf_sim.eval.rollout import PolicyRequest, load_policy
    from faf_sim.registry import env_id

    joined = successes(args.episodes)
    drawn = {(t, int(n)) for t, n in (x.split(":") for x in args.png_seeds.split(",") if x)}
    panels = []
    request = PolicyRequest(
        args.policy,
        args.policy_run,
        args.flow_run,
        threads=args.threads,
        goal_cache=args.goal_cache,
    )
    source = load_policy(request)
    rows = {}
    for task in args.tasks.split(","):
        env = gym.make(env_id(task), **source.env_kwargs())
        rows[task] = []
        for seed in args.seeds:
            obs, info = env.reset(seed=seed, options=source.reset_options())
            actor = source.episode(env, seed, obs, info)
            R = float(info["goal_rgb"].shape[0])
            is_ee = np.asarray(info["goal_point_is_ee"], dtype=bool)
            row = {"seed": seed, "flow_ade_px": actor.stats.flow_ade_px}
            row["body_yaw_deg"] = body_yaw_deg(env.unwrapped, args.body_yaw)
            if is_ee.any():
                scale = METRIC_IMAGE_PX / R
                flow_px = to_pixels(actor.flow[0].cpu().double().numpy(), R) * scale
                reference = np.asarray(info["goal_flow"], dtype=np.float64) * scale
                row.update(step_errors(flow_px, reference, is_ee))
                if (task, seed) in drawn:
                    title = f"{task} {seed}: reference green, {args.policy} red"
                    panels.append(
                        overlay_row(
                            info["goal_initial_rgb"],
                            info["goal_rgb"],
                            reference,
                            flow_px,
                            is_ee,
                            title,
                        )
                    )
            row.update({f"success_{label}": s.get((task, seed)) for label, s in joined.items()})
            rows[task].append(row)
            print(json.dumps(row), flush=True)
        env.close()
        last = [r["error_px"][-1] for r in rows[task] if "error_px" in r]
        if last:
            print(f"{task}: median last-step error {statistics.median(last):.1f} px", flush=True)
    if panels:
        import imageio.v3 as iio

        iio.imwrite(args.json.with_suffix(".png"), np.concatenate(panels, axis=0))
        print(f"wrote {args.json.with_suffix('.png')}")
    return rows


if __name__ == "__main__":
    raise SystemExit(main())
