"""faf_sim.eval.png: the one PNG writer of the OpenCV-drawn pictures."""

import cv2
import numpy as np
import pytest

from faf_sim.eval.png import write_rgb_png


def test_write_rgb_png_keeps_rgb_order(tmp_path):
    rgb = np.zeros((4, 6, 3), np.uint8)
    rgb[..., 0] = 200  # pure red in RGB
    path = tmp_path / "red.png"
    write_rgb_png(rgb, path)
    bgr = cv2.imread(str(path))
    assert bgr.shape == (4, 6, 3)
    assert (bgr[..., 2] == 200).all() and (bgr[..., :2] == 0).all()


def test_write_rgb_png_raises_where_opencv_cannot_write(tmp_path):
    target = tmp_path / "taken.png"
    target.mkdir()  # a directory where the file should go: cv2.imwrite returns False
    with pytest.raises(OSError, match="could not write"):
        write_rgb_png(np.zeros((2, 2, 3), np.uint8), target)
