"""Evaluation episodes: one episode of a policy on a task, the per-process runner that keeps
the envs, and `run_episodes` over many (task, seed) pairs in one or several "spawn" processes.

An episode is fully determined by (task, policy, seed): `env.reset(seed=seed)`, and the policy
draws its own randomness from the same seed, so running the seeds in any order, in any number
of processes, gives the same results.
"""

from __future__ import annotations

import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from faf_sim.robot import constants as C

VIDEO_CAMERA = C.FIXED_CAMERA  # "head_fixed": the camera of the paper's policy inputs


class Policy(Protocol):
    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray: ...


class PolicySource(Protocol):
    """What `faf-sim eval` runs: loaded once per process, it says how the env is made and
    reset, and makes the actor of each episode after the reset."""

    def env_kwargs(self) -> dict[str, Any]: ...

    def reset_options(self) -> dict[str, Any]: ...

    def episode(self, env, seed: int, obs: dict, info: dict) -> Policy: ...


class RandomPolicy:
    """Uniform samples of the action space, seeded from the episode seed."""

    def __init__(self, env, seed: int):
        self.space = env.action_space
        self.space.seed(int(seed))

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        return self.space.sample()


def _expert(env, seed: int) -> Policy:
    from faf_sim.registry import make_expert

    return make_expert(env, seed)


class ScriptedPolicy:
    """A policy made from the env and the seed alone (the expert, random actions)."""

    def __init__(self, factory: Callable[[Any, int], Policy]):
        self.factory = factory

    def env_kwargs(self) -> dict[str, Any]:
        return {}

    def reset_options(self) -> dict[str, Any]:
        return {}

    def episode(self, env, seed: int, obs: dict, info: dict) -> Policy:
        return self.factory(env, seed)


@dataclass(frozen=True)
class PolicyRequest:
    """A policy by name, with the runs a learned one is loaded from."""

    name: str
    policy_run: str | None = None  # the Action Generation module's run (learned policies)
    flow_run: str | None = None  # the Flow Generation run (faf, fm, diffusion)
    threads: int | None = None  # torch CPU threads of a learned policy (None: torch's default)
    goal_cache: str | None = None  # directory of goals kept for other runs on the same seeds
    ode_steps: int | None = None  # Euler steps per action chunk (None: the policy run's config)
    execute: int | None = None  # actions of a chunk executed per call (None: the run's config)
    noise_scale: float | None = None  # scale of the ODE's starting noise (None: the run's, 1)
    # the light props' contacts of the envs (None: the policy's own: a learned one's training
    # data's, the env default for scripted ones)
    prop_contacts: str | None = None
    # chunks drawn per call whose median gripper command is executed (None: the run's, 1)
    gripper_draws: int | None = None
    # ACT's temporal ensemble's m: the executed action is the exp(-m i)-weighted mean of every
    # stored chunk's action for the step (None: the run's, off)
    temporal_ensemble: float | None = None

    def env_overrides(self) -> dict:
        """The env kwargs this request sets over the policy's own (its training data's, or the
        env defaults for scripted policies)."""
        return {} if self.prop_contacts is None else {"prop_contacts": self.prop_contacts}


def _learned(request: PolicyRequest) -> PolicySource:
    # imported here: faf_sim stays torch-free until a learned policy is asked for
    from faf_sim.agents.policy.actor import LearnedPolicy

    if request.policy_run is None:
        raise ValueError(f"--policy {request.name} needs --policy-run")
    return LearnedPolicy(
        request.name,
        request.policy_run,
        request.flow_run,
        threads=request.threads,
        goal_cache=request.goal_cache,
        ode_steps=request.ode_steps,
        execute=request.execute,
        noise_scale=request.noise_scale,
        gripper_draws=request.gripper_draws,
        temporal_ensemble=request.temporal_ensemble,
    )


# The learned policies of the paper's Table 3 (agents/policy/actor.py): the flow-conditioned
# policy with flows from Flow as Flow, the flow-matching or the Track2Act-style diffusion run,
# or the reference flow (Oracle); and the two baselines without a flow. `static` is a control:
# the flow-conditioned policy given a flow in which nothing moves.
LEARNED_POLICIES = ("faf", "fm", "diffusion", "oracle", "static", "dp-goal", "dp-lang")

# name -> loader(request) -> PolicySource, called once per process.
POLICIES: dict[str, Callable[[PolicyRequest], PolicySource]] = {
    "expert": lambda request: ScriptedPolicy(_expert),
    "random": lambda request: ScriptedPolicy(RandomPolicy),
    **{name: _learned for name in LEARNED_POLICIES},
}


def load_policy(policy: str | PolicyRequest) -> PolicySource:
    request = policy if isinstance(policy, PolicyRequest) else PolicyRequest(policy)
    if request.name not in POLICIES:
        raise ValueError(f"unknown policy {request.name!r}; known: {', '.join(POLICIES)}")
    return POLICIES[request.name](request)


@dataclass(frozen=True)
class EpisodeResult:
    """What one episode gave.

    steps: control steps taken; sim_s: simulated time of those steps [s] (reset's settling not
    counted); wall_s: wall-clock time of the episode, reset and policy included [s];
    success_step: the step at which success was first seen (0 = already at reset), else None;
    error: the traceback if the episode raised (then it counts as a failure);
    stats: what a learned policy reports of the episode (its conditioning flow's ADE, policy and
    flow ms; agents/policy/actor.EpisodeStats), None for scripted ones;
    carried_lift_m: in tasks that carry an object (`env.carried_body()`), the most its centre
    of mass rose above where reset left it [m], else None: did a failed episode lift it at all?
    end_state: the task's success terms after the last step (`env.success_terms()`, physical
    state), e.g. how far off the other cup's axis StackCup's cup came to rest; None for an env
    without them.
    """

    task: str
    seed: int
    success: bool
    steps: int
    sim_s: float
    wall_s: float
    success_step: int | None
    error: str | None = None
    stats: dict[str, Any] | None = None
    carried_lift_m: float | None = None
    end_state: dict[str, bool | float] | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def video_name(task: str, seed: int) -> str:
    return f"{task}_seed{seed}.mp4"


def run_episode(
    env,
    task: str,
    seed: int,
    policy: str | PolicySource = "expert",
    video_path: str | Path | None = None,
) -> EpisodeResult:
    """Run `policy` on `env` (made by gym.make, so with its TimeLimit) from `reset(seed=seed)`
    until success (the env terminates on it) or truncation at max_episode_steps.

    With `video_path`, `env` must have render_mode="rgb_array"; every frame, the reset one
    included, goes to an mp4 there (an actor with `video_frame(obs, frame)` composes its own,
    e.g. the conditioning flow beside the policy's cameras).
    """
    source = load_policy(policy) if isinstance(policy, str) else policy
    start = time.perf_counter()
    obs, info = env.reset(seed=int(seed), options=source.reset_options() or None)
    actor = source.episode(env, int(seed), obs, info)
    data = env.unwrapped.data
    sim_start_s = data.time
    writer = None

    def frame() -> np.ndarray:
        picture = env.render()
        return actor.video_frame(obs, picture) if hasattr(actor, "video_frame") else picture

    if video_path is not None:
        from faf_sim.eval.video import Mp4Writer

        writer = Mp4Writer(video_path, fps=env.metadata.get("render_fps", 10))
        writer.append(frame())
    steps, success_step = 0, None
    lift = info.get("carried_lift_m")
    try:
        if info.get("success"):
            success_step = 0
        while success_step is None:
            obs, _, terminated, truncated, info = env.step(actor.act(obs))
            steps += 1
            if lift is not None:
                lift = max(lift, float(info["carried_lift_m"]))
            if writer is not None:
                writer.append(frame())
            if info.get("success"):
                success_step = steps
            if terminated or truncated:
                break
    finally:
        if writer is not None:
            writer.close()
    success_terms = getattr(env.unwrapped, "success_terms", None)
    return EpisodeResult(
        task=task,
        seed=int(seed),
        success=success_step is not None,
        steps=steps,
        sim_s=float(data.time - sim_start_s),
        wall_s=time.perf_counter() - start,
        success_step=success_step,
        stats=actor.episode_stats() if hasattr(actor, "episode_stats") else None,
        carried_lift_m=None if lift is None else float(lift),
        end_state=None if success_terms is None else success_terms(),
    )


class EpisodeRunner:
    """Runs (task, seed) episodes of one policy, keeping one env per task for reuse.

    Episodes that raise are returned as failures with their traceback, so that one broken task
    does not stop an evaluation of thirteen.
    """

    def __init__(self, policy: str | PolicyRequest, video_dir: str | Path | None = None):
        request = policy if isinstance(policy, PolicyRequest) else PolicyRequest(policy)
        self.policy = load_policy(request)
        self.env_overrides = request.env_overrides()
        self.video_dir = None if video_dir is None else Path(video_dir)
        self._envs: dict[str, Any] = {}

    def env(self, task: str):
        if task not in self._envs:
            import gymnasium as gym

            import faf_sim  # noqa: F401  (registers the tasks)
            from faf_sim.registry import env_id

            kwargs = {**self.policy.env_kwargs(), **self.env_overrides}
            if self.video_dir is not None:
                kwargs.update(render_mode="rgb_array", render_camera=VIDEO_CAMERA)
            self._envs[task] = gym.make(env_id(task), **kwargs)
        return self._envs[task]

    def __call__(self, task: str, seed: int) -> EpisodeResult:
        start = time.perf_counter()
        video = None if self.video_dir is None else self.video_dir / video_name(task, seed)
        try:
            return run_episode(self.env(task), task, seed, self.policy, video)
        except Exception:  # noqa: BLE001  (reported in the results, counted as a failure)
            env = self._envs.pop(task, None)  # its state is unknown now: rebuild it
            if env is not None:
                try:
                    env.close()
                except Exception:  # noqa: BLE001
                    pass
            return EpisodeResult(
                task=task,
                seed=int(seed),
                success=False,
                steps=0,
                sim_s=0.0,
                wall_s=time.perf_counter() - start,
                success_step=None,
                error=traceback.format_exc(),
            )

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        self._envs.clear()


# ---------------------------------------------------------------- "spawn" worker processes
_WORKER_RUNNER: EpisodeRunner | None = None


def worker_init(policy: str | PolicyRequest, video_dir: str | None) -> None:
    """Pool initializer: each worker process makes its own runner (and so its own envs)."""
    global _WORKER_RUNNER
    _WORKER_RUNNER = EpisodeRunner(policy, video_dir)


def worker_run(job: tuple[str, int]) -> EpisodeResult:
    assert _WORKER_RUNNER is not None, "worker_init was not called"
    return _WORKER_RUNNER(*job)


def run_episodes(
    policy: str | PolicyRequest,
    jobs: Sequence[tuple[str, int]],
    workers: int = 1,
    video_dir: str | Path | None = None,
    progress: bool = True,
) -> list[EpisodeResult]:
    """EpisodeResults of `jobs` ((task, seed) pairs), in their order, with a tqdm bar
    (`progress=False`: none, for logs of long studies).

    workers > 1 runs them in that many "spawn" processes, each with its own envs; the results
    are the same as with one.
    """
    from tqdm import tqdm

    results: dict[tuple[str, int], EpisodeResult] = {}
    name = policy.name if isinstance(policy, PolicyRequest) else policy
    bar = tqdm(
        total=len(jobs), desc=f"eval {name}", unit="ep", file=sys.stderr, disable=not progress
    )
    successes = 0

    def record(result: EpisodeResult) -> None:
        nonlocal successes
        results[(result.task, result.seed)] = result
        successes += result.success
        bar.set_postfix_str(f"{result.task} ok={successes}/{len(results)}")
        bar.update()

    try:
        if workers == 1:
            runner = EpisodeRunner(policy, video_dir)
            try:
                for task, seed in jobs:
                    record(runner(task, seed))
            finally:
                runner.close()
        else:
            import multiprocessing

            ctx = multiprocessing.get_context("spawn")
            vdir = None if video_dir is None else str(video_dir)
            with ctx.Pool(
                min(workers, len(jobs)), initializer=worker_init, initargs=(policy, vdir)
            ) as pool:
                for result in pool.imap_unordered(worker_run, jobs, chunksize=1):
                    record(result)
    finally:
        bar.close()
    return [results[(task, int(seed))] for task, seed in jobs]
