"""The demo HDF5 layout, replay, the goal option, the readers and the torch Datasets."""

from __future__ import annotations

import json

import gymnasium as gym
import h5py
import numpy as np
import pytest

from faf_sim.data.collect import collect
from faf_sim.data.config import CollectConfig
from faf_sim.data.reader import DemoReader, frame_indices
from faf_sim.tracking.episode import RecordConfig
from faf_sim.tracking.views import CameraViews

R_PX = 64
CONFIG = CollectConfig(record=RecordConfig(image_size=R_PX))


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("demos")
    summary = collect(["ReachTarget"], 3, out, seed_start=0, config=CONFIG, progress=False)
    assert summary["ReachTarget"]["demos"] == 3
    return out / "ReachTarget.hdf5"


def test_layout(demo_file):
    with h5py.File(demo_file, "r") as f:
        data = f["data"]
        args = json.loads(data.attrs["env_args"])
        assert args["env_name"] == "faf_sim/ReachTarget-v0" and args["image_size"] == R_PX
        assert args["grid_size"] == 10 and "faf_sim_version" in args and "config" in args
        assert CollectConfig.from_dict(json.loads(data.attrs["config"])) == CONFIG
        assert args["env_kwargs"]["prop_contacts"] == "firm"  # the env default, recorded
        assert int(data.attrs["total"]) == 3
        assert int(data.attrs["attempts"]) == 3 + int(data.attrs["failures"])
        seeds = [int(data[f"demo_{k}"].attrs["seed"]) for k in range(3)]
        assert seeds == sorted(seeds)
        g = data["demo_0"]
        T = int(g.attrs["num_samples"])
        N = 100
        shapes = {
            "actions": ((T, 8), np.float32), "states": ((T + 1, None), np.float64),
            "obs/head_fixed_rgb": ((T + 1, R_PX, R_PX, 3), np.uint8),
            "obs/hand_camera_rgb": ((T + 1, R_PX, R_PX, 3), np.uint8),
            "obs/qpos": ((T + 1, 11), np.float64), "obs/ee_pose": ((T + 1, 7), np.float64),
            "ee_mask": ((R_PX, R_PX), np.uint8), "goal_rgb": ((R_PX, R_PX, 3), np.uint8),
            "flow/tracks": ((T + 1, N, 2), np.float32), "flow/visible": ((T + 1, N), bool),
            "flow/query_uv": ((N, 2), np.float32), "flow/point_body": ((N,), np.int32),
            "flow/point_is_ee": ((N,), bool), "flow/K": ((3, 3), None),
            "flow/T_world_cam": ((4, 4), None),
        }  # fmt: skip
        for key, (shape, dtype) in shapes.items():
            d = g[key]
            assert all(a == b for a, b in zip(d.shape, shape) if b is not None), (key, d.shape)
            assert dtype is None or d.dtype == dtype, (key, d.dtype)
        step = int(g.attrs["success_step"])
        assert 0 < step <= T and isinstance(g.attrs["instruction"], str)
        assert np.array_equal(g["goal_rgb"][()], g["obs/head_fixed_rgb"][step])
        assert np.allclose(g["flow/tracks"][0], g["flow/query_uv"][()])
        names = sorted(n.decode() for split in ("train", "valid", "test") for n in f["mask"][split])
        assert names == ["demo_0", "demo_1", "demo_2"]
        assert [n.decode() for n in f["mask/test"]] == ["demo_2"]


def test_replay_reproduces_frames(demo_file):
    with DemoReader(demo_file) as reader:
        demo = reader.episode(1, ["states", "obs/head_fixed_rgb"])
    env = gym.make("faf_sim/ReachTarget-v0", image_size=R_PX).unwrapped
    env.reset(seed=demo["seed"])  # the episode's model fields (head_fixed pose, target)
    views = CameraViews(env.model, R_PX)
    for t in range(0, len(demo["states"]), 3):
        env.set_state(demo["states"][t])
        assert np.array_equal(views.rgb(env.data, "head_fixed"), demo["obs/head_fixed_rgb"][t])
    views.close()


def test_goal_option_restores_state_and_matches_the_demo(demo_file):
    with DemoReader(demo_file) as reader:
        demo = reader.episode(0, ["goal_rgb", "flow/tracks"])
    env = gym.make("faf_sim/ReachTarget-v0", image_size=R_PX).unwrapped
    _, plain = env.reset(seed=demo["seed"])
    before = env.get_state()
    _, info = env.reset(seed=demo["seed"], options={"goal": True})
    assert env.get_state().tobytes() == before.tobytes()
    assert info["goal_success"] and info["goal_success_step"] == demo["success_step"]
    assert np.array_equal(info["goal_rgb"], demo["goal_rgb"])
    assert np.array_equal(info["goal_tracks"], demo["flow/tracks"])
    assert info["goal_flow"].shape == (8, 100, 2)
    assert plain.keys() <= info.keys()


def test_goal_cache_gives_the_goal_it_kept(demo_file, tmp_path):
    """A goal kept with `goal_cache` is the computed one, array for array, and a reset of
    another seed does not pick it up."""
    with DemoReader(demo_file) as reader:
        seed = int(reader.attrs(0)["seed"])
    env = gym.make("faf_sim/ReachTarget-v0", image_size=R_PX).unwrapped
    options = {"goal": True, "goal_cache": str(tmp_path / "goals")}
    _, computed = env.reset(seed=seed, options=options)
    assert len(list((tmp_path / "goals").glob("*.npz"))) == 1
    _, kept = env.reset(seed=seed, options=options)
    goal_keys = [k for k in computed if k.startswith("goal_")]
    for key in goal_keys:
        assert np.array_equal(np.asarray(kept[key]), np.asarray(computed[key])), key
    env.reset(seed=seed + 1, options=options)
    assert len(list((tmp_path / "goals").glob("*.npz"))) == 2


def test_reader_and_torch_datasets(demo_file):
    with DemoReader(demo_file) as reader:
        clip = reader.flow_clip("demo_0", horizon=8)
        attrs = reader.attrs("demo_0")
        idx = frame_indices(0, attrs["success_step"], 8)
        assert idx[0] == 0 and idx[-1] == attrs["success_step"]
        assert clip["tracks"].shape == (8, 100, 2) and clip["image"].shape == (R_PX, R_PX, 3)
        sample = reader.policy_sample("demo_0", attrs["num_samples"] - 2, chunk=4)
        assert sample["actions"].shape == (4, 8)
        assert sample["action_valid"].tolist() == [True, True, False, False]
    torch = pytest.importorskip("torch")
    from faf_sim.agents.flow.dataset import load_demos
    from faf_sim.agents.flow.lazy_dataset import DemoFlowDataset, DemoPolicyDataset

    flow = DemoFlowDataset(demo_file.parent, split="train", image_size=32)
    item = flow[0]
    assert item["image"].shape == (4, 32, 32) and item["goal"].shape == (3, 32, 32)
    assert item["tracks"].shape == (8, 100, 2) and float(item["query"].abs().max()) <= 1.0
    # The other engineer's eager loader reads the same files and gives the same sample.
    eager = load_demos(demo_file.parent, "train", 8, 32)
    assert torch.allclose(item["tracks"], torch.from_numpy(2 * eager.tracks_px[0] / R_PX - 1))
    policy = DemoPolicyDataset(demo_file, split=None, chunk=4)
    batch = torch.utils.data.default_collate([policy[0], policy[len(policy) - 1]])
    assert batch["obs"].shape == (2, 3, R_PX, R_PX) and batch["actions"].shape == (2, 4, 8)
