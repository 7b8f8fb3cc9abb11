"""Exact ground truth from the simulator: point grids, tracks, EE masks, goal specification."""
