"""Hand-made states for testing a task's success check: one that must pass, near misses that
must fail. Each task lists its cases in `FafEnv.state_cases()`; tests/test_tasks.py runs them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class StateCase:
    """A state built on top of a reset episode and the success it must give.

    apply: changes `env.data` (object and joint positions, maybe a few physics steps) after
    `reset`; the test then runs `mj_forward` and compares `env._evaluate()["success"]`.
    """

    name: str
    success: bool
    apply: Callable[[object], None]
