"""`faf-sim collect`: scripted-expert demos of many tasks, in parallel, resumable.

Workers (multiprocessing, spawn) each collect whole episodes and return their arrays; the
parent alone writes the files, in seed order, through `DemoFile` (atomic commits). Shard i of
n tries seeds `seed_start + i + k n` (k = 0, 1, ...) and keeps `episodes // n` demos (one more
for the first `episodes % n` shards) in `<Name>.shard<i>of<n>.hdf5`; `merge_shards` joins them.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing as mp
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from faf_sim.data.config import CollectConfig, env_kwargs, make_env_args
from faf_sim.data.writer import DemoFile, writer_lock
from faf_sim.tracking.episode import Episode, record_expert_episode

_ENVS: dict = {}  # per-process cache: task name -> env


def task_env(task: str, config: CollectConfig):
    """The (unwrapped) env that collects `task` in this process, built once."""
    key = (task, config.record.image_size)
    if key not in _ENVS:
        import gymnasium as gym

        from faf_sim.registry import env_id

        _ENVS[key] = gym.make(env_id(task), **env_kwargs(config)).unwrapped
    return _ENVS[key]


def collect_episode(task: str, seed: int, config: CollectConfig) -> Episode:
    """One expert episode of `task` from `seed`; errors become failed episodes."""
    from faf_sim.registry import tasks

    try:
        env = task_env(task, config)
        max_steps = tasks()[task].max_episode_steps
        return record_expert_episode(env, seed, config.record, max_steps=max_steps)
    except Exception:  # a task bug must not stop the others; the failure says why
        return Episode(seed, False, -1, 0, "", {}, "error: " + traceback.format_exc(limit=4))


def shard_file(out_dir: Path, task: str, shard: tuple[int, int]) -> Path:
    i, n = shard
    return out_dir / (f"{task}.hdf5" if n == 1 else f"{task}.shard{i}of{n}.hdf5")


def shard_episodes(episodes: int, shard: tuple[int, int]) -> int:
    i, n = shard
    return episodes // n + (1 if i < episodes % n else 0)


class _InlineExecutor(cf.Executor):
    """Runs each job at submit time (workers=1): no processes, same code path."""

    def submit(self, fn, /, *args, **kwargs):
        future = cf.Future()
        future.set_result(fn(*args, **kwargs))
        return future


@dataclass
class _TaskJob:
    name: str
    file: DemoFile
    needed: int
    seeds: list  # iterator state: next index into the shard's seed sequence
    max_attempts: int
    pending: dict = field(default_factory=dict)  # seed -> Future, in submission order
    errors: int = 0

    def wants_more(self) -> bool:
        return (
            self.file.total + len(self.pending) < self.needed
            and self.file.attempts + len(self.pending) < self.max_attempts
        )

    @property
    def finished(self) -> bool:
        return self.file.total >= self.needed or (
            self.file.attempts >= self.max_attempts and not self.pending
        )


def collect(
    task_names: list[str],
    episodes: int,
    out_dir: str | Path,
    seed_start: int = 0,
    workers: int = 1,
    shard: tuple[int, int] = (0, 1),
    config: CollectConfig | None = None,
    progress: bool = True,
) -> dict[str, dict]:
    """Collect until each task's file holds its share of `episodes` demos; returns counts.
    DemoFileBusy before any episode if another process is writing one of the files."""
    i, n = shard
    if not (n >= 1 and 0 <= i < n):
        raise ValueError(f"shard {i}/{n}: expected 0 <= i < n")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with contextlib.ExitStack() as locks:
        for task in task_names:
            locks.enter_context(writer_lock(shard_file(out, task, shard)))
        return _collect(task_names, episodes, out, seed_start, workers, shard, config, progress)


def _collect(task_names, episodes, out, seed_start, workers, shard, config, progress):
    """collect(), its files locked."""
    config = config or CollectConfig()
    from tqdm import tqdm

    from faf_sim.registry import env_id

    needed = shard_episodes(episodes, shard)
    jobs = []
    for task in task_names:
        file = DemoFile(
            shard_file(out, task, shard),
            make_env_args(task, env_id(task), config),
            config,
            seed_start,
            shard,
        )
        max_attempts = max(int(config.max_attempts_factor * needed), needed + 5)
        jobs.append(_TaskJob(task, file, needed, [0], max_attempts))
    bar = tqdm(
        total=needed * len(jobs),
        initial=sum(min(j.file.total, needed) for j in jobs),
        disable=not progress,
        unit="demo",
        dynamic_ncols=True,
    )
    executor = (
        _InlineExecutor()
        if workers <= 1
        else cf.ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"))
    )
    window = 1 if workers <= 1 else 2 * workers
    try:
        active = [j for j in jobs if not j.finished]
        for job in jobs:
            if job.finished:
                job.file.finish()
        while active:
            for job in active:  # fill the window, earlier tasks first
                while sum(len(j.pending) for j in active) < window and job.wants_more():
                    seed = _next_seed(job, seed_start, shard)
                    job.pending[seed] = executor.submit(collect_episode, job.name, seed, config)
            futures = [f for j in active for f in j.pending.values()]
            if futures:
                cf.wait(futures, return_when=cf.FIRST_COMPLETED)
            for job in active:
                _drain(job, bar)
            for job in [j for j in active if j.finished]:
                for future in job.pending.values():
                    future.cancel()
                job.pending.clear()
                job.file.finish()
                active.remove(job)
    finally:
        executor.shutdown(wait=False, cancel_futures=True)
        bar.close()
    return {
        j.name: {
            "path": str(j.file.path),
            "demos": j.file.total,
            "needed": j.needed,
            "attempts": j.file.attempts,
            "failures": len(j.file.failed_seeds),
            "errors": j.errors,
        }
        for j in jobs
    }


def _next_seed(job: _TaskJob, seed_start: int, shard: tuple[int, int]) -> int:
    i, n = shard
    tried = job.file.tried
    while True:
        seed = seed_start + i + job.seeds[0] * n
        job.seeds[0] += 1
        if seed not in tried and seed not in job.pending:
            return seed


def _drain(job: _TaskJob, bar) -> None:
    """Handle the finished episodes at the head of `job.pending`, in seed order."""
    kept = []
    while job.pending:
        seed, future = next(iter(job.pending.items()))
        if not future.done():
            break
        del job.pending[seed]
        episode = future.result()
        if episode.success and job.file.total + len(kept) < job.needed:
            kept.append(episode)
        elif not episode.success:
            if episode.failure.startswith("error"):
                job.errors += 1
                bar.write(f"{job.name} seed {seed}: {episode.failure.strip()}")
            job.file.record_failure(seed, episode.failure)
    if kept:
        job.file.commit(kept)
        bar.update(len(kept))
    bar.set_postfix_str(
        f"{job.name}: {job.file.total}/{job.needed}, {job.file.attempts} tried, "
        f"{len(job.file.failed_seeds)} failed"
    )
