"""The privileged pick diagnostic: the carried object's position appended to the policy state.

A diagnostic, never a method of the success table (the issue forbids privileged inputs): it
asks whether the carrying tasks' picks fail because the policy cannot find the object in its
64 px cameras (perception) or because it cannot turn a known object position into a grasp at
this compute (action). A policy trained with `PolicyConfig.privileged_object` sees, beside
s_t, the centre of mass of the body the task carries (`env.carried_body()`) in the episode
frame and a flag that the task has one; tasks that carry nothing get zeros.

The demos do not store object poses, but they store the full physics state of every frame
(`states`, mjSTATE_INTEGRATION): the dataset replays each demo's states in an env reset with
the demo's seed (the seed chooses which object is carried) and reads the body's position. In
the closed loop the actor reads it from the env at every call.
"""

from __future__ import annotations

import numpy as np

from .actions import EpisodeFrame

PRIVILEGED_DIM = 4  # [object x, y, z in the episode frame, task carries an object]


def object_state(frame: EpisodeFrame, position_world: np.ndarray | None) -> np.ndarray:
    """(..., 4) float64: the carried object's position(s) `(..., 3)` [m, world] in the episode
    frame and the flag 1, or (4,) zeros when the task carries nothing (`None`)."""
    if position_world is None:
        return np.zeros(PRIVILEGED_DIM)
    p = frame.position_in(np.asarray(position_world, dtype=np.float64))
    return np.concatenate([p, np.ones((*p.shape[:-1], 1))], axis=-1)


def env_object_state(env, frame: EpisodeFrame) -> np.ndarray:
    """(4,): `object_state` of the body `env` carries, now (the closed loop's reading)."""
    u = env.unwrapped
    body = u.carried_body()
    return object_state(frame, None if body is None else u.data.xipos[body].copy())


class DemoReplayError(ValueError):
    """A demo's recorded states do not start where a reset with its seed starts."""


class DemoObjectReader:
    """Carried-object positions of recorded demos, one task: an env of the task (made once,
    state observations only: nothing is rendered) is reset with each demo's seed and set to
    each recorded state."""

    def __init__(self, task: str, env_kwargs: dict):
        import gymnasium as gym

        from faf_sim.registry import env_id

        self.task = task
        self.env = gym.make(env_id(task), obs_mode="state", **env_kwargs)

    def positions(self, seed: int, states: np.ndarray) -> np.ndarray | None:
        """(T, 3) world positions of the carried body's centre of mass at each of `states`
        (T, nstate), or None for a task that carries nothing."""
        u = self.env.unwrapped
        self.env.reset(seed=int(seed))
        body = u.carried_body()
        if body is None:
            return None
        if not np.allclose(u.get_state(), states[0], atol=1e-9):
            raise DemoReplayError(
                f"{self.task} seed {seed}: the demo's first state is not the reset's (collected "
                "with other physics or env settings?)"
            )
        out = np.empty((len(states), 3))
        for i, state in enumerate(states):
            u.set_state(state)
            out[i] = u.data.xipos[body]
        return out

    def close(self) -> None:
        self.env.close()
