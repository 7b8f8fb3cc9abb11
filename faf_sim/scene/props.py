"""Household props: the registry of prop MJCF models and `attach_prop` to place one in a scene."""

from __future__ import annotations

import importlib.resources
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

__all__ = ["PROPS", "PropSpec", "attach_prop", "prop_names", "prop_xml_path", "props_dir"]


@dataclass(frozen=True)
class PropSpec:
    """One prop model.

    Attributes:
        name: prop name; also the name of its top-level body and the prefix of its elements.
        movable: True if the scene composer gives it a free joint by default.
        description: one line, with its key dimensions.
        mass_kg: nominal total mass [kg] (the free part, for articulated props all bodies).
        joints: names of its articulation joints (hinge / slide), in the prop's own names.
        sites: names of the sites tasks use (interiors, surfaces, grasp and push points).
        receptacle_sites: the subset of `sites` that are box or cylinder interior volumes.
        deformable: True for flex props (the towel): never given a free joint.
    """

    name: str
    movable: bool
    description: str
    mass_kg: float
    joints: tuple[str, ...] = ()
    sites: tuple[str, ...] = ()
    receptacle_sites: tuple[str, ...] = ()
    deformable: bool = False
    xml_relpath: str = field(default="", repr=False)

    @property
    def xml_path(self) -> Path:
        """Path of the prop's MJCF file."""
        return prop_xml_path(self.name)


def _spec(name: str, movable: bool, description: str, mass_kg: float, **kw) -> PropSpec:
    return PropSpec(name, movable, description, mass_kg, xml_relpath=f"{name}/{name}.xml", **kw)


PROPS: dict[str, PropSpec] = {
    s.name: s
    for s in (
        _spec(
            "table",
            False,
            "dining table, 1.2 x 0.8 m top at 0.75 m, 4 legs",
            20.0,
            sites=("table_surface", "table_under"),
        ),
        _spec(
            "chair",
            True,
            "dining chair, seat 0.42 m square at 0.45 m, curved backrest at -x",
            5.0,
            sites=("chair_seat", "chair_push"),
        ),
        _spec(
            "shelf",
            False,
            "0.9 m shelf with a sliding open storage bin in its bottom slot",
            15.03,
            joints=("shelf_storage_bin_slide",),
            sites=("shelf_storage_bin_interior", "shelf_storage_bin_front", "shelf_slot"),
            receptacle_sites=("shelf_storage_bin_interior",),
        ),
        _spec(
            "tabletop_drawer",
            False,
            "0.35 x 0.3 x 0.2 m chest, top drawer on a slide with a small front handle",
            2.37,
            joints=("tabletop_drawer_slide",),
            sites=("tabletop_drawer_handle_site", "tabletop_drawer_interior"),
            receptacle_sites=("tabletop_drawer_interior",),
        ),
        _spec(
            "cardboard_box",
            False,
            "0.3 x 0.25 x 0.2 m open cardboard box with hinged lid",
            0.37,
            joints=("cardboard_box_lid_hinge",),
            sites=("cardboard_box_interior", "cardboard_box_lid_edge"),
            receptacle_sites=("cardboard_box_interior",),
        ),
        _spec(
            "laptop",
            False,
            "laptop 0.33 x 0.23 m, screen on a friction hinge at +x",
            1.5,
            joints=("laptop_hinge",),
            sites=("laptop_screen_edge",),
        ),
        _spec(
            "bin",
            False,
            "open plastic tub 0.36 x 0.28 x 0.22 m",
            0.74,
            sites=("bin_interior",),
            receptacle_sites=("bin_interior",),
        ),
        _spec("plate", True, "shallow dish 0.25 m across", 0.36, sites=("plate_surface",)),
        _spec("apple", True, "apple, 8 cm", 0.18),
        _spec("orange", True, "orange, 7.4 cm", 0.15),
        _spec("lemon", True, "lemon, 7.4 x 5.4 cm", 0.10),
        _spec("banana", True, "banana, 19 cm curved arc, 3.4 cm thick", 0.12),
        _spec(
            "watering_can",
            True,
            "watering can, handle on top, spout towards +x",
            0.39,
            sites=("watering_can_spout_tip", "watering_can_grasp"),
        ),
        _spec(
            "potted_plant",
            True,
            "potted plant, pot 17 cm, soil top at 0.156 m",
            1.2,
            sites=("potted_plant_soil",),
        ),
        _spec(
            "mug_stand",
            True,
            "towel / mug stand, 0.44 m post with two arms",
            1.07,
            sites=("mug_stand_arm0_mid", "mug_stand_arm1_mid"),
        ),
        _spec(
            "towel",
            False,
            "deformable hand towel 0.3 x 0.2 m (flex, 13 x 3 vertices)",
            0.06,
            deformable=True,
        ),
        _spec("block", True, "toy block, 4.5 cm cube", 0.06, sites=("block_top",)),
        _spec(
            "cup",
            True,
            "nestable plastic cup, 8 cm tall, 7 cm top",
            0.027,
            sites=("cup_interior", "cup_rim"),
            receptacle_sites=("cup_interior",),
        ),
        _spec("can", True, "soda can 6.6 x 12.2 cm", 0.25),
        _spec("snack_box", True, "snack box 5 x 11 x 16 cm", 0.15),
        _spec("bottle", True, "water bottle 6.6 x 21 cm", 0.285),
        _spec("sponge", True, "kitchen sponge 10 x 6.5 x 3 cm", 0.02),
        _spec(
            "stool",
            False,
            "low side table, 0.4 x 0.4 m top at 0.4 m, 4 legs",
            5.0,
            sites=("stool_surface",),
        ),
    )
}


def props_dir() -> Path:
    """The folder holding `<prop>/<prop>.xml`, from a checkout or an installed wheel."""
    try:
        root = importlib.resources.files("faf_sim.assets")
        candidate = Path(str(root)) / "props"
        if candidate.is_dir():
            return candidate
    except ModuleNotFoundError:
        pass
    # Checkout without the package installed: faf_sim/scene/props.py -> <repo>/assets/props.
    candidate = Path(__file__).resolve().parents[2] / "assets" / "props"
    if candidate.is_dir():
        return candidate
    raise FileNotFoundError(f"props asset folder not found (last tried {candidate})")


def prop_names() -> list[str]:
    """All registered prop names."""
    return list(PROPS)


def prop_xml_path(name: str) -> Path:
    """Path of the MJCF file of prop `name`."""
    if name not in PROPS:
        raise KeyError(f"unknown prop {name!r}; known: {', '.join(PROPS)}")
    return props_dir() / PROPS[name].xml_relpath


def _name_flex_joints(child: mujoco.MjSpec) -> None:
    # flexcomp creates one unnamed slide joint per vertex axis; name them after their body.
    for body in child.bodies:
        for k, joint in enumerate(body.joints):
            if not joint.name:
                joint.name = f"{body.name}_j{k}"


def attach_prop(
    spec: mujoco.MjSpec,
    name: str,
    pos: Sequence[float],
    quat: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
    prefix: str = "",
    free: bool | None = None,
    rgba: Sequence[float] | None = None,
) -> mujoco.MjsBody:
    """Attach prop `name` to the worldbody of `spec`.

    Args:
        spec: the scene being composed.
        name: registered prop name.
        pos: position of the prop frame (bottom centre) in the world [m].
        quat: orientation of the prop frame in the world, wxyz.
        prefix: prepended to every name of the prop ("cup0_" gives body "cup0_cup").
        free: add a free joint (named `<prefix><name>_free`); None uses the registry's `movable`.
        rgba: if given, replaces the colour of every visual geom (e.g. a block's colour).

    Returns:
        The attached top-level body (named `prefix + name`).
    """
    prop = PROPS.get(name)
    if prop is None:
        raise KeyError(f"unknown prop {name!r}; known: {', '.join(PROPS)}")
    pos = np.asarray(pos, dtype=float)
    quat = np.asarray(quat, dtype=float)
    if pos.shape != (3,):
        raise ValueError(f"pos has shape {pos.shape}, expected (3,)")
    if quat.shape != (4,) or not np.isclose(np.linalg.norm(quat), 1.0, atol=1e-6):
        raise ValueError(f"quat must be a unit wxyz quaternion, got {quat.tolist()}")
    if free is None:
        free = prop.movable
    if free and prop.deformable:
        raise ValueError(f"prop {name!r} is deformable and cannot take a free joint")

    child = mujoco.MjSpec.from_file(str(prop.xml_path))
    if prop.deformable:
        _name_flex_joints(child)
    if rgba is not None:
        rgba_arr = np.asarray(rgba, dtype=float)
        if rgba_arr.shape != (4,):
            raise ValueError(f"rgba has shape {rgba_arr.shape}, expected (4,)")
        for geom in child.geoms:
            if geom.contype == 0 and geom.conaffinity == 0:
                geom.material = ""
                geom.rgba = rgba_arr
    top = child.body(name)
    if free:
        top.add_freejoint(name=f"{name}_free")
    # Attach under a unique temporary prefix so that the prop's default classes and assets
    # stay distinct from other props' (MuJoCo warns on empty-prefix attachment), then rename
    # the elements code refers to from "<tag><name>" to "<prefix><name>".
    tag = f"{prefix}{name}/"
    frame = spec.worldbody.add_frame(pos=pos, quat=quat)
    body = frame.attach_body(top, tag, "")
    _strip_tag(spec, tag, prefix)
    return body


def _strip_tag(spec: mujoco.MjSpec, tag: str, prefix: str) -> None:
    def rename(s: str) -> str:
        return prefix + s[len(tag) :] if s.startswith(tag) else s

    for kind in ("bodies", "geoms", "joints", "sites", "cameras", "lights", "flexes", "equalities"):
        for element in getattr(spec, kind):
            element.name = rename(element.name)
    for flex in spec.flexes:
        flex.vertbody = [rename(b) for b in flex.vertbody]
    for eq in spec.equalities:
        eq.name1 = rename(eq.name1)
        eq.name2 = rename(eq.name2)


# Mug stand arm geometry (mirrors assets/props/mug_stand/mug_stand.xml).
MUG_STAND_ARM_RADIUS_M = 0.012
MUG_STAND_ARM_LIFT_RAD = 0.15
_MUG_STAND_ARMS = ((1.0, 0.38), (-1.0, 0.32))  # (side along y, height of the arm root [m])


def towel_hang_pose(arm: int = 0, along_m: float = 0.13) -> tuple[np.ndarray, np.ndarray]:
    """Towel frame (pos, quat wxyz) that puts its fold line on top of a mug-stand arm.

    The pose is in the mug stand's frame: compose it with the stand's pose for a moved stand.
    `along_m` is the distance of the towel's centre from the post along the arm [m]; the towel
    is 0.2 m wide, so values in 0.12..0.14 keep it clear of both the post and the end knob.
    Attach the towel there, then call `drape_towel` so it starts hanging instead of flat.
    """
    if arm not in (0, 1):
        raise ValueError(f"arm must be 0 or 1, got {arm}")
    side, z_root = _MUG_STAND_ARMS[arm]
    lift = MUG_STAND_ARM_LIFT_RAD
    pos = np.array(
        [
            0.0,
            side * along_m * np.cos(lift),
            z_root + along_m * np.sin(lift) + MUG_STAND_ARM_RADIUS_M,
        ]
    )
    ang = side * lift
    quat = np.array([np.cos(ang / 2), np.sin(ang / 2), 0.0, 0.0])
    return pos, quat


def drape_towel(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    prefix: str = "",
    bar_radius_m: float = MUG_STAND_ARM_RADIUS_M,
) -> None:
    """Fold the flat towel over a bar along its local y axis, in place (sets `data.qpos`).

    The bar axis is assumed at z = -bar_radius_m in the towel frame (what `towel_hang_pose`
    gives). The fold is isometric, so the towel's inextensible edges keep their rest lengths:
    the middle wraps the bar, both halves hang straight down. Call `mj_forward` afterwards.
    """
    fid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, f"{prefix}towel_cloth")
    if fid < 0:
        raise KeyError(f"no flex named {prefix}towel_cloth in the model")
    radius = bar_radius_m + float(model.flex_radius[fid]) + 0.001
    first = model.flex_vertadr[fid]
    for v in range(first, first + model.flex_vertnum[fid]):
        body = model.flex_vertbodyid[v]
        x, y, z = model.body_pos[body]  # flat position in the towel frame
        s, sign = abs(x), np.sign(x)
        quarter = np.pi * radius / 2
        if s <= quarter:
            theta = s / radius
            new = (sign * radius * np.sin(theta), y, z - radius * (1 - np.cos(theta)))
        else:
            new = (sign * radius, y, z - radius - (s - quarter))
        jadr = model.body_jntadr[body]
        for k in range(3):
            data.qpos[model.jnt_qposadr[jadr + k]] = new[k] - model.body_pos[body][k]
