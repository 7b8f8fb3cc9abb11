"""Exact point tracks: a box moved along a known path, static points, occlusion, EE labels."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from faf_sim.cameras import projection
from faf_sim.envs.base_env import FafEnv
from faf_sim.robot import constants as C
from faf_sim.tracking.episode import EpisodeRecorder, RecordConfig
from faf_sim.tracking.grid import pixel_of, query_grid
from faf_sim.tracking.tracker import BACKGROUND, BODY, PointTracker, TrackConfig
from faf_sim.tracking.views import CameraViews

BOX_HALF = np.array([0.08, 0.12, 0.1])
BOX_START = np.array([1.0, 0.0, 0.55])
BOX_HIDDEN = BOX_START + np.array([0.0, -0.3, 0.0])  # behind the panel
PANEL_HALF = np.array([0.01, 0.09, 0.09])
R_PX = 96


class BoxEnv(FafEnv):
    """A mocap box in front of the robot and a static panel that it can pass behind."""

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        box = spec.worldbody.add_body(name="box", pos=BOX_START, mocap=True)
        box.add_geom(name="box_geom", type=mujoco.mjtGeom.mjGEOM_BOX, size=BOX_HALF,
                     rgba=[0.8, 0.3, 0.2, 1], contype=0, conaffinity=0)  # fmt: skip
        panel = spec.worldbody.add_body(name="panel", pos=[0, 0, -5], mocap=True)
        panel.add_geom(name="panel_geom", type=mujoco.mjtGeom.mjGEOM_BOX, size=PANEL_HALF,
                       rgba=[0.2, 0.5, 0.8, 1], contype=0, conaffinity=0)  # fmt: skip


@pytest.fixture(scope="module")
def scene():
    env = BoxEnv(image_size=R_PX)
    env.reset(seed=0)
    # The panel stands halfway between the camera and the box's hidden pose, and stays there.
    camera = env.camera_pose(C.FIXED_CAMERA)[:3, 3]
    env.data.mocap_pos[1] = 0.5 * (camera + BOX_HIDDEN)
    views = CameraViews(env.model, R_PX)
    yield env, views
    views.close()
    env.close()


def _pose_at(s: float) -> tuple[np.ndarray, np.ndarray]:
    """Box centre [m] and wxyz quaternion at path parameter s in [0, 1]."""
    centre = BOX_START + s * np.array([0.1, 0.35, 0.08])
    yaw = 0.4 * s
    return centre, np.array([np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)])


def _set_box(env, centre, quat) -> None:
    env.data.mocap_pos[0] = centre
    env.data.mocap_quat[0] = quat
    mujoco.mj_forward(env.model, env.data)


def _ray_box(origin, direction, centre, half) -> float:
    """Distance along a unit ray to an axis-aligned box (slab method); inf if missed."""
    with np.errstate(divide="ignore"):
        t1 = (centre - half - origin) / direction
        t2 = (centre + half - origin) / direction
    near, far = np.minimum(t1, t2).max(), np.maximum(t1, t2).min()
    return near if near <= far and near > 0 else np.inf


def _attach(env, views, grid=20):
    _set_box(env, *_pose_at(0.0))
    K = env.camera_intrinsics(C.FIXED_CAMERA, R_PX)
    T_wc = env.camera_pose(C.FIXED_CAMERA)
    _, depth = views.rgb_depth(env.data, C.FIXED_CAMERA)
    obj_id, obj_type = views.objects(env.data, C.FIXED_CAMERA)
    query = query_grid(R_PX, grid)
    return (
        PointTracker.attach(env.model, env.data, query, depth, obj_id, obj_type, K, T_wc),
        K,
        T_wc,
    )


def test_grid_has_cotracker_margin():
    g = query_grid(128, 10)
    assert g.shape == (100, 2) and g.dtype == np.float32
    assert np.allclose(g[0], [2.0, 2.0]) and np.allclose(g[-1], [126.0, 126.0])
    assert np.allclose(g[1, 0] - g[0, 0], 124 / 9)  # row-major: u varies fastest
    assert query_grid(128, 20).shape == (400, 2)


def test_tracks_follow_a_body_on_a_known_path(scene):
    env, views = scene
    tracker, K, T_wc = _attach(env, views)
    box = env.model.body("box").id
    on_box = tracker.body == box
    assert on_box.sum() >= 10, "the box must cover several grid points"
    # Analytic frame-0 points: the query rays hit the axis-aligned box.
    origin = T_wc[:3, 3]
    rays = projection.unproject(tracker.query_uv, np.ones(len(tracker.query_uv)), K, T_wc) - origin
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    hits = np.array([origin + _ray_box(origin, r, BOX_START, BOX_HALF) * r for r in rays[on_box]])
    assert np.all(np.isfinite(hits))
    local = hits - BOX_START  # box frame (identity rotation at s = 0)
    for s in np.linspace(0.0, 0.5, 6):
        centre, quat = _pose_at(s)
        _set_box(env, centre, quat)
        _, depth = views.rgb_depth(env.data, C.FIXED_CAMERA)
        uv, visible = tracker.track(env.data, depth)
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat)
        expected, _ = projection.project(local @ rot.reshape(3, 3).T + centre, K, T_wc)
        err = np.linalg.norm(uv[on_box] - expected, axis=1)
        assert err.max() < 0.5, (s, err.max())
        if s == 0.0:
            assert np.allclose(uv, tracker.query_uv, atol=1e-3)
            assert visible.all()


def test_static_points_stay_and_occluded_points_are_invisible(scene):
    env, views = scene
    tracker, _, _ = _attach(env, views)
    box = env.model.body("box").id
    on_box = tracker.body == box
    static = ((tracker.kind == BODY) & (tracker.body == 0)) | (tracker.kind == BACKGROUND)
    assert static.sum() > 50
    # Behind the panel (between camera and box at y ~ 0.9 m): every box point hidden.
    _set_box(env, BOX_HIDDEN, [1, 0, 0, 0])
    _, depth = views.rgb_depth(env.data, C.FIXED_CAMERA)
    uv, visible = tracker.track(env.data, depth)
    in_image = (uv >= 0).all(1) & (uv < R_PX).all(1)
    assert in_image[on_box].any(), "the hidden box must project inside the image"
    assert not visible[on_box].any()
    assert np.array_equal(uv[static], tracker.query_uv[static])
    # The static points the box no longer covers are visible.
    row, col = pixel_of(tracker.query_uv, R_PX)
    obj_id, _ = views.objects(env.data, C.FIXED_CAMERA)
    uncovered = static & (obj_id[row, col] != env.model.geom("panel_geom").id)
    assert visible[uncovered].all()


def test_ee_points_are_exactly_the_grid_points_in_the_ee_mask(scene):
    env, _ = scene
    _set_box(env, BOX_START + [0.0, 2.0, 0.0], [1, 0, 0, 0])  # out of the way
    recorder = EpisodeRecorder(env, RecordConfig(image_size=R_PX, track=TrackConfig(grid_size=40)))
    recorder.start()
    mask = recorder.ee_mask
    query = recorder.tracker.query_uv
    row, col = pixel_of(query, R_PX)
    assert mask.sum() > 0 and recorder.point_is_ee.sum() > 0
    assert np.array_equal(recorder.point_is_ee, mask[row, col] == 1)
    ee_bodies = {env.model.body(name).id for name in C.EE_BODIES}
    assert set(recorder.tracker.body[recorder.point_is_ee]) <= ee_bodies
    others = set(recorder.tracker.body[~recorder.point_is_ee])
    assert not others & ee_bodies
