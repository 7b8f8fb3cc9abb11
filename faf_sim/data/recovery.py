"""Recovery demos (DAgger-style, Ross et al. 2011): the expert's corrections from the states a
learned policy's own motion takes it to.

A demo shows the expert's states only; the closed-loop policy drifts off them and its picks
close centimetres from the object (results/closed_loop/noise_scale/). A recovery episode runs
the policy from `reset(seed)` with the goal option, as `faf-sim eval` does, up to a branch
step; there the task's expert, planned afresh from the state the policy left (every expert
plans its segments from the current poses of the hand and the props), finishes the episode,
recorded as a demo from the branch frame on. Its `cond/` group keeps what the policy was given
and where its episode frame lies: the episode's reference flow (`flow`, H x N x 2 px, the
tracks of the seed's expert run), its EE labels, G and the robot's qpos at reset, so that the
policy trains on each recovery sample with the conditioning of the episode it came from
(agents/policy/dataset.py reads them in place of the demo's own flow and frame 0).

Where the hand is low beside the carried object at the branch (it may stand between the
fingers, or the fingers beside it), the expert first raises it clear (`ClearThenExpert`), as
a teleoperator taking over would, before its straight approach could sweep the object over.

The branch step: the policy's first close command (the moment the picks fail) or, on odd
seeds, a step drawn uniformly before it (the approach); the step `max_prefix` where the policy
never closes. The policy's prefix is played twice on odd seeds (first to find its close, then
to the drawn step): an episode is determined by its seed, so both plays are the same.
"""

from __future__ import annotations

import traceback
from dataclasses import dataclass

import numpy as np

from faf_sim.tracking.episode import Episode, RecordConfig, record_expert_episode

CLOSE_COMMAND = 0.5  # a gripper command above this closes the hand (0 open, 1 closed)
GRIPPER = 7  # index of the gripper in an ee_pose action
CLEAR_RADIUS_M = 0.12  # a hand this near the carried object's centre horizontally...
CLEAR_HEIGHT_M = 0.10  # ...and below this height above it rises to that height first
CLEAR_SPEED_M_S = 0.08  # how fast it rises [m/s]: slow, as a teleoperator lifting clear


class ClearThenExpert:
    """The task's expert, after a vertical rise of the hand (gripper held) to CLEAR_HEIGHT_M
    above the carried object's centre when the hand starts within CLEAR_RADIUS_M of it and
    below that height; the expert is made, from the state the rise leaves, once it is done."""

    def __init__(self, env, seed: int):
        from faf_sim.control.motion import Segment
        from faf_sim.envs.expert import SegmentExpert

        self.env, self.seed = env, seed
        self.expert = None
        self.rise = None
        body = env.carried_body()
        if body is not None:
            pose = env.ee_pose()
            centre = env.data.xipos[body]
            clear_z = float(centre[2]) + CLEAR_HEIGHT_M
            if np.hypot(*(pose[:2] - centre[:2])) < CLEAR_RADIUS_M and pose[2] < clear_z:
                target = pose.copy()
                target[2] = clear_z
                duration = max(0.5, (clear_z - float(pose[2])) / CLEAR_SPEED_M_S)
                self.rise = SegmentExpert(env, [Segment(target, duration, name="clear")])

    @property
    def done(self) -> bool:
        return self.expert is not None and self.expert.done

    def act(self, obs=None) -> np.ndarray:
        from faf_sim.registry import make_expert

        if self.expert is None:
            if self.rise is not None and not self.rise.done:
                return self.rise.act(obs)
            self.expert = make_expert(self.env, self.seed)
        return self.expert.act(obs)


@dataclass(frozen=True)
class RecoveryConfig:
    """How recovery episodes branch and record.

    record: what the expert's part records (the policy's demos' RecordConfig).
    max_prefix: the latest branch step, where the policy has not closed the hand by then.
    """

    record: RecordConfig = RecordConfig()
    max_prefix: int = 150

    def __post_init__(self):
        if self.max_prefix < 1:
            raise ValueError(f"max_prefix must be >= 1, got {self.max_prefix}")


def branch_step(seed: int, close_step: int) -> int:
    """The step at which seed's episode hands over to the expert, given the policy's first
    close command at `close_step`: that step on even seeds, one drawn in [0, close_step) on
    odd ones."""
    if seed % 2 == 0 or close_step < 1:
        return close_step
    return int(np.random.default_rng([int(seed), 0xB2A]).integers(0, close_step))


def _play_policy(env, source, seed: int, stop_at: int | None, max_prefix: int):
    """Reset `env` with `seed` and let the policy act until its first close command (`stop_at`
    None) or for `stop_at` steps, at most `max_prefix`; the env is left at that state.
    Returns (steps played, the reset's obs, the reset's info, success seen on the way)."""
    obs, info = env.reset(seed=int(seed), options=source.reset_options() or None)
    reset_obs, reset_info = obs, info
    actor = source.episode(env, int(seed), obs, info)
    limit = max_prefix if stop_at is None else min(stop_at, max_prefix)
    for step in range(limit):
        action = actor.act(obs)
        if stop_at is None and float(action[GRIPPER]) > CLOSE_COMMAND:
            return step, reset_obs, reset_info, False
        obs, _, _, _, info = env.step(action)
        if info.get("success"):
            return step + 1, reset_obs, reset_info, True
    return limit, reset_obs, reset_info, False


def record_recovery(env, task: str, seed: int, source, config: RecoveryConfig) -> Episode:
    """One recovery episode of `source` (a PolicySource, faf_sim.eval.rollout) on `env` (made
    with the source's env_kwargs). A failed Episode, saying why, where the policy succeeds
    before the branch or the expert does not finish from it."""
    from faf_sim.registry import tasks

    close, reset_obs, reset_info, success = _play_policy(env, source, seed, None, config.max_prefix)
    branch = branch_step(seed, close)
    if not success and branch != close:  # the env stands at the close: play again to the branch
        played, reset_obs, reset_info, success = _play_policy(
            env, source, seed, branch, config.max_prefix
        )
        assert success or played == branch
    if success:
        return Episode(seed, False, -1, 0, "", {}, "the policy succeeded before the branch")
    max_steps = tasks()[task].max_episode_steps
    episode = record_expert_episode(
        env.unwrapped, seed, config.record, max_steps=max_steps, reset=False,
        expert=ClearThenExpert,
    )  # fmt: skip
    if not episode.success:
        return episode
    episode.arrays.update(
        {
            "cond/flow": np.asarray(reset_info["goal_flow"], dtype=np.float32),
            "cond/point_is_ee": np.asarray(reset_info["goal_point_is_ee"], dtype=bool),
            "cond/goal_rgb": np.asarray(reset_info["goal_rgb"], dtype=np.uint8),
            "cond/episode_qpos": np.asarray(reset_obs["qpos"], dtype=np.float64),
            "cond/branch_step": np.array(branch, dtype=np.int64),
        }
    )
    return episode


# ---------------------------------------------------------------- many episodes, resumable
_WORKER: dict = {}  # per process: the policy source and one env per task


def _set_worker(source, config: RecoveryConfig) -> None:
    _WORKER.clear()
    _WORKER.update(source=source, config=config, envs={})


def _worker_init(request, config: RecoveryConfig) -> None:
    """Pool initializer: each worker process loads the policy itself."""
    from faf_sim.eval.rollout import load_policy

    _set_worker(load_policy(request), config)


def _worker_env(task: str):
    envs = _WORKER["envs"]
    if task not in envs:
        import gymnasium as gym

        import faf_sim  # noqa: F401  (registers the tasks)
        from faf_sim.registry import env_id

        envs[task] = gym.make(env_id(task), **_WORKER["source"].env_kwargs())
    return envs[task]


def _worker_run(job: tuple[str, int]) -> Episode:
    task, seed = job
    try:
        return record_recovery(_worker_env(task), task, seed, _WORKER["source"], _WORKER["config"])
    except Exception:  # noqa: BLE001  (one broken episode must not stop the others)
        _WORKER["envs"].pop(task, None)
        return Episode(seed, False, -1, 0, "", {}, "error: " + traceback.format_exc(limit=4))


def recovery_env_args(task: str, collect, request, config: RecoveryConfig) -> dict:
    """The recovery file's `env_args`: a demo file's (faf_sim.data.config.make_env_args, of
    `collect`, recovery_collect_config) for the data the policy was trained on, with the policy
    and branch rule that made it (a resume with another policy run is refused by DemoFile)."""
    from faf_sim.data.config import make_env_args
    from faf_sim.registry import env_id

    args = make_env_args(task, env_id(task), collect)
    args["recovery"] = {
        "policy": request.name,
        "policy_run": str(request.policy_run),
        "flow_run": None if request.flow_run is None else str(request.flow_run),
        "max_prefix": config.max_prefix,
    }
    return args


def recovery_collect_config(source_kwargs: dict, config: RecoveryConfig):
    """The CollectConfig of a recovery file: the policy's data's gaze, IK feedback and
    contacts."""
    from faf_sim.data.config import CollectConfig

    return CollectConfig(
        record=config.record,
        gaze=source_kwargs["gaze"],
        ik_feedback=source_kwargs["ik_feedback"],
        prop_contacts=source_kwargs["prop_contacts"],
    )


def collect_recovery(
    request,
    task_names: list[str],
    seeds: list[int],
    out_dir,
    workers: int = 1,
    config: RecoveryConfig | None = None,
    progress: bool = True,
    commit_every: int = 10,
) -> dict[str, dict]:
    """Recovery episodes of the policy `request` (a faf_sim.eval.rollout.PolicyRequest) on
    `seeds` of each task, into `out_dir/<Task>.hdf5` (DemoFile: atomic commits, seeds already
    tried skipped on a re-run). Returns per task the demos kept and the failures by reason."""
    from pathlib import Path

    from tqdm import tqdm

    from faf_sim.data.writer import DemoFile
    from faf_sim.eval.rollout import load_policy

    source = load_policy(request)
    kwargs = source.env_kwargs()
    if config is None:
        config = RecoveryConfig(record=RecordConfig(image_size=int(kwargs["image_size"])))
    if config.record.image_size != kwargs["image_size"]:
        raise ValueError(
            f"recovery demos of {config.record.image_size} px for a policy whose demos are "
            f"{kwargs['image_size']} px"
        )
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    collect = recovery_collect_config(kwargs, config)
    files = {
        task: DemoFile(
            out / f"{task}.hdf5",
            recovery_env_args(task, collect, request, config),
            collect,
            seed_start=min(seeds),
        )
        for task in task_names
    }
    jobs = [(t, s) for t in task_names for s in sorted(seeds) if s not in files[t].tried]
    summary = {t: {"demos": files[t].total, "failures": {}} for t in task_names}
    pending: dict[str, list] = {t: [] for t in task_names}
    bar = tqdm(total=len(jobs), desc="recovery", unit="ep", disable=not progress)

    def handle(task: str, episode: Episode) -> None:
        if episode.success:
            pending[task].append(episode)
            summary[task]["demos"] += 1
        else:
            why = episode.failure.splitlines()[0] if episode.failure else "failed"
            files[task].record_failure(episode.seed, episode.failure)
            summary[task]["failures"][why] = summary[task]["failures"].get(why, 0) + 1
        if len(pending[task]) >= commit_every:
            files[task].commit(pending[task])
            pending[task] = []
        bar.set_postfix_str(f"{task}: {summary[task]['demos']} kept")
        bar.update()

    try:
        if workers <= 1:
            _set_worker(source, config)
            for job in jobs:
                handle(job[0], _worker_run(job))
        else:
            import multiprocessing

            ctx = multiprocessing.get_context("spawn")
            with ctx.Pool(workers, initializer=_worker_init, initargs=(request, config)) as pool:
                for job, episode in zip(jobs, pool.imap(_worker_run, jobs, chunksize=1)):
                    handle(job[0], episode)  # imap keeps the jobs' order: seeds ascend
    finally:
        for task, episodes in pending.items():
            files[task].commit(episodes)
            files[task].finish()
        bar.close()
    return summary
