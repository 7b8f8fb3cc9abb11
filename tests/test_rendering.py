"""One render gives RGB and depth equal to two separate renders."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import faf_sim  # noqa: F401
from faf_sim.cameras.rendering import CameraRenderer
from faf_sim.robot import constants as C


@pytest.mark.parametrize("camera", [C.FIXED_CAMERA, C.HAND_CAMERA, C.HEAD_CAMERA])
def test_rgb_depth_equals_separate_renders(camera):
    env = gym.make("faf_sim/ReachTarget-v0").unwrapped
    env.reset(seed=0)
    renderer = CameraRenderer(env.model, 96, 96)
    rgb, depth = renderer.rgb_depth(env.data, camera)
    assert np.array_equal(rgb, renderer.rgb(env.data, camera))
    assert np.array_equal(depth, renderer.depth(env.data, camera))
    assert np.all(np.isfinite(depth)) and depth.max() < 10.0  # the room's walls bound every ray
    renderer.close()
    env.close()


def test_props_show_their_visual_geoms_not_their_collision_twins():
    env = gym.make("faf_sim/CloseLaptop-v0").unwrapped
    env.reset(seed=0)
    renderer = CameraRenderer(env.model, 96, 96)
    seg = renderer.segmentation(env.data, C.FIXED_CAMERA)
    groups = set(env.model.geom_group[np.unique(seg[seg >= 0])])
    assert 2 in groups and 3 not in groups  # visuals drawn, collision twins (group 3) hidden
    assert C.HEAD_GEOM_GROUP not in groups
    renderer.close()
    env.close()
