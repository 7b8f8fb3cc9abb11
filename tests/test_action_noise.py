"""DART demos (RecordConfig.action_noise_m): the expert executes its plan plus a drifting noise
on the position, and the demo records the plan."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from faf_sim.data.collect import task_env
from faf_sim.data.config import CollectConfig
from faf_sim.tracking.episode import ActionNoise, RecordConfig, record_expert_episode

RECORD = RecordConfig(image_size=32, cameras=("head_fixed",))


def episode(record: RecordConfig, seed: int = 0):
    """A ReachTarget demo, and the actions the env executed in it."""
    env = task_env("ReachTarget", CollectConfig(record=RECORD))
    executed, step = [], env.step

    def spy(action):
        executed.append(np.array(action, dtype=np.float32))
        return step(action)

    env.step = spy
    try:
        result = record_expert_episode(env, seed, record, max_steps=200)
    finally:
        del env.step  # the instance attribute only: the class's step is back
    return result, np.stack(executed)


def test_noisy_demos_record_the_plan_and_execute_it_displaced():
    sigma = 0.03
    clean, clean_executed = episode(RECORD)
    noisy, noisy_executed = episode(replace(RECORD, action_noise_m=sigma))
    again, _ = episode(replace(RECORD, action_noise_m=sigma))
    assert clean.success and noisy.success
    actions = noisy.arrays["actions"]
    # the plan is recorded: the executed actions differ from it in position only
    n = len(actions)
    diff = noisy_executed[:n] - actions
    assert np.all(diff[:, 3:] == 0) and 0.5 * sigma < diff[:, :3].std() < 2 * sigma
    # without noise the executed actions are the recorded ones
    assert np.array_equal(clean_executed[: len(clean.arrays["actions"])], clean.arrays["actions"])
    # the displaced hand is on the record: the states differ from the clean demo's
    assert not np.allclose(noisy.arrays["obs/ee_pose"][5], clean.arrays["obs/ee_pose"][5])
    # seeded: the same seed gives the same demo, bit for bit
    assert all(np.array_equal(noisy.arrays[k], again.arrays[k]) for k in noisy.arrays)


def test_the_noise_drifts_with_its_correlation_time_at_its_std():
    noise = ActionNoise(replace(RECORD, action_noise_m=0.02, action_noise_tau_s=0.5), 0.1, 7)
    samples = np.stack([noise.apply(np.zeros(8, np.float32))[:3] for _ in range(20000)])
    assert samples.std() == pytest.approx(0.02, rel=0.05)
    lag1 = np.corrcoef(samples[:-1, 0], samples[1:, 0])[0, 1]
    assert lag1 == pytest.approx(np.exp(-0.1 / 0.5), abs=0.03)


def test_bad_noise_settings_are_refused():
    with pytest.raises(ValueError, match="action_noise_m must be >= 0"):
        RecordConfig(action_noise_m=-0.01)
    with pytest.raises(ValueError, match="action_noise_tau_s > 0"):
        RecordConfig(action_noise_m=0.01, action_noise_tau_s=0.0)
