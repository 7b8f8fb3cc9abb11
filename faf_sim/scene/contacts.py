"""Contact parameters of the light loose props: how far a hand can press one into a surface.

MuJoCo's soft contacts scale their stiffness with the effective mass of the bodies in contact
and respond over their time constant (solref[0], 20 ms by default): a hand driven down onto a
0.25 kg can by the servo-saturated arm (~300 N) presses it up to 2 cm into the table top, and
the can is shot off the table when the contact pushes back (results/closed_loop/recovery/).

`prop_contacts="firm"` (the default) gives the geoms of every prop on a free joint lighter than
`LIGHT_PROP_KG` the finger pads' time constant, 4 ms (two timesteps, the least MuJoCo
advises) instead of the default 20 ms: the contact pushes back five times sooner, so a hand
coming down on the prop presses it in by millimetres. Their `solmix` makes the prop's
parameters win the pair's average while priority, friction and condim mix as before: the finger
pads (priority 1) still set every grasp contact.

Heavier props (the mug stand, the potted plant, the chair) keep the default: a squeeze presses
them in less, and the mug stand's parameters would override the towel cloth's (stiffening it too
failed TakeTowel's expert: results/prop_contacts/).

`prop_contacts="soft"`: MuJoCo's defaults everywhere, the physics of the data in results/ made
before this option existed.
"""

from __future__ import annotations

import mujoco

PROP_CONTACTS = ("firm", "soft")
LIGHT_PROP_KG = 0.5  # free props lighter than this take the firm contacts [kg]
FIRM_SOLREF = (0.004, 1.0)  # time constant [s], damping ratio: the pads' (assets/hsr/hsr.xml)
FIRM_SOLMIX = 1000.0  # the prop's weight in the pair's average of solref / solimp


def free_bodies(model: mujoco.MjModel) -> set[int]:
    """The bodies on a free joint (the props that lie loose in the scene)."""
    return {
        int(model.jnt_bodyid[j])
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
    }


def light_free_bodies(model: mujoco.MjModel) -> set[int]:
    """The bodies on a free joint whose subtree weighs less than LIGHT_PROP_KG."""
    return {b for b in free_bodies(model) if model.body_subtreemass[b] < LIGHT_PROP_KG}


def apply_prop_contacts(model: mujoco.MjModel, mode: str) -> None:
    """Set the light props' contact parameters of a compiled model for `mode` (in place)."""
    if mode not in PROP_CONTACTS:
        raise ValueError(f"prop_contacts {mode!r} not in {PROP_CONTACTS}")
    if mode == "soft":
        return
    light = light_free_bodies(model)
    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) in light:
            model.geom_solref[g] = FIRM_SOLREF
            model.geom_solmix[g] = FIRM_SOLMIX
