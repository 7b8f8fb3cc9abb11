"""Task registry: every task file in `tasks/` registers itself with `@register_task`.

Tasks are discovered, not listed: `register_all()` imports each module of `faf_sim.tasks`, whose
decorated env classes record themselves here and as Gymnasium envs `faf_sim/<Name>-v0`.
Adding a task means adding one file to `tasks/`.
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

NAMESPACE = "faf_sim"
VERSION = 0


@dataclass(frozen=True)
class TaskInfo:
    """What the registry knows of one task."""

    name: str  # e.g. "PushChair"
    env_id: str  # e.g. "faf_sim/PushChair-v0"
    entry_point: str  # "module:Class"
    max_episode_steps: int  # control steps [0.1 s each]
    benchmark: bool  # one of the paper's 13 tasks (False for e.g. ReachTarget)


_TASKS: dict[str, TaskInfo] = {}


def env_id(name: str) -> str:
    return f"{NAMESPACE}/{name}-v{VERSION}"


def register_task(name: str, max_episode_steps: int, benchmark: bool = True):
    """Class decorator: register an env class as `faf_sim/<name>-v0`."""

    def decorator(cls):
        info = TaskInfo(
            name=name,
            env_id=env_id(name),
            entry_point=f"{cls.__module__}:{cls.__qualname__}",
            max_episode_steps=max_episode_steps,
            benchmark=benchmark,
        )
        _TASKS[name] = info
        if info.env_id not in gym.registry:
            gym.register(
                id=info.env_id,
                entry_point=info.entry_point,
                max_episode_steps=max_episode_steps,
            )
        cls.task_name = name
        return cls

    return decorator


def register_all() -> None:
    """Import every module of `faf_sim.tasks` so that their tasks register."""
    package = importlib.import_module("faf_sim.tasks")
    for module in pkgutil.iter_modules(package.__path__):
        if not module.name.startswith("_"):
            importlib.import_module(f"faf_sim.tasks.{module.name}")


def tasks(benchmark_only: bool = False) -> dict[str, TaskInfo]:
    """All registered tasks by name, sorted; `benchmark_only` keeps the paper's 13."""
    return {
        name: info for name, info in sorted(_TASKS.items()) if info.benchmark or not benchmark_only
    }


def make_expert(env, seed: int | None = None):
    """The scripted expert of `env`'s task for its current episode (call after `reset`).

    Its per-episode variation (speed, approach, timing) is drawn from `seed`; pass the seed
    given to `reset` so that the same seed gives the same demonstration.
    """
    rng = np.random.default_rng(None if seed is None else [int(seed), 0xE8])
    return env.unwrapped.make_expert(rng)


def resolve_task_names(spec: str) -> list[str]:
    """Parse a CLI task list: "all" (the benchmark tasks) or "Name,Name,...".

    Accepts bare names ("PushChair") and env ids ("faf_sim/PushChair-v0").
    """
    known = tasks()
    if spec.strip() == "all":
        return list(tasks(benchmark_only=True))
    names = []
    for raw in spec.split(","):
        item = raw.strip()
        if item.startswith(f"{NAMESPACE}/"):
            item = item[len(NAMESPACE) + 1 :].rsplit("-v", 1)[0]
        if item not in known:
            raise ValueError(f"unknown task {raw.strip()!r}; known tasks: {', '.join(known)}")
        names.append(item)
    return names
