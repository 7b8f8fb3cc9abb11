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

Errors are in pixels of a `metric_px` image (256: the paper's), over the points of a region
(the exact EE region by default: the points on the hand at frame 0).
"""

from __future__ import annotations

import functools

import torch

from .evaluate import batches
from .flow_dataset import FlowDemos

DEFAULT_DELTAS_PX = (2.0, 6.0, 20.0, 60.0)


def feedback_gain(velocity_fn, xi_h: torch.Tensor, delta: torch.Tensor, region: torch.Tensor):
    """Mean learned gain over `region` points: `velocity_fn(x) -> (B, S, N, 2)` at points
    `x (B, S, N, 2)`; `xi_h` the ground truth there, `delta` the perturbation (same shape),
    `region (B, N)` bool. Returns `(S,)` sums of per-point gains and `(S,)` counts."""
    dv = velocity_fn(xi_h + delta) - velocity_fn(xi_h)
    gain = -(dv * delta).sum(-1) / (delta * delta).sum(-1).clamp_min(1e-12)  # (B, S, N)
    mask = region[:, None, :].expand_as(gain)
    return (gain * mask).sum((0, 2)), mask.sum((0, 2))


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
    if region not in ("ee_exact", "all"):
        raise ValueError(f"region must be 'ee_exact' or 'all', got {region!r}")
    horizon = model.horizon
    px_per_unit = metric_px / 2.0  # normalized [-1, 1] spans the metric image
    gen = torch.Generator().manual_seed(seed)
    free_sum = torch.zeros(horizon - 1, dtype=torch.float64)
    one_sum = torch.zeros(horizon - 1, dtype=torch.float64)
    count = torch.zeros(horizon - 1, dtype=torch.float64)
    gain_sum = {d: torch.zeros(horizon - 1, dtype=torch.float64) for d in deltas_px}
    gain_count = {d: torch.zeros(horizon - 1, dtype=torch.float64) for d in deltas_px}
    samples = 0
    for batch in batches(demos, batch_size, "cpu"):
        xi = batch["tracks"]  # (B, H, N, 2) normalized
        mask = batch["point_is_ee"] if region == "ee_exact" else torch.ones_like(
            batch["point_is_ee"]
        )
        keep = mask.any(1)
        if not keep.any():
            continue
        batch = {key: val[keep] for key, val in batch.items()}
        xi, mask = xi[keep], mask[keep]
        samples += int(keep.sum())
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
