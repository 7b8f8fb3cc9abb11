"""Helpers shared by the task test files."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import faf_sim  # noqa: F401  (registers the tasks)
from faf_sim import registry


def run_expert(name: str, seed: int) -> tuple[dict, np.ndarray]:
    """Play the task's expert for seed `seed` until success or truncation.

    Returns the last step's info, with "expert_done_step" added (the first step at which the
    expert said it was done, or None), and the (T + 1, 11) robot qpos of every step.
    """
    env = gym.make(registry.env_id(name))
    obs, info = env.reset(seed=seed)
    expert = registry.make_expert(env, seed)
    qpos = [obs["qpos"]]
    done_step = None
    for step in range(1, env.spec.max_episode_steps + 1):
        if done_step is None and expert.done:
            done_step = step
        obs, _, terminated, truncated, info = env.step(expert.act(obs))
        qpos.append(obs["qpos"])
        if terminated or truncated:
            break
    env.close()
    return {**info, "expert_done_step": done_step, "steps": len(qpos) - 1}, np.array(qpos)
