"""The study scripts' diagnostics: contact_probe.py's stiffening, grasp_diagnosis.py's contact
depth, video_strip.py's frame picks, end_state_table.py's summary, bf16_probe.py's patches,
flow_error_steps.py's scores, flow_shift_probe.py's shift."""

from __future__ import annotations

import numpy as np


def test_contact_probe_stiffens_only_the_geoms_it_names():
    """scripts/contact_probe.py: `props` changes the geoms of free-joint bodies only (to the
    pads' solref and priority), `table_top` the table top only, `none` nothing."""
    import gymnasium as gym
    from run_helpers import load_script

    import faf_sim  # noqa: F401
    from faf_sim.registry import env_id

    probe = load_script("contact_probe")
    env = gym.make(env_id("BinPicking"), prop_contacts="soft").unwrapped  # as the probe makes it
    m = env.model
    before = (m.geom_solref.copy(), m.geom_priority.copy())
    loose = probe.free_bodies(m)
    assert m.body("can").id in loose and m.body("table").id not in loose
    for which in ("none", "props", "table_top"):
        m.geom_solref[:], m.geom_priority[:] = before
        probe.stiffen(m, which)
        changed = {g for g in range(m.ngeom) if not np.array_equal(m.geom_solref[g], before[0][g])}
        if which == "none":
            assert not changed
        elif which == "props":
            assert changed and all(int(m.geom_bodyid[g]) in loose for g in changed)
            assert all(m.geom_priority[g] == 1 for g in changed)
        else:
            assert {m.geom(g).name for g in changed} == {"table_top"}
    env.close()


def test_grasp_diagnosis_reads_how_deep_an_object_sits_in_its_contacts():
    """scripts/grasp_diagnosis.py's contact depth: about 0 for the block resting where reset
    put it, about 1 cm for the same block put 1 cm into the table."""
    import gymnasium as gym
    import mujoco
    from run_helpers import load_script

    import faf_sim  # noqa: F401
    from faf_sim.registry import env_id

    diagnosis = load_script("grasp_diagnosis")
    env = gym.make(env_id("StackBlock")).unwrapped
    env.reset(seed=0)
    body = env.carried_body()
    resting = diagnosis.deepest_contact_m(env, body)
    assert 0.0 <= resting < 0.002
    joint = next(j for j in range(env.model.njnt) if env.model.jnt_bodyid[j] == body)
    env.data.qpos[env.model.jnt_qposadr[joint] + 2] -= 0.01  # the free joint's z
    mujoco.mj_forward(env.model, env.data)
    assert abs(diagnosis.deepest_contact_m(env, body) - (resting + 0.01)) < 0.002
    env.close()


def test_video_strip_picks_its_frames_from_the_span():
    """scripts/video_strip.py --span: the picked frames spread from the span's first to its
    last index (clipped to the video); without it, over the whole video."""
    from run_helpers import load_script

    video_strip = load_script("video_strip")
    frames = [np.full((40, 40, 3), 10 * i, dtype=np.uint8) for i in range(10)]

    def picked(span):
        row = video_strip.strip(frames, 3, 40, "x", span)
        return [int(row[20, 40 * k + 35, 0]) // 10 for k in range(3)]

    assert picked((2, 6)) == [2, 4, 6]
    assert picked(None) == [0, 4, 9]  # 4.5 rounds to even
    assert picked((4, 50)) == [4, 6, 9]  # clipped to the last frame; 6.5 rounds to even


def test_grasp_neighbours_measures_bearing_from_the_finger_line():
    """scripts/grasp_neighbours.py: the fingers close along the hand's y axis, so a neighbour
    straight along it is at 0 deg (either side), one along the hand's x axis at 90 deg; and
    the BussingTable episode it names has its target and only on-table neighbours."""
    from run_helpers import load_script

    from faf_sim.tasks import _pick_place as pp

    neighbours = load_script("grasp_neighbours")

    def bearing_deg(offset, yaw):  # the script's bearing: pp's, in degrees
        return np.degrees(pp.bearing_from_finger_line(offset, yaw))

    yaw = 0.3  # the grasp yaw: the hand's x axis in the world
    along_fingers = np.array([-np.sin(yaw), np.cos(yaw)])
    along_x = np.array([np.cos(yaw), np.sin(yaw)])
    assert bearing_deg(0.1 * along_fingers, yaw) < 1e-6
    assert bearing_deg(-0.1 * along_fingers, yaw) < 1e-6
    assert abs(bearing_deg(0.1 * along_x, yaw) - 90.0) < 1e-6
    row = neighbours.episode("BussingTable", 1023)
    assert row["target"] == "block" and row["yaw_freedom_deg"] == 90.0
    assert len(row["neighbours"]) == 2  # three objects on the table, the others parked
    assert row["neighbours"][0]["object"] == "can"


def test_grasp_diagnosis_records_the_open_hands_nearest_approach_before_the_close():
    """scripts/grasp_diagnosis.py's approach record: the scripted expert's open hand comes
    within 2 cm of the fruit horizontally, no later than its first close, and lifts it."""
    import gymnasium as gym
    from run_helpers import load_script

    import faf_sim  # noqa: F401
    from faf_sim.eval.rollout import PolicyRequest, load_policy
    from faf_sim.registry import env_id

    diagnosis = load_script("grasp_diagnosis")
    source = load_policy(PolicyRequest("expert"))
    env = gym.make(env_id("PutFruitOnPlate"), **source.env_kwargs())
    row = diagnosis.episode(source, env, 0)
    env.close()
    assert row["close_step"] is not None and row["nearest_open_step"] <= row["close_step"]
    assert row["nearest_open_dxy_cm"] <= diagnosis.NEAR_CM and row["open_steps_near"] >= 1
    assert row["nearest_open_cm"] < 10.0 and row["lift_cm"] >= 5.0


def test_end_state_table_counts_and_summarizes_the_failed_episodes_only(tmp_path):
    """scripts/end_state_table.py: over the failed episodes, a yes/no term's count of true and
    a measured term's median [min, max]; a report with no end states is refused."""
    import json

    import pytest
    from run_helpers import load_script

    table = load_script("end_state_table")

    def episode(seed, success, offset, released):
        state = {"success": success, "axis_offset_m": offset, "gripper_released": released}
        return {"task": "StackCup", "seed": seed, "success": success, "end_state": state}

    report = {
        "policy": "oracle",
        "label": "oracle@x",
        "episodes": [episode(0, True, 0.001, True), episode(1, False, 0.1, True)]
        + [episode(2, False, 0.3, False), episode(3, False, 0.2, True)],
    }
    path = tmp_path / "r.json"
    path.write_text(json.dumps(report))
    rows = table.summary_rows(table.episodes_of([path]))
    assert "| oracle@x | StackCup | 3 of 4 | axis_offset_m | 0.200 [0.100, 0.300] |" in rows
    assert "| | | | gripper_released | 2 |" in rows
    assert len(table.episode_rows(table.episodes_of([path]))) == 2 + 4
    for e in report["episodes"]:
        del e["end_state"]
    path.write_text(json.dumps(report))
    with pytest.raises(SystemExit, match="no episode records an end_state"):
        table.episodes_of([path])


def test_flow_error_steps_scores_the_ee_points_step_by_step_as_the_evals_ade():
    """scripts/flow_error_steps.py: a flow whose EE points land 12 px left of the reference
    from step 1 on, and stop short, scores 0 then 12 px at each step, offset (-12, 0), the
    motions of each; the other points do not count; the steps' mean is the eval's ADE."""
    from run_helpers import load_script

    from faf_sim.agents.flow.dataset import to_normalized
    from faf_sim.agents.policy.actor import flow_ade_px

    steps = load_script("flow_error_steps")
    H, N = 8, 9  # the eval's metrics take the points as a square grid
    rng = np.random.default_rng(0)
    reference = np.tile(rng.uniform(50, 200, (1, N, 2)), (H, 1, 1))
    reference[:, :, 0] += 10.0 * np.arange(H)[:, None]  # the EE points move right 70 px
    is_ee = np.arange(N) < 3
    flow = reference.copy()
    flow[1:, :, 0] -= 12.0
    flow[:, 3:] += 100.0  # far off, but not EE points
    scores = steps.step_errors(flow, reference, is_ee)
    assert np.allclose(scores["error_px"], [0.0] + [12.0] * (H - 1))
    assert np.allclose(scores["offset_px"], [-12.0, 0.0])
    assert np.isclose(scores["reference_motion_px"], 70.0)
    assert np.isclose(scores["flow_motion_px"], 58.0)
    assert np.allclose(scores["reference_end_px"], reference[-1, :3].mean(axis=0))
    # at R = 256 px, the metric image's size, the eval's ADE is the steps' mean
    ade = flow_ade_px(to_normalized(flow, 256.0), reference, is_ee, 256.0)
    assert np.isclose(ade, np.mean(scores["error_px"]))
    # the table splits each row's successes at the last step's error
    far = {**scores, "flow_ade_px": ade, "success_faf": False, "success_oracle": True}
    near = {**far, "error_px": [0.0] * H, "success_faf": True}
    rows = steps.summary_rows({"OpenDrawer": [far, near, {"seed": 3}]}, split_px=10.0)
    assert rows[0].endswith("| faf < 10 px | faf >= 10 px | oracle < 10 px | oracle >= 10 px |")
    assert rows[2].startswith("| OpenDrawer | 2 |") and rows[2].endswith(
        "| 1 / 1 | 0 / 1 | 1 / 1 | 1 / 1 |"
    )
    # grouped by which of the Oracle and FaF succeed: far is the Oracle's alone, near both's
    groups = steps.outcome_rows({"OpenDrawer": [far, near, {"seed": 3}]}, ("oracle", "faf"))
    assert groups[2] == f"| OpenDrawer | both | 1 | {ade:.1f} | 0.0 | 0.0 | 12.0 |"
    assert groups[3] == f"| OpenDrawer | oracle only | 1 | {ade:.1f} | 12.0 | 12.0 | 12.0 |"
    assert groups[4] == "| OpenDrawer | faf only | 0 | - | - | - | - |"


def test_flow_shift_probe_moves_only_the_ee_points_after_step_0():
    """scripts/flow_shift_probe.py: a 12 px (of 256) shift moves the EE points' x by 6 px of a
    128 px flow at steps 1..H-1; step 0, their y and the other points stay; the input is kept."""
    from run_helpers import load_script

    probe = load_script("flow_shift_probe")
    reference = np.random.default_rng(0).uniform(0, 128, (8, 4, 2))
    is_ee = np.array([True, False, True, False])
    out = probe.shifted(reference, is_ee, 12.0, 128.0)
    delta = out - reference
    assert np.allclose(delta[1:, is_ee, 0], 6.0)
    assert np.allclose(delta[0], 0.0) and np.allclose(delta[:, ~is_ee], 0.0)
    assert np.allclose(delta[..., 1], 0.0)
    assert not np.shares_memory(out, reference)


def test_bf16_probe_keeps_its_part_in_float32_under_autocast(monkeypatch):
    """scripts/bf16_probe.py: `norms` makes GroupNorm and LayerNorm return float32 under
    bfloat16 autocast (the CPU's autocast returns bfloat16) with float32's values; `resnets`
    makes a policy camera's ResNet-18 features float32."""
    import torch
    from run_helpers import load_script

    from faf_sim.agents.policy import model

    probe = load_script("bf16_probe")
    for cls in (torch.nn.GroupNorm, torch.nn.LayerNorm):
        monkeypatch.setattr(cls, "forward", cls.forward)  # restored after the test
    from torchvision.models.resnet import ResNet

    monkeypatch.setattr(ResNet, "forward", ResNet.forward)
    x = (3.0 + torch.randn(2, 32, 4, 4, generator=torch.Generator().manual_seed(0))).bfloat16()
    gn, ln = torch.nn.GroupNorm(4, 32), torch.nn.LayerNorm(4)
    with torch.autocast("cpu", dtype=torch.bfloat16):
        assert gn(x).dtype == ln(x).dtype == torch.bfloat16
    encoder = model.ImageEncoder(hidden=8, group_size=16, weights_path=None)
    seen = []
    encoder.net.register_forward_hook(lambda module, inputs, out: seen.append(out.dtype))
    image = torch.rand(1, 3, 32, 32)
    for part in (None, "resnets"):
        if part:
            probe.patch(part)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            encoder(image)
    assert seen == [torch.bfloat16, torch.float32]
    probe.patch("norms")
    with torch.autocast("cpu", dtype=torch.bfloat16):
        assert gn(x).dtype == ln(x).dtype == torch.float32
        assert torch.equal(gn(x), torch.nn.functional.group_norm(x.float(), 4, gn.weight, gn.bias))


def test_bf16_probe_conditioning_makes_the_adaln_conditioning_float32(monkeypatch):
    """scripts/bf16_probe.py `conditioning`: under bfloat16 autocast a policy's context c and
    every block's adaLN modulation come out float32 (bfloat16 without the patch)."""
    from dataclasses import replace

    import torch
    from run_helpers import load_script

    from faf_sim.agents.common import dit
    from faf_sim.agents.policy import model
    from faf_sim.agents.policy.benchmark import random_batch
    from faf_sim.agents.policy.config import preset

    probe = load_script("bf16_probe")
    for owner, name in [
        (model.ImageEncoder, "forward"),
        (model.ChunkPolicy, "context"),
        (model.TimestepEmbedder, "forward"),
        (dit.DiTBlock, "modulation"),
        (dit.FinalLayer, "modulation"),
    ]:
        monkeypatch.setattr(owner, name, getattr(owner, name))  # restored after the test
    cfg = preset("tiny", "flow")
    policy = model.ChunkPolicy(replace(cfg, model=replace(cfg.model, image_size=32)))
    batch = random_batch(policy, torch.Generator().manual_seed(0))
    dtypes = []
    for part in (None, "conditioning"):
        if part:
            probe.patch(part)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            c = policy.context(batch)
            modulations = policy.trunk.modulations(c[:, None])
        dtypes.append({c.dtype} | {m.dtype for m in modulations})
    assert dtypes == [{torch.bfloat16}, {torch.float32}]


def test_bf16_probe_trunk_runs_the_dit_in_float32(monkeypatch):
    """scripts/bf16_probe.py `trunk`: under bfloat16 autocast the DiT's output (the velocity)
    is float32 (bfloat16 without the patch)."""
    import torch
    from run_helpers import load_script

    from faf_sim.agents.common import dit

    probe = load_script("bf16_probe")
    monkeypatch.setattr(dit.DiT, "forward", dit.DiT.forward)  # restored after the test
    trunk = dit.DiT(in_dim=4, out_dim=4, hidden=32, depth=1, heads=2, max_positions=3)
    torch.nn.init.normal_(trunk.final.linear.weight)  # zero-initialized: make the output depend
    tokens, cond = torch.randn(2, 3, 4), torch.randn(2, 32)
    dtypes = []
    for part in (None, "trunk"):
        if part:
            probe.patch(part)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            dtypes.append(trunk(tokens, cond, positions=torch.arange(3)).dtype)
    assert dtypes == [torch.bfloat16, torch.float32]
