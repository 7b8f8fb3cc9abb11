"""Test set-up: offscreen rendering backend before mujoco is imported; tests/ on sys.path;
torchvision imported before any test renders.

torchvision's first import loads triton (through torch's dynamo), whose bundled LLVM clashes
with the LLVM that Mesa's EGL (llvmpipe) has already loaded once a MuJoCo renderer exists: the
import then segfaults (seen running tests/test_eval.py, which renders, before a
tests/test_cli_errors.py row that imports torchvision). Importing it first avoids the clash;
faf-sim's own processes do the same (a learned policy is loaded before its envs are made).
"""

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, os.path.dirname(__file__))

import torchvision  # noqa: E402, F401  (see above)
