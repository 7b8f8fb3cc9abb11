"""Render every prop to one PNG contact sheet (a visual check of the prop library).

Usage: MUJOCO_GL=egl python scripts/render_props.py [--out /tmp/props_sheet.png] [--px 256]
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from faf_sim.eval.png import write_rgb_png  # noqa: E402
from faf_sim.scene.props import PROPS, attach_prop, drape_towel, towel_hang_pose  # noqa: E402

# Joint positions that show the articulation: drawers pulled out, lids and screens open.
SHOW_QPOS = {
    "shelf_storage_bin_slide": 0.15,
    "tabletop_drawer_slide": 0.12,
    "cardboard_box_lid_hinge": 1.9,
    "laptop_hinge": 1.8,
}


def prop_scene(name: str) -> mujoco.MjSpec:
    """A floor, a light and the prop `name` (with a towel on the mug stand's arm)."""
    spec = mujoco.MjSpec()
    spec.visual.headlight.ambient = [0.45, 0.45, 0.45]
    spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    tex = spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=64,
        height=64,
        rgb1=[0.82, 0.82, 0.8],
        rgb2=[0.74, 0.74, 0.72],
    )
    spec.add_material(name="grid", texrepeat=[8, 8], textures=["", "grid"])
    del tex
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.1], material="grid"
    )
    spec.worldbody.add_light(name="sun", pos=[-1, -1, 3], dir=[0.3, 0.3, -1], castshadow=False)
    attach_prop(spec, name, pos=(0, 0, 0), free=False)
    if name == "mug_stand":
        attach_prop(spec, "towel", *towel_hang_pose(0))
    return spec


def render_prop(name: str, px: int) -> np.ndarray:
    """An RGB image (px, px, 3) of prop `name` seen from the robot's side (-x)."""
    model = prop_scene(name).compile()
    data = mujoco.MjData(model)
    for jname, q in SHOW_QPOS.items():
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, jname)
        if jid >= 0:
            data.qpos[model.jnt_qposadr[jid]] = q
    if name == "mug_stand":
        drape_towel(model, data)
    mujoco.mj_forward(model, data)
    vis = [g for g in range(model.ngeom) if model.geom_group[g] == 2]
    pts = [data.geom_xpos[g] + s * model.geom_rbound[g] for g in vis for s in (-1, 1)]
    pts += list(data.flexvert_xpos)
    lo, hi = np.min(pts, axis=0), np.max(pts, axis=0)
    cam = mujoco.MjvCamera()
    cam.lookat[:] = (lo + hi) / 2
    cam.distance = 1.15 * float(np.linalg.norm(hi - lo)) + 0.05
    cam.azimuth, cam.elevation = 35.0, -30.0
    with mujoco.Renderer(model, px, px) as renderer:
        renderer.update_scene(data, cam)
        img = renderer.render().copy()
    cv2.rectangle(img, (0, 0), (9 * len(name) + 8, 22), (255, 255, 255), -1)
    cv2.putText(img, name, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    return img


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="/tmp/props_sheet.png")
    parser.add_argument("--px", type=int, default=256, help="tile size [px]")
    parser.add_argument("--cols", type=int, default=6)
    args = parser.parse_args()
    tiles = [render_prop(name, args.px) for name in PROPS]
    rows = -(-len(tiles) // args.cols)
    sheet = np.full((rows * args.px, args.cols * args.px, 3), 255, np.uint8)
    for i, tile in enumerate(tiles):
        r, c = divmod(i, args.cols)
        sheet[r * args.px : (r + 1) * args.px, c * args.px : (c + 1) * args.px] = tile
    write_rgb_png(sheet, args.out)
    print(f"wrote {args.out} ({len(tiles)} props)")


if __name__ == "__main__":
    main()
