"""The Action Generation module: action and state encodings, normalization, the flow noise,
the receding-horizon schedule, training, and refusing runs that cannot serve a method."""

from __future__ import annotations

import json
import math
import os
from dataclasses import replace

import numpy as np
import pytest
import torch
from run_helpers import set_ddp_env

from faf_sim.agents.flow.synthetic_data import write_task_file
from faf_sim.agents.policy import actions as A
from faf_sim.agents.policy.actor import EpisodeActor, RunError, check_runs, flow_ade_px
from faf_sim.agents.policy.augment import noisy_flow
from faf_sim.agents.policy.config import FlowNoiseConfig, from_dict, load_config, preset
from faf_sim.agents.policy.dataset import (
    DataError,
    PolicyDataset,
    load_policy_demos,
    normalizer_actions,
    word_ids,
)
from faf_sim.agents.policy.model import (
    ChunkPolicy,
    PointFlowEncoder,
    SpatialSoftmax,
    action_statistics,
)
from faf_sim.agents.policy.training import resolve_config, train_policy
from faf_sim.control.rotations import quat_from_mat

R_PX = 32  # synthetic image size: small, so the tests stay fast


def random_quats(n: int, seed: int = 0) -> np.ndarray:
    q = np.random.default_rng(seed).normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return np.where(q[:, :1] < 0, -q, q)


def test_quaternion_matrix_r6_round_trip():
    quats = random_quats(200)
    mats = A.quat_to_matrix(quats)
    for q, m in zip(quats[:20], mats[:20]):  # agrees with MuJoCo's conversion
        mj = quat_from_mat(m)
        assert np.allclose(mj if mj[0] >= 0 else -mj, q, atol=1e-9)
    assert np.allclose(A.r6_to_matrix(A.matrix_to_r6(mats)), mats, atol=1e-12)
    assert np.allclose(A.matrix_to_quat(mats), quats, atol=1e-9)
    # r6 is the same for q and -q: no sign ambiguity to learn
    assert np.allclose(A.matrix_to_r6(A.quat_to_matrix(-quats)), A.matrix_to_r6(mats))


def test_r6_decoding_orthonormalizes_a_perturbed_rotation():
    mats = A.quat_to_matrix(random_quats(50, seed=1))
    noisy = A.matrix_to_r6(mats) + 0.05 * np.random.default_rng(2).normal(size=(50, 6))
    out = A.r6_to_matrix(noisy)
    assert np.allclose(out @ np.swapaxes(out, -1, -2), np.eye(3), atol=1e-9)
    assert np.allclose(np.linalg.det(out), 1.0)


def test_actions_round_trip_through_the_episode_frame():
    rng = np.random.default_rng(3)
    frame = A.EpisodeFrame(0.3, -0.2, 0.7)
    actions = np.concatenate(
        [rng.uniform(-1, 1, (30, 3)), random_quats(30, seed=4), rng.uniform(0, 1, (30, 1))], 1
    )
    encoded = A.encode_actions(frame, actions)
    assert encoded.shape == (30, A.ACTION_DIM)
    assert np.allclose(A.decode_actions(frame, encoded), actions, atol=1e-9)
    # the base's own position is the origin of the frame, its heading the x axis
    origin = A.encode_pose(frame, np.array([0.3, -0.2, 0.5, 1, 0, 0, 0]))
    assert np.allclose(origin[:3], [0, 0, 0.5])
    ahead = frame.position_out(np.array([1.0, 0.0, 0.0]))
    assert np.allclose(ahead, [0.3 + np.cos(0.7), -0.2 + np.sin(0.7), 0.0])


def test_actions_round_trip_through_the_grasp_site_frame():
    rng = np.random.default_rng(5)
    frame = A.EpisodeFrame(0.1, 0.4, -1.2)
    ee_world = np.concatenate([rng.uniform(-1, 1, (4, 3)), random_quats(4, seed=6)], 1)
    ee = A.encode_pose(frame, ee_world)  # (4, 9): four chunks' grasp-site poses
    actions = np.concatenate(
        [rng.uniform(-1, 1, (4, 6, 3)), random_quats(24, seed=7).reshape(4, 6, 4),
         rng.uniform(0, 1, (4, 6, 1))], -1,
    )  # fmt: skip
    episode = A.encode_actions(frame, actions)
    relative = A.to_ee_frame(ee, episode)
    assert relative.shape == (4, 6, A.ACTION_DIM)
    assert np.allclose(A.from_ee_frame(ee, relative), episode, atol=1e-9)
    assert np.array_equal(relative[..., 9], episode[..., 9])  # the gripper is not moved
    # holding the hand where it is is the identity; 5 cm along the hand's own x axis is
    # (0.05, 0, 0) whatever the hand's pose
    ahead = ee_world.copy()
    ahead[:, :3] += 0.05 * A.quat_to_matrix(ee_world[:, 3:])[:, :, 0]
    held = A.to_ee_frame(ee, A.encode_pose(frame, np.stack([ee_world, ahead], 1)))
    assert np.allclose(held[:, 0, :3], 0, atol=1e-12)
    assert np.allclose(held[:, 0, 3:9], [1, 0, 0, 0, 1, 0], atol=1e-12)
    assert np.allclose(held[:, 1, :3], [0.05, 0, 0], atol=1e-12)


def test_state_of_the_robot_at_reset_has_its_base_at_the_origin():
    qpos = np.zeros(11)
    qpos[:3] = (0.5, 0.1, -0.3)
    qpos[3:10] = np.arange(1, 8) / 10
    frame = A.EpisodeFrame.from_qpos(qpos)
    state = A.robot_state(frame, qpos, np.array([1.0, 0.0, 0.8, 1, 0, 0, 0]), np.array([0.4]))
    assert state.shape == (A.STATE_DIM,)
    assert np.allclose(state[10:14], [0.0, 0.0, 1.0, 0.0])  # base x, y, cos, sin of yaw
    assert state[9] == pytest.approx(0.4) and np.allclose(state[14:], qpos[3:10])


def test_action_normalization_maps_the_training_range_onto_minus_one_one():
    actions = torch.randn(500, A.ACTION_DIM) * 3 + 1
    offset, scale = action_statistics(actions)
    normalized = (actions - offset) / scale
    dims = [0, 1, 2, 9]  # position and gripper; the r6 columns stay as they are
    assert torch.allclose(normalized[:, dims].min(0).values, torch.full((4,), -1.0))
    assert torch.allclose(normalized[:, dims].max(0).values, torch.full((4,), 1.0))
    assert torch.equal(offset[3:9], torch.zeros(6)) and torch.equal(scale[3:9], torch.ones(6))


def test_flow_noise_leaves_the_query_grid_and_grows_along_the_flow():
    flow = torch.rand(256, 8, 100, 2) * 2 - 1
    generator = torch.Generator().manual_seed(0)
    noisy = noisy_flow(flow, FlowNoiseConfig(prob=1.0, scale=0.0, offset_std=0.0), generator)
    assert torch.equal(noisy[:, 0], flow[:, 0])
    err = (noisy - flow).std(dim=(0, 2, 3))  # per step
    assert err[1] < err[4] < err[7] and err[7] == pytest.approx(0.08, rel=0.05)
    same = noisy_flow(flow, FlowNoiseConfig(prob=0.0), torch.Generator().manual_seed(0))
    assert torch.equal(same, flow)


def test_flow_noise_offset_option_is_a_whole_flow_shift_in_px_of_256():
    from faf_sim.cli import build_parser
    from faf_sim.commands.train_policy import build_config

    args = ["train-policy", "--data", "d", "--out", "o", "--flow-noise-offset", "12.8"]
    cfg = build_config(build_parser().parse_args(args))
    assert cfg.flow_noise.offset_std == pytest.approx(0.1)  # 12.8 px of 256 = 0.1 normalized
    assert cfg.flow_noise.point_std == FlowNoiseConfig().point_std  # the rest as the preset's
    flow = torch.zeros(4096, 8, 3, 2)
    only_shift = replace(cfg.flow_noise, prob=1.0, scale=0.0, point_std=0.0)
    noisy = noisy_flow(flow, only_shift, torch.Generator().manual_seed(0))
    shift = noisy[:, 1:] - noisy[:, 1:2]  # one shift for every later step and point
    assert torch.equal(shift, torch.zeros_like(shift))
    assert noisy[:, 1, 0].std().item() == pytest.approx(0.1, rel=0.05)


def test_conditioning_flow_ade_is_over_the_exact_ee_points_in_pixels_of_256():
    R = 128.0
    reference = np.random.default_rng(5).uniform(0, R, (8, 100, 2))
    is_ee = np.zeros(100, dtype=bool)
    is_ee[[3, 4]] = True
    shifted = reference.copy()
    shifted[:, is_ee, 0] += 1.0  # 1 px of 128 on the EE points
    shifted[:, ~is_ee] += 50.0  # far off elsewhere: not counted
    normalized = 2.0 * shifted / R - 1.0
    assert flow_ade_px(normalized, reference, is_ee, R) == pytest.approx(2.0)
    assert flow_ade_px(normalized, reference, np.zeros(100, dtype=bool), R) is None


def test_static_control_holds_the_reference_frame_0_and_scores_its_ade():
    from faf_sim.agents.flow.dataset import to_normalized
    from faf_sim.agents.policy.actor import reference_condition

    rng = np.random.default_rng(0)
    reference = np.cumsum(rng.normal(0, 3, (8, 100, 2)), axis=0) + 60.0  # px of R = 128
    assert reference_condition(reference, "oracle") is reference
    static = reference_condition(reference, "static")
    assert static.shape == reference.shape and np.all(static == reference[:1])
    is_ee = np.zeros(100, bool)
    is_ee[:10] = True
    norm = to_normalized(torch.from_numpy(static).float(), 128.0).numpy()
    expected = np.linalg.norm(static - reference, axis=-1)[:, :10].mean() * 2  # 256 / 128
    assert flow_ade_px(norm, reference, is_ee, 128.0) == pytest.approx(expected, rel=1e-3)


def test_word_ids_pad_and_mark_unknown_words():
    vocab = ("bin", "in", "put", "the")
    ids = word_ids("Put the apple in the bin.", vocab)
    assert ids[:6].tolist() == [4, 5, 1, 3, 5, 2] and not ids[6:].any()


@pytest.fixture(scope="module")
def policy_data(tmp_path_factory):
    out = tmp_path_factory.mktemp("policy_data")
    for task in ("CloseDrawer", "StackCup"):
        write_task_file(out / f"{task}.hdf5", task, 3, R_PX, policy_obs=True)
    return out


def tiny(cond: str, steps: int = 3):
    cfg = preset("tiny", cond)
    return replace(cfg, train=replace(cfg.train, steps=steps, batch_size=4))


def test_dataset_samples_hold_the_chunk_and_its_padding(policy_data):
    cfg = tiny("flow")
    demos = load_policy_demos(policy_data, cfg)
    ds = PolicyDataset(demos, resolve_config(cfg, demos))
    assert len(ds) == demos.num_samples == int(demos.num_actions.sum())
    last = int(demos.num_actions[0]) - 1  # the first demo's last step
    sample = ds[last]
    assert sample["actions"].shape == (cfg.chunk, A.ACTION_DIM)
    assert torch.equal(sample["actions"][0], sample["actions"][-1])  # padded with the last
    assert sample["head_rgbd_sensor"].shape == (3, 16, 16) and sample["flow"].shape == (8, 100, 2)


def test_ee_frame_samples_are_the_episode_chunk_seen_from_the_hand_at_t(policy_data, tmp_path):
    cfg = tiny("flow")
    demos = load_policy_demos(policy_data, cfg)
    resolved = resolve_config(cfg, demos)
    ee_cfg = replace(resolved, action_frame="ee")
    episode, relative = PolicyDataset(demos, resolved), PolicyDataset(demos, ee_cfg)
    i = 5
    d, t = (int(v) for v in episode.index[i])
    ee = demos.state[int(demos.frame_start[d]) + t, :9]
    back = A.from_ee_frame(ee, relative[i]["actions"].double().numpy())
    assert np.allclose(back, episode[i]["actions"].double().numpy(), atol=1e-5)
    assert not torch.allclose(relative[i]["actions"], episode[i]["actions"])
    # the normalizer is fitted on every sample's relative chunk; the run keeps the frame
    assert normalizer_actions(demos, ee_cfg).shape == (demos.num_samples * cfg.chunk, A.ACTION_DIM)
    assert normalizer_actions(demos, resolved) is demos.actions
    train_policy(replace(cfg, action_frame="ee"), policy_data, tmp_path / "run", progress=False)
    assert load_config(tmp_path / "run" / "config.json").action_frame == "ee"
    values = json.loads((tmp_path / "run" / "config.json").read_text())
    del values["action_frame"]  # a run from before the option: the episode frame
    assert from_dict(values).action_frame == "episode"
    with pytest.raises(ValueError, match="action_frame"):
        replace(cfg, action_frame="world")


def test_observations_take_the_configured_size_and_never_more_than_the_data_has(policy_data):
    cfg = tiny("flow")
    sized = replace(cfg, model=replace(cfg.model, image_size=R_PX))
    demos = load_policy_demos(policy_data, sized)
    assert demos.images["hand_camera"].shape[1:] == (3, R_PX, R_PX)
    assert demos.goal.shape[1:] == (3, R_PX, R_PX)
    upsampled = replace(cfg, model=replace(cfg.model, image_size=2 * R_PX))
    with pytest.raises(DataError, match=f"images are {R_PX} px, smaller than the policy's 64"):
        load_policy_demos(policy_data, upsampled)


@pytest.mark.parametrize("cond", ["flow", "goal", "lang"])
def test_train_policy_writes_a_run_that_predicts_chunks(policy_data, tmp_path, cond):
    cfg = tiny(cond)
    summary = train_policy(cfg, policy_data, tmp_path / "run", progress=False)
    assert summary["step"] == 3 and np.isfinite(summary["loss"])
    saved = load_config(tmp_path / "run" / "config.json")
    assert saved.tasks == ("CloseDrawer", "StackCup") and saved.data_image_size == R_PX
    assert bool(saved.vocabulary) == (cond == "lang")
    record = json.loads((tmp_path / "run" / "train_data.json").read_text())
    assert record["samples"] == 6 and record["steps"] > 0
    kept = (tmp_path / "run" / "train_summary.json").read_text()
    again = train_policy(cfg, policy_data, tmp_path / "run", progress=False)  # finished: a no-op
    assert again["steps_run"] == 0 and again["step"] == 3
    assert (tmp_path / "run" / "train_summary.json").read_text() == kept  # its loss, not NaN
    with pytest.raises(ValueError, match="another config"):  # a resume must not mix configs
        train_policy(replace(cfg, chunk=8), policy_data, tmp_path / "run", progress=False)


def test_point_flow_encoder_is_blind_to_the_grid_order_and_reads_the_hand_by_its_labels():
    torch.manual_seed(0)
    encoder = PointFlowEncoder(horizon=8, hidden=32, out_dim=16)
    flow = torch.rand(2, 8, 100, 2) * 2 - 1
    is_ee = torch.zeros(2, 100, dtype=torch.bool)
    is_ee[0, :5] = True  # sample 1 has no EE point (the hand out of view at reset)
    out = encoder(flow, is_ee)
    perm = torch.randperm(100)
    assert torch.allclose(encoder(flow[:, :, perm], is_ee[:, perm]), out, atol=1e-5)
    moved = flow.clone()
    moved[0, 1:, :5] += 0.3  # the hand's points go elsewhere: the encoding changes
    assert not torch.allclose(encoder(moved, is_ee)[0], out[0], atol=1e-3)
    relabelled = is_ee.clone()
    relabelled[0, :5], relabelled[0, 50:55] = False, True  # other points are the hand
    assert not torch.allclose(encoder(flow, relabelled)[0], out[0], atol=1e-3)


def test_the_flow_encoder_is_a_config_choice_that_runs_keep(policy_data, tmp_path):
    cfg = replace(tiny("flow"), model=replace(tiny("flow").model, flow_encoder="points"))
    train_policy(cfg, policy_data, tmp_path / "run", progress=False)
    saved = load_config(tmp_path / "run" / "config.json")
    assert saved.model.flow_encoder == "points"
    assert isinstance(ChunkPolicy(saved).cond_encoder, PointFlowEncoder)
    values = json.loads((tmp_path / "run" / "config.json").read_text())
    del values["model"]["flow_encoder"]  # a run from before the option: the flat encoder
    assert from_dict(values).model.flow_encoder == "flat"
    with pytest.raises(ValueError, match="flow_encoder"):
        replace(cfg, model=replace(cfg.model, flow_encoder="graph"))


def test_spatial_softmax_pooling_says_where_a_feature_fires_where_averaging_cannot():
    torch.manual_seed(0)
    pool = SpatialSoftmax(channels=8, keypoints=4)
    left, right = torch.zeros(1, 8, 4, 4), torch.zeros(1, 8, 4, 4)
    left[0, :, 1, 0] = 5.0  # the same feature, at two places in the map
    right[0, :, 1, 3] = 5.0
    a, b = pool(left), pool(right)
    assert a.shape == (1, 8) and a.abs().max() <= 1.0
    assert not torch.allclose(a, b, atol=1e-3)  # its x coordinates differ
    assert torch.allclose(a[0, 1::2], b[0, 1::2], atol=1e-5)  # its y do not
    average = torch.nn.AdaptiveAvgPool2d(1)
    assert torch.equal(average(left), average(right))


def test_the_image_pooling_is_a_config_choice_that_runs_keep(policy_data, tmp_path):
    cfg = replace(tiny("goal"), model=replace(tiny("goal").model, image_pool="spatial_softmax"))
    summary = train_policy(cfg, policy_data, tmp_path / "run", progress=False)
    assert np.isfinite(summary["loss"])
    saved = load_config(tmp_path / "run" / "config.json")
    assert saved.model.image_pool == "spatial_softmax"
    model = ChunkPolicy(saved)
    encoders = list(model.image_encoders.values()) + [model.cond_encoder]  # and DP-Goal's G
    assert all(isinstance(e.net.avgpool, SpatialSoftmax) for e in encoders)
    assert all(e.proj.in_features == 2 * saved.model.keypoints for e in encoders)
    values = json.loads((tmp_path / "run" / "config.json").read_text())
    del values["model"]["image_pool"]  # a run from before the option: global averaging
    assert from_dict(values).model.image_pool == "avg"
    with pytest.raises(ValueError, match="image_pool"):
        replace(cfg, model=replace(cfg.model, image_pool="max"))


def test_receding_horizon_executes_the_first_actions_of_each_chunk():
    """act() predicts a chunk, returns its first `execute` actions in order, then predicts
    again from the observation of that step."""
    cfg = replace(preset("tiny", "flow"), chunk=6, execute=4)
    calls = []

    class FakeActor(EpisodeActor):
        def __init__(self):
            self.cfg, self.queue, self.call_ms = cfg, __import__("collections").deque(), []
            self.steps = 0

        def predict_chunk(self, obs):
            calls.append(obs["t"])
            return np.array([[obs["t"] * 100 + k] * 8 for k in range(cfg.chunk)], dtype=float)

    actor = FakeActor()
    out = [actor.act({"t": t})[0] for t in range(10)]
    assert calls == [0, 4, 8]
    assert out == [0, 1, 2, 3, 400, 401, 402, 403, 800, 801]


def ensemble_actor(m: float, execute: int, chunk: int = 4):
    """An EpisodeActor with ACT's temporal ensemble whose chunk predicted at step t moves the
    hand's x to 100 t + k at its k-th action (identity rotation, gripper t / 10)."""
    from collections import deque

    cfg = replace(preset("tiny", "flow"), chunk=chunk, execute=execute, temporal_ensemble=m)
    calls = []

    class FakeActor(EpisodeActor):
        def __init__(self):
            self.cfg, self.queue, self.chunks, self.steps = cfg, deque(), deque(), 0
            self.frame = A.EpisodeFrame(0.0, 0.0, 0.0)

        def predict_encoded(self, obs):
            calls.append(obs["t"])
            actions = np.zeros((chunk, A.ACTION_DIM))
            actions[:, 0] = 100 * obs["t"] + np.arange(chunk)
            actions[:, 3], actions[:, 7] = 1.0, 1.0  # r6 of the identity
            actions[:, A.GRIPPER] = obs["t"] / 10
            return actions

    return FakeActor(), calls


def test_temporal_ensemble_executes_the_weighted_mean_of_the_chunks_covering_each_step():
    """ACT's ensemble: a chunk every `execute` steps; at step t the mean over the stored
    chunks that reach t of their action for t, weighted exp(-m i) from the oldest (i = 0);
    chunks that end before t are dropped."""
    actor, calls = ensemble_actor(0.0, execute=2)  # chunk 4: two chunks cover each step from 2
    out = np.array([actor.act({"t": t}) for t in range(6)])
    assert calls == [0, 2, 4]
    # step 2: chunk 0's action 2 (x 2) and chunk 2's action 0 (x 200), equal weights
    assert np.allclose(
        out[:, 0], [0, 1, (2 + 200) / 2, (3 + 201) / 2, (202 + 400) / 2, (203 + 401) / 2]
    )
    assert np.allclose(out[:, 3:7], [1, 0, 0, 0])  # the mean of identities is the identity
    assert np.allclose(out[2, 7], (0 + 0.2) / 2)
    assert len(actor.chunks) == 2  # chunk 0 is gone

    actor, calls = ensemble_actor(1.0, execute=1, chunk=3)  # every step, up to three chunks
    out = np.array([actor.act({"t": t}) for t in range(4)])
    w = np.exp(-np.arange(3.0))  # the oldest weighs most
    assert calls == [0, 1, 2, 3]
    assert np.isclose(out[2, 0], (w @ [2, 101, 200]) / w.sum())
    assert np.isclose(out[3, 0], (w @ [102, 201, 300]) / w.sum())


def test_temporal_ensemble_off_leaves_the_receding_horizon_and_checks_m(policy_data, tmp_path):
    from faf_sim.eval.rollout import PolicyRequest, load_policy

    run = tmp_path / "run"
    train_policy(tiny("flow", steps=1), policy_data, run, progress=False)
    assert load_policy(PolicyRequest("oracle", str(run))).cfg.temporal_ensemble is None
    request = PolicyRequest("oracle", str(run), temporal_ensemble=0.01)
    assert load_policy(request).cfg.temporal_ensemble == 0.01
    for bad in (-0.5, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="temporal_ensemble must be None or a finite"):
            replace(preset("tiny", "flow"), temporal_ensemble=bad)


def test_bad_runs_are_refused_before_any_episode(policy_data, tmp_path):
    policy_run = tmp_path / "policy"
    train_policy(tiny("flow", steps=1), policy_data, policy_run, progress=False)
    with pytest.raises(RunError, match="is not a directory"):
        check_runs("oracle", tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(RunError, match="has no config.json"):
        check_runs("oracle", tmp_path / "empty")
    with pytest.raises(RunError, match="needs a policy trained with --cond goal"):
        check_runs("dp-goal", policy_run)
    with pytest.raises(RunError, match="needs --flow-run"):
        check_runs("faf", policy_run)
    with pytest.raises(RunError, match="is a policy run, not a flow-generation run"):
        check_runs("faf", policy_run, policy_run)
    with pytest.raises(RunError, match="generates no flow"):
        check_runs("oracle", policy_run, policy_run)
    cfg, flow_cfg = check_runs("oracle", policy_run)
    assert cfg.cond == "flow" and flow_cfg is None
    # a flow run trained on images of another size than the policy's demos
    from faf_sim.agents.flow.config import preset as flow_preset
    from faf_sim.agents.flow.training import train_flow

    other = tmp_path / "other_data"
    other.mkdir()
    write_task_file(other / "CloseDrawer.hdf5", "CloseDrawer", 4, 2 * R_PX)
    flow_cfg = flow_preset("tiny")
    flow_cfg = replace(flow_cfg, train=replace(flow_cfg.train, steps=1), data=replace(
        flow_cfg.data, zero_shot_tasks=()))  # fmt: skip
    train_flow(flow_cfg, other, tmp_path / "flow64", progress=False)
    with pytest.raises(RunError, match="trained on images of \\[64\\] px"):
        check_runs("faf", policy_run, tmp_path / "flow64")

    # runs whose demos came from two MuJoCo versions, and demos of another than this install's
    def set_data_mujoco(run, version):
        path = run / "train_data.json"
        path.write_text(json.dumps({**json.loads(path.read_text()), "data_mujoco": version}))

    set_data_mujoco(policy_run, "3.9.9")
    set_data_mujoco(tmp_path / "flow64", "3.2.0")
    with pytest.raises(RunError, match="different MuJoCo versions"):
        check_runs("faf", policy_run, tmp_path / "flow64")
    with pytest.warns(UserWarning, match="collected with mujoco 3.9.9; this install runs"):
        check_runs("oracle", policy_run)


def chunk_actor(source, batch: dict, seed: int) -> EpisodeActor:
    """An EpisodeActor of `source` on its chunk path only (no env): every observation is
    `batch`, the episode frame is the world's, its generator is seeded with `seed`."""
    actor = EpisodeActor.__new__(EpisodeActor)
    actor.policy, actor.cfg, actor.call_ms = source, source.cfg, []
    actor.frame = A.EpisodeFrame(0.0, 0.0, 0.0)
    actor.generator = torch.Generator().manual_seed(seed)
    actor.observation_batch = lambda obs: batch
    return actor


def test_eval_ode_steps_reach_every_chunk_and_change_it(policy_data, tmp_path):
    """`eval --ode-steps K` (PolicyRequest.ode_steps) makes each chunk with K Euler steps of
    the run's model, not with its config's; without it the config's are used."""
    from faf_sim.eval.rollout import PolicyRequest, load_policy

    run = tmp_path / "run"
    train_policy(tiny("flow", steps=1), policy_data, run, progress=False)
    cfg = load_config(run / "config.json")
    demos = load_policy_demos(policy_data, cfg)
    batch = {k: v[None] for k, v in PolicyDataset(demos, cfg)[5].items() if k != "actions"}

    def chunk(ode_steps):
        source = load_policy(PolicyRequest("oracle", str(run), ode_steps=ode_steps))
        return chunk_actor(source, batch, 0).predict_chunk({}), source.model

    one, model = chunk(1)
    default, _ = chunk(None)
    expect = model.predict(batch, steps=1, generator=torch.Generator().manual_seed(0))
    expect = A.decode_actions(A.EpisodeFrame(0.0, 0.0, 0.0), expect[0].double().numpy())
    assert cfg.ode_steps != 1 and np.allclose(one, expect, atol=1e-6)
    assert not np.allclose(one, default, atol=1e-6)
    with pytest.raises(ValueError, match="ode_steps must be >= 1"):
        load_policy(PolicyRequest("oracle", str(run), ode_steps=0))
    # `eval --execute K` (PolicyRequest.execute): the receding horizon of the actor
    assert load_policy(PolicyRequest("oracle", str(run), execute=3)).cfg.execute == 3
    assert load_policy(PolicyRequest("oracle", str(run))).cfg.execute == cfg.execute == 8
    with pytest.raises(ValueError, match="execute 17 must be in 1..chunk"):
        load_policy(PolicyRequest("oracle", str(run), execute=17))


def test_gripper_cross_draws_leave_the_episode_chunks_as_eval_draws_them(policy_data, tmp_path):
    """scripts/gripper_cross.py's extra draws come from their own generator: after them the
    actor's next chunk is the one a plain actor of the same seed predicts first, and the share
    counts the draws whose executed actions command a close."""
    from run_helpers import load_script

    from faf_sim.eval.rollout import PolicyRequest, load_policy

    cross = load_script("gripper_cross")
    run = tmp_path / "run"
    train_policy(tiny("flow", steps=1), policy_data, run, progress=False)
    source = load_policy(PolicyRequest("oracle", str(run)))
    demos = load_policy_demos(policy_data, source.cfg)
    batch = {k: v[None] for k, v in PolicyDataset(demos, source.cfg)[5].items() if k != "actions"}

    plain, crossed = chunk_actor(source, batch, 3), chunk_actor(source, batch, 3)
    share = cross.close_share(crossed, {}, 4, torch.Generator().manual_seed(99))
    assert share in (0.0, 0.25, 0.5, 0.75, 1.0) and len(crossed.call_ms) == 4
    assert np.array_equal(crossed.predict_chunk({}), plain.predict_chunk({}))
    # an always-closing or never-closing gripper gives shares 1 and 0
    for value, expect in ((1.0, 1.0), (0.0, 0.0)):
        always = chunk_actor(source, batch, 3)
        chunk = always.predict_chunk

        def fixed(obs, chunk=chunk, value=value):
            c = chunk(obs)
            c[:, cross.C_GRIPPER] = value
            return c

        always.predict_chunk = fixed
        assert cross.close_share(always, {}, 2, torch.Generator().manual_seed(0)) == expect


def test_policy_prediction_is_seeded(policy_data):
    cfg = tiny("flow")
    demos = load_policy_demos(policy_data, cfg)
    cfg = resolve_config(cfg, demos)
    model = ChunkPolicy(cfg).eval()
    batch = {k: v[None] for k, v in PolicyDataset(demos, cfg)[5].items() if k != "actions"}
    a = model.predict(batch, generator=torch.Generator().manual_seed(1))
    b = model.predict(batch, generator=torch.Generator().manual_seed(1))
    c = model.predict(batch, generator=torch.Generator().manual_seed(2))
    assert a.shape == (1, cfg.chunk, A.ACTION_DIM) and torch.equal(a, b) and not torch.equal(a, c)


def test_noise_scale_zero_makes_the_chunk_deterministic_and_one_keeps_the_sampled_chunk(
    policy_data,
):
    """`noise_scale` multiplies the ODE's starting noise: at 0 every seed gives the chunk
    integrated from the noise's mean; at 1 the chunk is the sampled one, bit for bit."""
    cfg = tiny("flow")
    demos = load_policy_demos(policy_data, cfg)
    cfg = resolve_config(cfg, demos)
    model = ChunkPolicy(cfg).eval()
    batch = {k: v[None] for k, v in PolicyDataset(demos, cfg)[5].items() if k != "actions"}

    def predict(seed, scale):
        return model.predict(
            batch, generator=torch.Generator().manual_seed(seed), noise_scale=scale
        )

    assert torch.equal(predict(1, 0.0), predict(2, 0.0))
    assert torch.equal(
        predict(1, 1.0), model.predict(batch, generator=torch.Generator().manual_seed(1))
    )
    assert not torch.equal(predict(1, 0.5), predict(1, 1.0))
    assert not torch.equal(predict(1, 0.0), predict(1, 1.0))
    with pytest.raises(ValueError, match="noise_scale must be >= 0"):
        replace(cfg, noise_scale=-0.1)


def test_eval_noise_scale_reaches_the_actor(policy_data, tmp_path):
    """`eval --noise-scale` (PolicyRequest.noise_scale) overrides the run's config, 1 without it."""
    from faf_sim.eval.rollout import PolicyRequest, load_policy

    run = tmp_path / "run"
    train_policy(tiny("flow", steps=1), policy_data, run, progress=False)
    assert load_policy(PolicyRequest("oracle", str(run))).cfg.noise_scale == 1.0
    assert load_policy(PolicyRequest("oracle", str(run), noise_scale=0.0)).cfg.noise_scale == 0.0


def test_gripper_draws_take_the_first_draws_pose_and_the_median_gripper_of_all(policy_data):
    """`gripper_draws` N: N chunks in one batch, the first one's poses and the median of the
    N gripper commands at each index; N = 1 is the plain draw."""
    cfg = tiny("flow")
    demos = load_policy_demos(policy_data, cfg)
    cfg = resolve_config(cfg, demos)
    model = ChunkPolicy(cfg).eval()
    torch.manual_seed(0)
    with torch.no_grad():  # adaLN-Zero starts at zero: make the draws differ from each other
        for block in list(model.trunk.blocks) + [model.trunk.final]:
            block.adaLN_modulation[-1].weight.normal_(0.0, 0.1)
        model.trunk.final.linear.weight.normal_(0.0, 0.1)
    batch = {k: v[None] for k, v in PolicyDataset(demos, cfg)[5].items() if k != "actions"}

    def predict(draws, b=batch):
        return model.predict(b, generator=torch.Generator().manual_seed(4), gripper_draws=draws)

    plain = model.predict(batch, generator=torch.Generator().manual_seed(4))
    assert torch.equal(predict(1), plain)
    voted = predict(5)
    many = {k: v.expand(5, *v.shape[1:]) for k, v in batch.items()}  # the same draws, unvoted
    draws = predict(1, many)
    assert voted.shape == plain.shape
    assert torch.allclose(voted[0, :, : A.GRIPPER], draws[0, :, : A.GRIPPER], atol=1e-5)
    median = draws[:, :, A.GRIPPER].median(dim=0).values
    assert torch.allclose(voted[0, :, A.GRIPPER], median, atol=1e-5)
    assert not torch.allclose(median, draws[0, :, A.GRIPPER], atol=1e-3)
    with pytest.raises(ValueError, match="gripper_draws must be >= 1"):
        replace(cfg, gripper_draws=0)


def test_eval_gripper_draws_reach_the_actor(policy_data, tmp_path):
    from faf_sim.eval.rollout import PolicyRequest, load_policy

    run = tmp_path / "run"
    train_policy(tiny("flow", steps=1), policy_data, run, progress=False)
    assert load_policy(PolicyRequest("oracle", str(run))).cfg.gripper_draws == 1
    request = PolicyRequest("oracle", str(run), gripper_draws=7)
    assert load_policy(request).cfg.gripper_draws == 7


def test_prediction_with_the_modulations_computed_once_is_the_euler_ode_of_velocity(
    policy_data,
):
    cfg = tiny("flow")
    demos = load_policy_demos(policy_data, cfg)
    cfg = resolve_config(cfg, demos)
    model = ChunkPolicy(cfg).eval()
    torch.manual_seed(0)
    with torch.no_grad():  # adaLN-Zero starts at zero: give the modulations something to do
        for block in list(model.trunk.blocks) + [model.trunk.final]:
            block.adaLN_modulation[-1].weight.normal_(0.0, 0.1)
        model.trunk.final.linear.weight.normal_(0.0, 0.1)
    batch = {k: v[None] for k, v in PolicyDataset(demos, cfg)[5].items() if k != "actions"}
    steps = 4
    chunk = model.predict(batch, steps=steps, generator=torch.Generator().manual_seed(3))
    with torch.inference_mode():  # the same ODE, one trunk call with its conditioning per step
        context = model.context(batch)
        a = torch.randn(chunk.shape, generator=torch.Generator().manual_seed(3))
        for i in range(steps):
            a = a + model.velocity(a, torch.full((1,), i / steps), context) / steps
        reference = model.action_norm.inverse(a)
    assert torch.allclose(chunk, reference, atol=1e-5)
    assert not torch.allclose(chunk, model.action_norm.inverse(torch.randn(chunk.shape)))


@pytest.mark.parametrize("action_frame", ["episode", "ee"])
def test_the_actor_decodes_chunks_in_the_runs_action_frame(action_frame):
    """A chunk of identity poses (position 0, rotation I, gripper 0.3): in the EE frame it
    holds the hand where it is now, in the episode frame it goes to the frame's origin."""
    cfg = replace(preset("tiny", "flow"), chunk=3, execute=2, action_frame=action_frame)
    identity = torch.tensor([0, 0, 0, 1, 0, 0, 0, 1, 0, 0.3]).repeat(1, 3, 1)

    class StubModel:
        def predict(self, batch, steps=None, generator=None, noise_scale=None, **_):
            return identity

    class StubActor(EpisodeActor):
        def __init__(self):
            self.cfg, self.call_ms, self.generator = cfg, [], None
            self.policy = type("P", (), {"model": StubModel()})()
            self.frame = A.EpisodeFrame(0.5, -0.3, 0.4)

        def observation_batch(self, obs):
            return {}

    ee_pose = np.concatenate([[1.1, 0.2, 0.8], random_quats(1, seed=8)[0]])
    chunk = StubActor().predict_chunk({"ee_pose": ee_pose})
    assert chunk.shape == (3, 8) and np.allclose(chunk[:, 7], 0.3)
    held = np.allclose(chunk[:, :3], ee_pose[:3]) and np.allclose(
        np.abs(chunk[:, 3:7] @ ee_pose[3:]), 1.0
    )
    assert held == (action_frame == "ee")
    if action_frame == "episode":
        assert np.allclose(chunk[:, :3], [0.5, -0.3, 0.0])


@pytest.mark.slow
def test_a_policy_trained_on_one_demo_replays_its_seed_to_success(tmp_path):
    """The whole closed loop on the smallest case: one ReachTarget demo (seed 7) collected,
    a tiny flow-conditioned policy overfit to it with its exact flow, then `faf-sim eval
    --policy oracle` on the same seed: the robot reaches the target (success from the
    physical check: the grasp site within 2 cm and 10 deg). ~5 min on 2 cores."""
    from faf_sim.cli import main

    data = tmp_path / "data"
    assert main(["collect", "--tasks", "ReachTarget", "--episodes", "1", "--seed-start", "7",
                 "--out", str(data), "--image-size", "64", "--quiet"]) == 0  # fmt: skip
    cfg = preset("tiny", "flow")
    cfg = replace(
        cfg,
        flow_noise=replace(cfg.flow_noise, prob=0.0),
        train=replace(cfg.train, steps=300, batch_size=16, warmup_steps=20, shift_px=0),
    )
    train_policy(cfg, data, tmp_path / "run", progress=False)
    report = tmp_path / "eval.json"
    assert main(["eval", "--policy", "oracle", "--policy-run", str(tmp_path / "run"),
                 "--tasks", "ReachTarget", "--episodes", "1", "--seed-start", "7",
                 "--json", str(report)]) == 0  # fmt: skip
    episode = json.loads(report.read_text())["episodes"][0]
    assert episode["success"] and episode["stats"]["flow_ade_px"] in (0.0, None)


def test_eval_of_a_tiny_run_writes_a_well_formed_report(policy_data, tmp_path):
    """`faf-sim eval --policy oracle` of a tiny run on one ReachTarget episode: the report has
    the episode with its conditioning flow's ADE (0: the Oracle's flow is the reference),
    the policy's calls and ms, the runs it came from, and the video of the episode."""
    import imageio.v2 as imageio

    from faf_sim.cli import main

    run = tmp_path / "run"
    train_policy(tiny("flow", steps=2), policy_data, run, progress=False)
    report_path, videos = tmp_path / "eval.json", tmp_path / "videos"
    argv = ["eval", "--policy", "oracle", "--policy-run", str(run), "--tasks", "ReachTarget",
            "--episodes", "1", "--seed-start", "3", "--json", str(report_path),
            "--video", str(videos), "--label", "oracle@step2"]  # fmt: skip
    assert main(argv) == 0
    report = json.loads(report_path.read_text())
    assert report["policy"] == "oracle" and report["label"] == "oracle@step2"
    assert report["runs"]["policy"]["step"] == 2 and "software" in report
    assert report["env_physics"]["prop_contacts"] == "soft"  # its data records none: older
    # the threads per worker it resolved (cores / workers), not None as --threads was
    assert report["args"]["threads"] is None and report["threads"] == max(1, os.cpu_count() or 1)
    (episode,) = report["episodes"]
    assert episode["task"] == "ReachTarget" and episode["seed"] == 3 and not episode["error"]
    stats = episode["stats"]
    # 0 for the Oracle's flow where the hand is on the grid at reset; None where it is not
    assert stats["flow_ade_px"] in (0.0, None) and stats["flow_ms"] is None
    assert stats["goal_success"]
    assert stats["policy_calls"] == -(-episode["steps"] // 8) and stats["policy_ms"] > 0
    frames = imageio.mimread(videos / "ReachTarget_seed3.mp4", memtest=False)
    assert len(frames) == episode["steps"] + 1 and frames[0].shape == (512, 512, 3)
    assert "| oracle@step2 |" in report_path.with_suffix(".md").read_text()


def test_bench_policy_prints_its_figures(capsys):
    from faf_sim.cli import main

    assert main(["bench-policy", "--preset", "tiny", "--repeats", "1", "--warmup", "0"]) == 0
    line = json.loads(capsys.readouterr().out)
    assert line["ode_steps"] == 10 and line["image_px"] == 16
    # figures, not their order: one unwarmed timing each, and the trunk alone can come out
    # slower than the whole call on a loaded machine (its first call builds its kernels)
    times = [line[k] for k in ("policy_ms", "observation_ms", "trunk_call_ms", "faf_flow_ms")]
    assert all(math.isfinite(t) and t > 0 for t in times)
    assert line["device"] == "cpu"


def _ddp_worker(rank: int, world: int, data_dir: str, out: str, port: int):
    set_ddp_env(rank, world, port)
    torch.set_num_threads(1)
    train_policy(tiny("flow", steps=2), data_dir, out, device="cpu", progress=False)
    torch.distributed.barrier()
    torch.distributed.destroy_process_group()


@pytest.mark.slow
def test_train_policy_under_ddp_with_two_processes(policy_data, tmp_path):
    """The one training loop runs a policy under DistributedDataParallel as it runs the flow
    models: two CPU ranks (gloo), each its own augmentation and noise."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = tmp_path / "ddp"
    torch.multiprocessing.spawn(
        _ddp_worker, args=(2, str(policy_data), str(out), port), nprocs=2, join=True
    )
    state = torch.load(out / "checkpoint.pt", weights_only=False)
    assert state["step"] == 2 and len(state["rng"]) == 2
    assert not torch.equal(state["rng"][0], state["rng"][1])


@pytest.mark.parametrize("cond", ["flow", "goal", "lang"])
def test_a_condition_computed_once_gives_the_same_chunk(cond):
    """The closed loop encodes the episode's flow, goal image or words once and passes the
    embedding as batch["condition"]: each call's chunk is the same, bit for bit, as encoding
    the condition at every call."""
    from faf_sim.agents.policy.benchmark import random_batch

    cfg = replace(preset("tiny", cond), tasks=("ReachTarget",), data_image_size=16)
    if cond == "lang":
        cfg = replace(cfg, vocabulary=("reach", "the", "target"))
    torch.manual_seed(0)
    model = ChunkPolicy(cfg).eval()
    batch = random_batch(model, torch.Generator().manual_seed(1))
    size = cfg.model.image_size
    batch["goal"] = torch.rand(1, 3, size, size, generator=torch.Generator().manual_seed(2))
    batch["words"] = torch.tensor([[2, 3, 4, 0]])
    with torch.inference_mode():
        cached = {**batch, "condition": model.condition(batch)}
    a = model.predict(batch, generator=torch.Generator().manual_seed(3))
    b = model.predict(cached, generator=torch.Generator().manual_seed(3))
    assert torch.equal(a, b)
    # the cached embedding is what the context holds (an untrained adaLN-Zero trunk ignores
    # its conditioning, so the chunk cannot show it): another one changes the context
    with torch.inference_mode():
        assert torch.equal(model.context(cached), model.context(batch))
        other = {**cached, "condition": cached["condition"] + 1.0}
        assert not torch.equal(model.context(other), model.context(batch))


@pytest.mark.parametrize("cond", ["flow", "goal"])
def test_inference_in_channels_last_encodes_as_the_training_layout(cond):
    """for_inference puts the ResNets' weights (the policy's cameras and DP-Goal's goal image)
    in channels-last order, a faster kernel at batch 1; the features are the NCHW ones to
    float rounding, and the run's weights are unchanged."""
    from faf_sim.agents.policy.benchmark import random_batch

    cfg = replace(preset("cpu", cond), tasks=("ReachTarget",), data_image_size=128)
    torch.manual_seed(0)
    nchw = ChunkPolicy(cfg).eval()
    fast = ChunkPolicy(cfg)
    fast.load_state_dict(nchw.state_dict())
    fast.for_inference()
    assert not fast.training
    convs = [m for m in fast.modules() if isinstance(m, torch.nn.Conv2d)]
    assert len(convs) == 20 * (3 if cond == "goal" else 2)
    assert all(c.weight.is_contiguous(memory_format=torch.channels_last) for c in convs)
    assert all(
        torch.equal(a, b) for a, b in zip(nchw.state_dict().values(), fast.state_dict().values())
    )
    batch = random_batch(nchw, torch.Generator().manual_seed(1))
    batch["goal"] = torch.rand(1, 3, 64, 64, generator=torch.Generator().manual_seed(2))
    with torch.inference_mode():
        for camera in cfg.model.cameras:
            a = nchw.image_encoders[camera](batch[camera])
            b = fast.image_encoders[camera](batch[camera])
            assert torch.allclose(a, b, atol=1e-5, rtol=1e-4) and a.abs().max() > 0.1
        assert torch.allclose(nchw.context(batch), fast.context(batch), atol=1e-5, rtol=1e-4)


def test_chunk_at_close_scores_each_demos_close_and_scale_zero_has_no_spread(policy_data, tmp_path):
    """scripts/chunk_at_close.py: one row per demo that closes, the close at the expert's first
    close command, the draws' spread 0 at noise scale 0 and the same draws at every scale."""
    from run_helpers import load_script

    script = load_script("chunk_at_close")
    run = tmp_path / "run"
    train_policy(tiny("flow", steps=1), policy_data, run, progress=False)
    out = tmp_path / "close.json"
    argv = ["--policy-run", str(run), "--data", str(policy_data), "--tasks", "StackCup"]
    assert script.main([*argv, "--samples", "3", "--threads", "1", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    demos = load_policy_demos(policy_data, replace(tiny("flow"), tasks=("StackCup",)))
    assert report["demos"] == len(demos) == len(report["demos_scored"])
    for row in report["demos_scored"]:
        d = int(np.flatnonzero(demos.seed == row["seed"])[0])
        start = int(demos.action_start[d])
        grip = demos.actions[start : start + int(demos.num_actions[d]), script.GRIPPER]
        assert grip[row["close_step"]] > 0.5 and not np.any(grip[: row["close_step"]] > 0.5)
        assert row["scale_0"]["spread_cm"] == 0.0 and row["scale_1"]["spread_cm"] > 0.0
        # at scale 0 every draw is the one chunk: the vote is that chunk's own command
        assert row["scale_0"]["vote_closes"] == row["scale_0"]["close_fraction"] in (0.0, 1.0)
    assert set(report["median"]) == {"scale_1", "scale_0.5", "scale_0"}
