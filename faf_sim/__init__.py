"""faf-sim: a simulation-first environment for flow-based mobile manipulation.

Importing the package registers every task as a Gymnasium env (`gym.make("faf_sim/<Name>-v0")`).
It never imports torch: only `faf_sim.agents` does.
"""

from __future__ import annotations

import os

# Offscreen rendering backend, read by mujoco when it is first imported: EGL (Mesa on a CPU, or
# a GPU driver) unless the user chose another (osmesa, glfw).
os.environ.setdefault("MUJOCO_GL", "egl")
# Mesa's llvmpipe rasterizes on worker threads by default; for 64-256 px frames the thread
# hand-offs cost more than they save (measured: two 128 px frames 12.1 ms with threads, 8.2 ms
# without), and worker processes already use the cores. Set before the first GL context.
os.environ.setdefault("LP_NUM_THREADS", "0")

__version__ = "0.1.0"

from faf_sim.registry import register_all as _register_all  # noqa: E402

_register_all()
