"""Tests of the household prop library (assets/props, faf_sim.scene.props)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from faf_sim.scene.props import (
    PROPS,
    attach_prop,
    drape_towel,
    prop_xml_path,
    props_dir,
    towel_hang_pose,
)

MOVABLE = [n for n, p in PROPS.items() if p.movable]
ARTICULATED = [n for n, p in PROPS.items() if p.joints]
RECEPTACLES = [(n, s) for n, p in PROPS.items() for s in p.receptacle_sites]
COLLISION_GROUP = 3

# Joint positions that open a receptacle so that its interior is reachable from above.
OPEN_QPOS = {
    "cardboard_box_lid_hinge": 2.2,
    "tabletop_drawer_slide": 0.2,
    "shelf_storage_bin_slide": 0.28,
}


def floor_spec() -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.1])
    return spec


def body_id(model: mujoco.MjModel, name: str) -> int:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)


def site_id(model: mujoco.MjModel, name: str) -> int:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)


def qadr(model: mujoco.MjModel, joint: str) -> int:
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
    assert jid >= 0, f"joint {joint} missing"
    return int(model.jnt_qposadr[jid])


def assert_no_warnings(data: mujoco.MjData) -> None:
    counts = {mujoco.mjtWarning(i).name: int(n) for i, n in enumerate(data.warning.number) if n}
    assert not counts, f"MuJoCo warnings: {counts}"


def test_assets_folder_holds_every_prop() -> None:
    assert (props_dir() / "README.md").is_file()
    for name in PROPS:
        assert prop_xml_path(name).is_file(), name
    on_disk = {p.name for p in props_dir().iterdir() if p.is_dir() and not p.name.startswith("_")}
    assert on_disk == set(PROPS), f"folders without registry entry: {on_disk ^ set(PROPS)}"


@pytest.mark.parametrize("name", list(PROPS))
def test_prop_file_conventions(name: str) -> None:
    spec = mujoco.MjSpec.from_file(str(prop_xml_path(name)))
    assert spec.modelname == name
    assert spec.compiler.degree is False, "props use <compiler angle='radian'/>"
    top = [b for b in spec.worldbody.bodies]
    assert [b.name for b in top] == [name], "one top-level body named after the prop"
    assert not [j for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_FREE], "no freejoint"
    model = spec.compile()
    for i in range(model.ngeom):
        geom = model.geom(i)
        assert geom.name.startswith(name + "_"), f"geom {i} named {geom.name!r}"
        visual = geom.contype[0] == 0 and geom.conaffinity[0] == 0
        assert geom.group[0] == (2 if visual else COLLISION_GROUP), geom.name
    for i in range(1, model.nbody):
        assert model.body(i).name.startswith(name), f"body {i} named {model.body(i).name!r}"
    for i in range(model.nsite):
        assert model.site(i).name.startswith(name + "_")
    assert PROPS[name].mass_kg == pytest.approx(float(model.body_subtreemass[1]), rel=0.02)
    for s in PROPS[name].sites:
        assert site_id(model, s) >= 0, f"site {s} missing"


@pytest.mark.parametrize("name", list(PROPS))
def test_prop_compiles_steps_and_settles(name: str) -> None:
    """Alone on a floor, dropped from 1 cm: no warning; a movable prop comes to rest."""
    spec = floor_spec()
    attach_prop(spec, name, pos=(0, 0, 0.01 if PROPS[name].movable else 0.0))
    model = spec.compile()
    data = mujoco.MjData(model)
    for i in range(model.ngeom):
        assert model.geom(i).name, f"unnamed geom {i}"
    for i in range(model.njnt):
        assert model.joint(i).name, f"unnamed joint {i}"
    for i in range(model.nbody):
        assert model.body(i).name, f"unnamed body {i}"
    mujoco.mj_step(model, data, nstep=1000)  # 2 s at the default 2 ms
    assert_no_warnings(data)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    if PROPS[name].movable:
        bid = body_id(model, name)
        speed = np.linalg.norm(data.cvel[bid, 3:])
        assert speed < 0.01, f"{name} still moving at {speed:.4f} m/s"
        z = data.xpos[bid, 2]
        assert -0.003 < z < 0.003, f"{name} frame at z = {z:.4f} m after settling"
    if PROPS[name].deformable:
        z = data.flexvert_xpos[:, 2]
        assert z.min() > -0.002 and z.max() < 0.02


@pytest.mark.parametrize("name", ARTICULATED)
def test_articulations_have_limits_damping_and_open_the_right_way(name: str) -> None:
    spec = floor_spec()
    attach_prop(spec, name, pos=(0, 0, 0))
    model = spec.compile()
    data = mujoco.MjData(model)
    for joint in PROPS[name].joints:
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        assert model.jnt_limited[jid], joint
        lo, hi = model.jnt_range[jid]
        assert lo == 0.0 and hi > 0.15, (joint, lo, hi)
        assert model.dof_damping[model.jnt_dofadr[jid]] > 0, joint
        child = model.jnt_bodyid[jid]
        mujoco.mj_forward(model, data)
        before = data.xipos[child].copy()
        data.qpos[model.jnt_qposadr[jid]] = hi
        mujoco.mj_forward(model, data)
        moved = data.xipos[child] - before
        if model.jnt_type[jid] == mujoco.mjtJoint.mjJNT_SLIDE:
            assert moved[0] == pytest.approx(-hi, abs=1e-6), "slides out towards the robot (-x)"
        else:
            assert moved[2] > 0.05, "opening raises the lid / screen"
        data.qpos[:] = 0


@pytest.mark.parametrize("name", ["laptop", "cardboard_box", "tabletop_drawer", "shelf"])
def test_articulation_stays_where_it_is_left(name: str) -> None:
    spec = floor_spec()
    attach_prop(spec, name, pos=(0, 0, 0))
    model = spec.compile()
    data = mujoco.MjData(model)
    adr = qadr(model, PROPS[name].joints[0])
    q0 = (
        0.5
        * model.jnt_range[
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, PROPS[name].joints[0])
        ][1]
    )
    data.qpos[adr] = q0
    mujoco.mj_step(model, data, nstep=500)
    assert data.qpos[adr] == pytest.approx(q0, abs=0.02)


@pytest.mark.parametrize(("name", "site"), RECEPTACLES)
def test_receptacle_interior_lies_inside_the_walls(name: str, site: str) -> None:
    """Rays from the interior's centre hit the walls and bottom no closer than its extent."""
    spec = floor_spec()
    attach_prop(spec, name, pos=(0, 0, 0), free=False)
    model = spec.compile()
    data = mujoco.MjData(model)
    for joint in PROPS[name].joints:
        data.qpos[qadr(model, joint)] = OPEN_QPOS.get(joint, 0.0)
    mujoco.mj_forward(model, data)
    sid = site_id(model, site)
    center, rot = data.site_xpos[sid], data.site_xmat[sid].reshape(3, 3)
    size = model.site_size[sid]
    if model.site_type[sid] == mujoco.mjtGeom.mjGEOM_BOX:
        half = size
    else:  # cylinder: radius, half height
        half = np.array([size[0], size[0], size[1]])
    groups = np.zeros(6, np.uint8)
    groups[COLLISION_GROUP] = 1
    geomid = np.zeros(1, np.int32)
    for axis in range(3):
        for sign in (-1.0, 1.0):
            direction = sign * rot[:, axis]
            dist = mujoco.mj_ray(model, data, center, direction, groups, 1, -1, geomid)
            if axis == 2 and sign > 0:
                assert dist == -1 or dist > 0.3, f"{site}: something {dist:.3f} m above it"
                continue
            assert dist > 0, f"{site}: no wall along {direction}"
            assert geomid[0] != 0 and model.geom(geomid[0]).name.startswith(name)
            assert half[axis] <= dist <= half[axis] + 0.03, (site, axis, sign, dist)


def test_two_cups_nest() -> None:
    spec = floor_spec()
    attach_prop(spec, "cup", pos=(0, 0, 0), prefix="cup0_", free=False)
    attach_prop(spec, "cup", pos=(0, 0, 0.09), prefix="cup1_")
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=750)
    assert_no_warnings(data)
    upper = data.xpos[body_id(model, "cup1_cup")]
    rim = data.site_xpos[site_id(model, "cup0_cup_rim")]
    assert upper[2] < rim[2] - 0.04, f"upper cup bottom at {upper[2]:.3f} m, rim {rim[2]:.3f}"
    assert upper[2] > 0.005, "the upper cup rests on the lower one's walls, not its bottom"
    assert np.linalg.norm(upper[:2]) < 0.005
    assert np.linalg.norm(data.cvel[body_id(model, "cup1_cup"), 3:]) < 0.01


@pytest.mark.parametrize("arm", [0, 1])
def test_towel_hangs_on_mug_stand(arm: int) -> None:
    spec = floor_spec()
    attach_prop(spec, "mug_stand", pos=(0, 0, 0))
    pos, quat = towel_hang_pose(arm)
    attach_prop(spec, "towel", pos=pos, quat=quat)
    model = spec.compile()
    data = mujoco.MjData(model)
    drape_towel(model, data)
    mujoco.mj_forward(model, data)
    z_start = data.flexvert_xpos[:, 2].mean()
    mujoco.mj_step(model, data, nstep=250)
    z_settled = data.flexvert_xpos[:, 2].mean()
    assert z_settled == pytest.approx(z_start, abs=0.02), "the drape starts on the arm"
    mujoco.mj_step(model, data, nstep=1250)  # 3 s in all
    assert_no_warnings(data)
    verts = data.flexvert_xpos
    assert np.all(np.isfinite(verts))
    assert verts[:, 2].mean() == pytest.approx(z_settled, abs=0.005), "towel slid off the arm"
    assert verts[:, 2].min() > 0.1, "towel touches the floor"
    assert np.abs(data.qvel).max() < 0.2
    stand_z_axis = data.xmat[body_id(model, "mug_stand")].reshape(3, 3)[:, 2]
    assert stand_z_axis[2] > 0.999, "the stand tipped"


def test_chair_fits_under_table_and_slides() -> None:
    spec = floor_spec()
    attach_prop(spec, "table", pos=(0, 0, 0))
    attach_prop(spec, "chair", pos=(-0.48, 0, 0.002))
    model = spec.compile()
    data = mujoco.MjData(model)
    table_body, chair = body_id(model, "table"), body_id(model, "chair")
    mujoco.mj_step(model, data, nstep=200)
    pairs = {
        (model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]) for c in data.contact[: data.ncon]
    }
    assert (table_body, chair) not in pairs and (chair, table_body) not in pairs
    seat = data.site_xpos[site_id(model, "chair_seat")]
    assert seat[0] + 0.2 > -0.6, "the seat's front is under the table top"


def test_chair_slides_when_pushed_at_the_backrest() -> None:
    """A 20 N push towards +x at the backrest top slides the chair (felt feet), no tipping."""
    spec = floor_spec()
    attach_prop(spec, "chair", pos=(0, 0, 0.002))
    model = spec.compile()
    data = mujoco.MjData(model)
    chair, push = body_id(model, "chair"), site_id(model, "chair_push")
    mujoco.mj_step(model, data, nstep=100)
    x0 = data.xpos[chair, 0]
    for _ in range(250):
        data.qfrc_applied[:] = 0
        mujoco.mj_applyFT(
            model,
            data,
            np.array([20.0, 0, 0]),
            np.zeros(3),
            data.site_xpos[push],
            chair,
            data.qfrc_applied,
        )
        mujoco.mj_step(model, data)
    assert data.xpos[chair, 0] > x0 + 0.05
    assert data.xmat[chair].reshape(3, 3)[2, 2] > 0.99, "the chair tipped over"


def test_fruit_rests_on_plate() -> None:
    spec = floor_spec()
    attach_prop(spec, "plate", pos=(0, 0, 0))
    attach_prop(spec, "apple", pos=(0.03, 0.0, 0.02))
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=750)
    surface = data.site_xpos[site_id(model, "plate_surface")]
    apple = data.xpos[body_id(model, "apple")]
    assert abs(apple[2] - surface[2]) < 0.005 and np.linalg.norm(apple[:2] - surface[:2]) < 0.08


def test_attach_prefix_rgba_and_errors() -> None:
    spec = floor_spec()
    attach_prop(spec, "block", pos=(0, 0, 0.0), prefix="red_", rgba=(1, 0, 0, 1))
    attach_prop(spec, "block", pos=(0.1, 0, 0.0), prefix="blue_", rgba=(0, 0, 1, 1))
    model = spec.compile()
    red = model.geom("red_block_cube_visual")
    blue = model.geom("blue_block_cube_visual")
    assert red.matid[0] == -1 and np.allclose(red.rgba, (1, 0, 0, 1))
    assert np.allclose(blue.rgba, (0, 0, 1, 1))
    assert model.joint("red_block_free").type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert model.nv == 12
    assert mujoco.MjModel.from_xml_string(spec.to_xml()).nbody == 3, "scene XML round-trips"
    with pytest.raises(KeyError, match="unknown prop"):
        attach_prop(spec, "sofa", pos=(0, 0, 0))
    with pytest.raises(ValueError, match="pos has shape"):
        attach_prop(spec, "block", pos=(0, 0))
    with pytest.raises(ValueError, match="unit wxyz"):
        attach_prop(spec, "block", pos=(0, 0, 0), quat=(1, 1, 0, 0))
    with pytest.raises(ValueError, match="deformable"):
        attach_prop(spec, "towel", pos=(0, 0, 0), free=True)


def test_static_props_get_no_free_joint_unless_asked() -> None:
    spec = floor_spec()
    attach_prop(spec, "table", pos=(0, 0, 0))
    attach_prop(spec, "bin", pos=(2, 0, 0), free=True)
    model = spec.compile()
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "table_free") == -1
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "bin_free") >= 0
