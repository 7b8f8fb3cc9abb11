"""One training loop for every model, flow generation and policies (the model supplies
`loss(batch)`, the caller the dataset, its training-data record and any augmentation).

AdamW, linear warmup then cosine decay to 0, EMA of the weights, gradient clipping, float32
or bfloat16 mixed precision (TrainConfig.precision), a tqdm progress bar, `loss.csv`,
periodic atomic checkpoints with the resolved config, and exact resume (data order, RNG and
optimizer state restored; with `num_workers = 0` an interrupted run ends with the same
weights as an uninterrupted one). Under `torchrun` (WORLD_SIZE > 1) the process group is
initialised, the model wrapped in DistributedDataParallel and the data split by a
DistributedSampler; `batch_size` is the global batch.
"""

from __future__ import annotations

import copy
import csv
import dataclasses
import json
import math
import os
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import torch
import torch.distributed as dist
from torch.nn.parallel import DistributedDataParallel
from torch.utils.data import DataLoader, DistributedSampler
from tqdm import tqdm

from .checkpoint import (
    CHECKPOINT_NAME,
    CONFIG_NAME,
    LOSS_LOG_NAME,
    load_checkpoint,
    save_checkpoint,
    save_snapshot,
)
from .data_record import TRAIN_DATA_NAME, check_same_data, write_record
from .device import cpu_has_avx512_bf16, peak_memory
from .dit import DiT
from .divergence import DEFAULT_FACTOR, DivergenceGuard, TrainingDiverged
from .train_config import BF16_PRECISIONS, build_dataclass

# precision: the arithmetic of the row's steps (a resume may change it); logs from before it
# have no such column
LOG_FIELDS = ("step", "loss", "lr", "samples_per_s", "elapsed_s", "precision")


def lr_factor(step: int, warmup: int, total: int) -> float:
    """Linear warmup over `warmup` steps, then cosine decay to 0 at `total`."""
    if step < warmup:
        return (step + 1) / warmup
    progress = (step - warmup) / max(1, total - warmup)
    return 0.5 * (1.0 + math.cos(math.pi * min(1.0, progress)))


class EMA:
    """Exponential moving average of a model's parameters and buffers."""

    def __init__(self, model: torch.nn.Module, decay: float):
        self.decay = decay
        self.model = copy.deepcopy(model).eval().requires_grad_(False)

    @torch.no_grad()
    def update(self, model: torch.nn.Module, step: int) -> None:
        decay = min(self.decay, (1 + step) / (10 + step))  # short runs: ramp up the decay
        for ema_p, p in zip(self.model.state_dict().values(), model.state_dict().values()):
            if ema_p.dtype.is_floating_point:
                ema_p.lerp_(p.detach(), 1.0 - decay)
            else:
                ema_p.copy_(p)


def in_precision(model: torch.nn.Module, precision: str) -> torch.nn.Module:
    """`model` set up for training in `precision` (TrainConfig.precision): under bf16 and
    bf16-encoders its 4D weights channels-last, the layout oneDNN's bfloat16 convolutions take;
    under bf16-encoders its DiT trunks in float32; for fp32 as it is."""
    if precision not in BF16_PRECISIONS:
        return model
    for module in model.modules():
        if isinstance(module, DiT):
            module.float32_under_autocast = precision == "bf16-encoders"
    return model.to(memory_format=torch.channels_last)


def warn_if_emulated_bf16(precision: str, device) -> None:
    """A UserWarning for bfloat16 training on a CPU that has no bfloat16 arithmetic: PyTorch
    emulates it there: on an AVX2-only AMD EPYC a cpu-preset policy step took 11.6 (bf16) and
    9.9 (bf16-encoders) times float32's 3.4 s at one thread (`faf-sim bench-train`), which
    turns an hour's run into a day's (results/precision/)."""
    if precision in BF16_PRECISIONS and torch.device(device).type == "cpu":
        if cpu_has_avx512_bf16() is False:
            warnings.warn(
                f"--precision {precision} on a CPU without bfloat16 arithmetic (no avx512_bf16 "
                "or amx_bf16 in /proc/cpuinfo): it is emulated, many times slower than fp32 "
                "(`faf-sim bench-train` measures both); --precision fp32 trains in float32",
                UserWarning,
                stacklevel=3,
            )


def forward_precision(device_type: str, precision: str):
    """The context a forward pass in `precision` runs in: bfloat16 autocast for bf16 and
    bf16-encoders (the weights stay float32, so no loss scaling), a no-op for fp32."""
    return torch.autocast(device_type, dtype=torch.bfloat16, enabled=precision in BF16_PRECISIONS)


def _distributed() -> tuple[int, int, int]:
    """(rank, world_size, local_rank); initialises the process group when WORLD_SIZE > 1."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    local_rank = int(os.environ.get("LOCAL_RANK", "0"))
    if world > 1 and not dist.is_initialized():
        if torch.cuda.is_available():
            torch.cuda.set_device(local_rank)  # NCCL collectives run on this rank's GPU
        dist.init_process_group("nccl" if torch.cuda.is_available() else "gloo")
    rank = dist.get_rank() if world > 1 else 0
    return rank, world, local_rank


def same_run(saved, cfg) -> bool:
    """Whether a checkpoint of config `saved` may go on training as `cfg`: the same config
    but perhaps for `train.precision`. The arithmetic may change on resume, so that a run
    whose bfloat16 training diverged goes on in float32 from its last good checkpoint
    (results/closed_loop/long_bf16/); what it trains stays the same run."""
    train = dataclasses.replace(saved.train, precision=cfg.train.precision)
    return dataclasses.replace(saved, train=train) == cfg


def _any_rank(flag: bool, world: int, device) -> bool:
    """Whether `flag` holds on any rank (every rank gets the same answer)."""
    if world == 1:
        return flag
    t = torch.tensor([float(flag)], device=device)
    dist.all_reduce(t, op=dist.ReduceOp.MAX)
    return bool(t.item())


def _read_log(path: Path, upto_step: int) -> list[dict]:
    if not path.exists():
        return []
    with path.open() as f:
        return [row for row in csv.DictReader(f) if int(row["step"]) <= upto_step]


def train(
    cfg,
    dataset: torch.utils.data.Dataset,
    build_model: Callable[[], torch.nn.Module],
    out_dir: str | Path,
    record: dict,
    collate: Callable[[list], dict] | None = None,
    augment: Callable[[dict, int, int], dict] | None = None,
    device: str | None = None,
    stop_after: int | None = None,
    progress: bool = True,
    snapshot_steps=(),
    divergence_factor: float = DEFAULT_FACTOR,
) -> dict:
    """Train (or resume) the run in `out_dir`; returns `{"step", "steps", "loss", "steps_run"}`
    at the end (`steps`: the run's schedule, more than `step` after a `stop_after`;
    `steps_run`: the steps this call trained; `loss` NaN when it trained none).

    cfg: the run's config, a frozen dataclass with `train` (a TrainConfig), `to_dict()` and
        `to_json(path)`; a resume with another config is refused, but for `train.precision`
        (`same_run`): the loss log's precision column says which arithmetic trained each row.
    dataset: the training samples (dicts of tensors); `collate` stacks them into a batch.
    build_model: makes the model (called once the seed is set, so the init is seeded).
    record: the training-data record (agents/common/data_record.py); a resume with other data
        is refused.
    augment: `augment(batch, step, rank) -> batch`, applied on the device to every batch.
    `stop_after` ends the loop early at that step (after checkpointing), e.g. to test resume.
    `snapshot_steps`: steps (1..steps−1) at which the run is also kept as it is then, in
    `out_dir/snapshots/` (`checkpoint.save_snapshot`); they change neither the training nor
    the run's own loss log and checkpoints.
    `divergence_factor`: TrainingDiverged is raised, before the step's checkpoint is saved,
    once the logged loss smoothed over 200 steps is this many times its lowest (a resume
    judges the run's whole log; agents/common/divergence.py); 0 never stops.
    """
    rank, world, local_rank = _distributed()
    if device is None:
        device = f"cuda:{local_rank}" if torch.cuda.is_available() else "cpu"
    out = Path(out_dir)
    tc = cfg.train
    if tc.batch_size % world:
        raise ValueError(f"batch_size {tc.batch_size} is not divisible by world size {world}")
    if rank == 0:
        warn_if_emulated_bf16(tc.precision, device)
    snapshots = {int(s) for s in snapshot_steps}
    outside = sorted(s for s in snapshots if not 0 < s < tc.steps)
    if outside:
        raise ValueError(
            f"snapshot steps {outside} are not in 1..{tc.steps - 1} (the last step is the run)"
        )

    resumed = load_checkpoint(out)
    if resumed is not None:
        saved = build_dataclass(type(cfg), resumed["config"])
        if not same_run(saved, cfg):
            raise ValueError(f"{out} holds a run with another config; use a new --out directory")
    if rank == 0:
        out.mkdir(parents=True, exist_ok=True)
        cfg.to_json(out / CONFIG_NAME)

    check_same_data(out, record)
    per_rank = tc.batch_size // world
    sampler = DistributedSampler(dataset, num_replicas=world, rank=rank, seed=tc.seed)
    loader = DataLoader(
        dataset,
        batch_size=per_rank,
        sampler=sampler,
        collate_fn=collate,
        num_workers=tc.num_workers,
        drop_last=len(sampler) >= per_rank,
    )
    steps_per_epoch = len(loader)

    torch.manual_seed(tc.seed + rank)
    model = in_precision(build_model().to(device), tc.precision)
    ema = EMA(model, tc.ema_decay)
    fused = torch.device(device).type in ("cpu", "cuda")  # one kernel for all tensors: ~7x faster
    opt = torch.optim.AdamW(model.parameters(), lr=tc.lr, weight_decay=tc.weight_decay, fused=fused)
    sched = torch.optim.lr_scheduler.LambdaLR(
        opt, lambda s: lr_factor(s, tc.warmup_steps, tc.steps)
    )
    step = 0
    resumed_rng = None
    if resumed is not None:
        model.load_state_dict(resumed["model"])
        ema.model.load_state_dict(resumed["ema"])
        opt.load_state_dict(resumed["optimizer"])
        sched.load_state_dict(resumed["scheduler"])
        step = int(resumed["step"])
        resumed_rng = resumed["rng"][rank] if world > 1 else resumed["rng"]
        torch.set_rng_state(resumed_rng)
    if rank == 0:
        write_record(out, record, step)
    net = model
    if world > 1:
        net = DistributedDataParallel(model, device_ids=[local_rank] if device != "cpu" else None)

    log_path = out / LOSS_LOG_NAME
    log_rows = _read_log(log_path, step)
    guard = DivergenceGuard(divergence_factor)
    diverged = None
    for row in log_rows:  # a resume judges the run's whole log, not only its own steps
        diverged = guard.update(int(row["step"]), float(row["loss"])) or diverged
    end = tc.steps if stop_after is None else min(tc.steps, stop_after)
    if diverged is not None and step < end:
        raise TrainingDiverged(
            f"{out}: its loss log says {diverged}; its checkpoint holds step {step}. "
            "--divergence-factor 0 trains on regardless"
        )
    if rank == 0:
        with log_path.open("w", newline="") as f:
            writer = csv.DictWriter(f, LOG_FIELDS)
            writer.writeheader()
            writer.writerows(log_rows)

    checkpointed = {"step": step}  # the step RUN/checkpoint.pt holds (0: none yet)

    def checkpoint(main: bool, snapshot: bool = False, snapshot_row: dict | None = None):
        """Save the run's checkpoint (`main`) and/or a snapshot of it at this step. A snapshot
        between two loss-log rows gets `snapshot_row` (the steps since the last row) appended
        to its copy of the log only, so the run's own log is the same with or without it."""
        rng = torch.get_rng_state()
        if world > 1:
            gathered = [None] * world
            dist.all_gather_object(gathered, rng)
            rng = gathered
        if rank == 0:
            state = {
                "model": model.state_dict(),
                "ema": ema.model.state_dict(),
                "optimizer": opt.state_dict(),
                "scheduler": sched.state_dict(),
                "step": step,
                "rng": rng,
                "config": cfg.to_dict(),
            }
            if main:
                save_checkpoint(out, state)
            if snapshot:
                snap = save_snapshot(out, state, (CONFIG_NAME, LOSS_LOG_NAME, TRAIN_DATA_NAME))
                if snapshot_row is not None:
                    with (snap / LOSS_LOG_NAME).open("a", newline="") as f:
                        csv.DictWriter(f, LOG_FIELDS).writerow(snapshot_row)
        if main:
            checkpointed["step"] = step

    first_step = step
    bar = tqdm(total=tc.steps, initial=step, disable=not progress or rank != 0, desc="train")
    window, t_window, t0 = [], time.perf_counter(), time.perf_counter()
    last_loss = float("nan")
    model.train()
    while step < end:
        epoch, skip = divmod(step, steps_per_epoch)
        sampler.set_epoch(epoch)
        batches = iter(loader)
        if skip and resumed_rng is not None:
            # Making an epoch's iterator draws from the global RNG (the DataLoader's base
            # seed). The uninterrupted run drew it at the epoch's start, before the state the
            # checkpoint saved; a resume mid-epoch draws it again, so put that state back.
            torch.set_rng_state(resumed_rng)
        resumed_rng = None
        for i, batch in enumerate(batches):
            if i < skip:
                continue  # resume mid-epoch where the checkpoint left off
            batch = {key: val.to(device, non_blocking=True) for key, val in batch.items()}
            if augment is not None:
                batch = augment(batch, step, rank)
            with forward_precision(torch.device(device).type, tc.precision):
                loss = net(batch)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            if tc.grad_clip > 0:
                torch.nn.utils.clip_grad_norm_(model.parameters(), tc.grad_clip)
            opt.step()
            sched.step()
            ema.update(model, step)
            step += 1
            last_loss = loss.item()
            window.append(last_loss)
            bar.update(1)
            bar.set_postfix(loss=f"{last_loss:.4f}")
            log_now = step % tc.log_every == 0 or step == end
            snap_now = step in snapshots
            if log_now or snap_now:
                now = time.perf_counter()
                row = {
                    "step": step,
                    "loss": sum(window) / len(window),
                    "lr": sched.get_last_lr()[0],
                    "samples_per_s": len(window) * tc.batch_size / max(now - t_window, 1e-9),
                    "elapsed_s": now - t0,
                    "precision": tc.precision,
                }
            if log_now:
                if rank == 0:
                    with log_path.open("a", newline="") as f:
                        csv.DictWriter(f, LOG_FIELDS).writerow(row)
                window, t_window = [], now
                diverged = guard.update(step, row["loss"]) or diverged
                if _any_rank(diverged is not None, world, device):
                    bar.close()
                    raise TrainingDiverged(
                        f"{out}: {diverged or 'the training loss diverged on another rank'}. "
                        f"Stopped before saving step {step}: "
                        + (
                            f"{out / CHECKPOINT_NAME} holds step {checkpointed['step']}"
                            if checkpointed["step"]
                            else "no checkpoint had been saved"
                        )
                        + (f", {out / 'snapshots'} the earlier snapshots" if snapshots else "")
                        + "; resume it with --precision fp32 after a bf16 run, or "
                        "--divergence-factor 0 trains on regardless"
                    )
            ckpt_now = step % tc.ckpt_every == 0 or step == end
            if ckpt_now or snap_now:
                checkpoint(
                    main=ckpt_now,
                    snapshot=snap_now,
                    # `row` exists only on log and snapshot steps
                    snapshot_row=row if snap_now and not log_now else None,
                )
            if step >= end:
                break
    bar.close()
    summary = {"step": step, "steps": tc.steps, "loss": last_loss, "steps_run": step - first_step}
    summary.update(peak_memory(device))
    if rank == 0 and summary["steps_run"]:  # a call that trained nothing keeps the record
        (out / "train_summary.json").write_text(json.dumps(summary) + "\n")
    return summary
