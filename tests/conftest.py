"""Test set-up: offscreen rendering backend before mujoco is imported; tests/ on sys.path."""

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, os.path.dirname(__file__))
