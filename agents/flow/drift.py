"""Why the feedback term of Flow as Flow helps or not: drift and learned feedback gain.

Eq. 4 trains v_θ to pull a point that has left the ground truth back onto it with gain k. That
can only lower the error of generated flows if (a) generation drifts, i.e. its error grows
beyond what each single step gets wrong, and (b) the model has learned the pull for errors as
large as the ones it makes. This module measures both on held-out demos, per flow step h:

- `free_px`: error of the generated flow at step h (each step fed the model's own history);
- `one_step_px`: error of Ξ_{h−1} + v_θ(Ξ_{h−1} | Ξ_{<h−1}), the step predicted from the
  ground-truth history (teacher forcing, as in training). free ≫ one-step means drift;
- `gain[δ]`: the learned feedback gain at a perturbation of δ px: X = Ξ_h + δ u (u a random
  unit direction per point) and g = −⟨v_θ(X) − v_θ(Ξ_h), X − Ξ_h⟩ / |X − Ξ_h|². Eq. 4's
  target has g = k exactly; a k = 0 model should show g ≈ 0.

`kick_report` asks the end-to-end question behind the paper's claim that the feedback term
"enhances robustness to out-of-distribution samples": displace every region point by δ px at
one generated step (a kick in a random direction per point) and let generation go on from the
displaced history. `residual[δ][h]` = |X'_h − X_h| / δ, the part of the kick left at step h
(1 at the kicked step; Eq. 4's field with k = 1 removes it in one step; a model that has
learned no pull keeps it, or worse), beside the ADE of the kicked flows against the ground
truth.

Errors are in pixels of a `metric_px` image (256: the paper's), over the points of a region
(the exact EE region by default: the points on the hand at frame 0).
"""

from __future__ import annotations

import functools

import numpy as np
import torch

from faf_sim.eval.flow_metrics import ade

from .dataset import FlowDemos
from .evaluate import batches

DEFAULT_DELTAS_PX = (2.0, 6.0, 20.0, 60.0)
DEFAULT_KICKS_PX = (6.0, 20.0, 60.0)


def feedback_gain(velocity_fn, xi_h: torch.Tensor, delta: torch.Tensor, region: torch.Tensor):
    """Mean learned gain over `region` points: `velocity_fn(x) -> (B, S, N, 2)` at points
    `x (B, S, N, 2)`; `xi_h` the ground truth there, `delta` the perturbation (same shape),
    `region (B, N)` bool. Returns `(S,)` sums of per-point gains and `(S,)` counts."""
    dv = velocity_fn(xi_h + delta) - velocity_fn(xi_h)
    gain = -(dv * delta).sum(-1) / (delta * delta).sum(-1).clamp_min(1e-12)  # (B, S, N)
    mask = region[:, None, :].expand_as(gain)
    return (gain * mask).sum((0, 2)), mask.sum((0, 2))


DRIFT_REGIONS = ("ee_exact", "all")  # the regions whose points are known at step 0


def region_batches(demos: FlowDemos, region: str, batch_size: int):
    """Batches of `demos` restricted to the samples with points in `region`, each with its
    `(B, N)` bool mask of those points."""
    if region not in DRIFT_REGIONS:
        raise ValueError(f"region must be 'ee_exact' or 'all', got {region!r}")
    for batch in batches(demos, batch_size, "cpu"):
        ee = batch["point_is_ee"]  # (B, N) bool
        mask = ee if region == "ee_exact" else torch.ones_like(ee)
        keep = mask.any(1)
        if keep.any():
            yield {key: val[keep] for key, val in batch.items()}, mask[keep]


@torch.no_grad()
def drift_report(
    model,
    demos: FlowDemos,
    metric_px: float = 256.0,
    deltas_px=DEFAULT_DELTAS_PX,
    region: str = "ee_exact",
    batch_size: int = 32,
    seed: int = 0,
) -> dict:
    """`{"steps", "free_px", "one_step_px", "gain": {δ: [per step]}, "samples"}` for a Flow as
    Flow model (any k, σ0) on `demos`. Steps are h = 1..H−1 (h = 0 is the query grid);
    gains are at h = 0..H−2, the step whose velocity is perturbed."""
    horizon = model.horizon
    px_per_unit = metric_px / 2.0  # normalized [-1, 1] spans the metric image
    gen = torch.Generator().manual_seed(seed)
    free_sum = torch.zeros(horizon - 1, dtype=torch.float64)
    one_sum = torch.zeros(horizon - 1, dtype=torch.float64)
    count = torch.zeros(horizon - 1, dtype=torch.float64)
    gain_sum = {d: torch.zeros(horizon - 1, dtype=torch.float64) for d in deltas_px}
    gain_count = {d: torch.zeros(horizon - 1, dtype=torch.float64) for d in deltas_px}
    samples = 0
    for batch, mask in region_batches(demos, region, batch_size):
        xi = batch["tracks"]  # (B, H, N, 2) normalized
        samples += len(mask)
        ctx = model.context(batch)
        flow = model.generate(batch, ctx=ctx)  # (B, H, N, 2)
        velocity = functools.partial(model.teacher_forced_velocities, ctx, xi)  # x -> v_θ
        one_step = xi[:, :-1] + velocity(xi[:, :-1])  # predicted Ξ_{h+1}
        err_free = (flow[:, 1:] - xi[:, 1:]).norm(dim=-1) * px_per_unit  # (B, H-1, N)
        err_one = (one_step - xi[:, 1:]).norm(dim=-1) * px_per_unit
        m = mask[:, None, :].expand_as(err_free).double()
        free_sum += (err_free.double() * m).sum((0, 2))
        one_sum += (err_one.double() * m).sum((0, 2))
        count += m.sum((0, 2))
        for d in deltas_px:
            angle = torch.rand(xi[:, :-1].shape[:-1], generator=gen) * (2 * torch.pi)
            unit = torch.stack([angle.cos(), angle.sin()], -1)
            g, c = feedback_gain(velocity, xi[:, :-1], unit * (d / px_per_unit), mask)
            gain_sum[d] += g.double()
            gain_count[d] += c.double()
    if not samples:
        raise ValueError(f"no sample of these demos has points in region {region!r}")
    return {
        "region": region,
        "samples": samples,
        "steps": list(range(1, horizon)),
        "free_px": (free_sum / count).tolist(),
        "one_step_px": (one_sum / count).tolist(),
        "gain": {str(d): (gain_sum[d] / gain_count[d]).tolist() for d in deltas_px},
    }


@torch.no_grad()
def kick_report(
    model,
    demos: FlowDemos,
    metric_px: float = 256.0,
    kicks_px=DEFAULT_KICKS_PX,
    kick_step: int = 1,
    region: str = "ee_exact",
    batch_size: int = 32,
    seed: int = 0,
) -> dict:
    """`{"steps", "kick_step", "ade_px", "kicked_ade_px": {δ}, "residual": {δ: [per step]},
    "samples"}` for a Flow as Flow model on `demos`.

    Every point of the region is displaced by δ px in its own random direction at step
    `kick_step` (1..H−1) of generation; the other points are left alone. `residual` covers
    steps kick_step..H−1 and is averaged over the region's points; the ADEs are over the same
    points and all steps. The same directions are used for every model (`seed`)."""
    horizon = model.horizon
    if not 1 <= kick_step <= horizon - 1:
        raise ValueError(f"kick_step must be in 1..{horizon - 1}, got {kick_step}")
    px_per_unit = metric_px / 2.0  # normalized [-1, 1] spans the metric image
    gen = torch.Generator().manual_seed(seed)
    after = horizon - kick_step
    residual_sum = {d: torch.zeros(after, dtype=torch.float64) for d in kicks_px}
    kicked_ade = {d: [] for d in kicks_px}
    clean_ade, points, samples = [], 0.0, 0
    for batch, mask in region_batches(demos, region, batch_size):
        samples += len(mask)
        xi = batch["tracks"]  # (B, H, N, 2) normalized
        ctx = model.context(batch)
        flow = model.generate(batch, ctx=ctx)
        m = mask.double()  # (B, N)
        points += float(m.sum())
        clean_ade += _ade_px(flow, xi, mask, px_per_unit)
        for d in kicks_px:
            angle = torch.rand(mask.shape, generator=gen) * (2 * torch.pi)
            unit = torch.stack([angle.cos(), angle.sin()], -1)  # (B, N, 2)
            offsets = torch.zeros_like(xi)
            offsets[:, kick_step] = unit * (d / px_per_unit) * mask[..., None]
            kicked = model.generate(batch, ctx=ctx, offsets=offsets)
            moved = (kicked[:, kick_step:] - flow[:, kick_step:]).norm(dim=-1)  # (B, after, N)
            residual_sum[d] += (moved.double() * px_per_unit / d * m[:, None]).sum((0, 2))
            kicked_ade[d] += _ade_px(kicked, xi, mask, px_per_unit)
    if not samples:
        raise ValueError(f"no sample of these demos has points in region {region!r}")
    return {
        "region": region,
        "samples": samples,
        "kick_step": kick_step,
        "steps": list(range(kick_step, horizon)),
        "ade_px": float(np.mean(clean_ade)),
        "kicked_ade_px": {str(d): float(np.mean(kicked_ade[d])) for d in kicks_px},
        "residual": {str(d): (residual_sum[d] / points).tolist() for d in kicks_px},
        # per sample, in demo order, for paired comparisons of runs on the same kicks
        "ade_per_sample": [float(v) for v in clean_ade],
        "ade_increase_per_sample": {
            str(d): (np.asarray(kicked_ade[d]) - np.asarray(clean_ade)).tolist() for d in kicks_px
        },
    }


def _ade_px(flow, xi, mask, px_per_unit) -> list[float]:
    """Per-sample ADE [metric px] over the `mask (B, N)` points (eval-flow's definition)."""
    # ADE is translation-invariant: normalized units times px/unit are metric pixels
    return ade((flow * px_per_unit).numpy(), (xi * px_per_unit).numpy(), mask.numpy()).tolist()


def format_kick_report(name: str, split: str, report: dict) -> str:
    """A few aligned lines of one kick report, for the terminal."""
    lines = [
        f"{name} / {split} ({report['region']}, {report['samples']} samples); kick at step "
        f"{report['kick_step']}; residual at steps {report['steps'][0]}..{report['steps'][-1]}; "
        f"ADE {report['ade_px']:.2f} px unkicked"
    ]
    for d, res in report["residual"].items():
        lines.append(
            f"  kick {float(d):5.1f} px: ADE {report['kicked_ade_px'][d]:7.2f}  residual"
            + "".join(f"{v:6.2f}" for v in res)
        )
    return "\n".join(lines)


def format_report(name: str, split: str, report: dict) -> str:
    """A few aligned lines of one report, for the terminal."""

    def row(label, values):
        return f"  {label:<14}" + "".join(f"{v:8.2f}" for v in values)

    lines = [
        f"{name} / {split} ({report['region']}, {report['samples']} samples); "
        "columns: flow steps h = 1..H-1 (gains: the step perturbed, 0..H-2)",
        row("free px", report["free_px"]),
        row("one-step px", report["one_step_px"]),
    ]
    lines += [row(f"gain @{d} px", g) for d, g in report["gain"].items()]
    return "\n".join(lines)
