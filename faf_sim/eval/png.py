"""Writing the project's OpenCV-drawn pictures: RGB arrays to PNG files."""

from __future__ import annotations

import cv2
import numpy as np


def write_rgb_png(rgb: np.ndarray, path) -> None:
    """Write an `(H, W, 3)` uint8 RGB image; OSError if OpenCV cannot write `path`."""
    if not cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {path}")
