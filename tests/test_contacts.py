"""The light props' firm contacts (faf_sim/scene/contacts.py): a squeeze presses a can into the
table by millimetres, not centimetres; heavier props, the towel and the robot keep MuJoCo's
defaults; `prop_contacts="soft"` is the physics of the data made before the option."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import faf_sim  # noqa: F401  (registers the tasks)
from faf_sim.registry import env_id
from faf_sim.scene.contacts import FIRM_SOLMIX, FIRM_SOLREF, apply_prop_contacts

DEFAULT_SOLREF = (0.02, 1.0)  # MuJoCo's


def _env(task: str, mode: str):
    env = gym.make(env_id(task), prop_contacts=mode)
    env.reset(seed=0)
    return env


def _geoms_of(model, body: str) -> list[int]:
    b = model.body(body).id
    return [g for g in range(model.ngeom) if model.geom_bodyid[g] == b]


def test_light_free_props_get_the_firm_contacts_and_nothing_else_changes():
    firm, soft = _env("BinPicking", "firm"), _env("BinPicking", "soft")
    m, m0 = firm.unwrapped.model, soft.unwrapped.model
    light = {"can", "snack_box", "sponge", "apple", "block"}
    changed = {
        m.body(m.geom_bodyid[g]).name
        for g in range(m.ngeom)
        if (m.geom_solref[g] != m0.geom_solref[g]).any() or m.geom_solmix[g] != m0.geom_solmix[g]
    }
    assert changed == light
    for body in light:
        for g in _geoms_of(m, body):
            np.testing.assert_allclose(m.geom_solref[g], FIRM_SOLREF)
            assert m.geom_solmix[g] == FIRM_SOLMIX
    np.testing.assert_array_equal(m.geom_priority, m0.geom_priority)  # pads still win grasps
    np.testing.assert_array_equal(m.geom_friction, m0.geom_friction)
    np.testing.assert_array_equal(m.geom_solimp, m0.geom_solimp)
    firm.close()
    soft.close()


def test_heavy_props_keep_the_default_contacts():
    env = _env("TakeTowel", "firm")  # the mug stand (1.09 kg) holds the towel cloth
    m = env.unwrapped.model
    for g in _geoms_of(m, "mug_stand"):
        np.testing.assert_allclose(m.geom_solref[g], DEFAULT_SOLREF)
        assert m.geom_solmix[g] == 1.0
    env.close()


def test_soft_is_the_compiled_model_unchanged():
    env = _env("BinPicking", "soft")
    m = env.unwrapped.model
    np.testing.assert_allclose(m.geom_solmix, 1.0)
    with pytest.raises(ValueError, match="prop_contacts"):
        apply_prop_contacts(m, "stiff")
    with pytest.raises(ValueError, match="prop_contacts"):
        gym.make(env_id("BinPicking"), prop_contacts="hard")
    env.close()


def _deepest_contact_mm(mode: str, force_n: float) -> float:
    """The can pressed down on the table top with `force_n` for 0.5 s: its deepest contact."""
    env = _env("BinPicking", mode)
    m, d = env.unwrapped.model, env.unwrapped.data
    can = m.body("can").id
    d.xfrc_applied[can, 2] = -force_n
    mujoco.mj_step(m, d, nstep=250)
    depth = [
        -d.contact[i].dist
        for i in range(d.ncon)
        if can in (m.geom_bodyid[d.contact[i].geom1], m.geom_bodyid[d.contact[i].geom2])
    ]
    env.close()
    return 1000.0 * max(depth)


def test_a_squeeze_presses_a_light_prop_in_by_millimetres_only():
    # 300 N: what the servo-saturated arm presses with (results/closed_loop/recovery/)
    firm, soft = _deepest_contact_mm("firm", 300.0), _deepest_contact_mm("soft", 300.0)
    assert firm < 1.5, firm  # measured 0.5 mm
    assert soft > 5.0, soft  # measured 9 mm: the fault the firm contacts remove


def test_data_from_before_the_option_reads_as_soft_contacts(tmp_path):
    """Old demo files record no prop_contacts: they were collected with MuJoCo's defaults, and a
    policy trained on them is evaluated so (agents/policy/actor.py reads the run's config)."""
    import dataclasses
    import json

    import h5py

    from faf_sim.agents.policy.config import PolicyConfig
    from faf_sim.agents.policy.dataset import collection_env
    from faf_sim.data.config import CollectConfig

    old = dataclasses.asdict(CollectConfig())
    del old["prop_contacts"]
    assert CollectConfig.from_dict(old).prop_contacts == "soft"
    assert CollectConfig.from_dict(dataclasses.asdict(CollectConfig())).prop_contacts == "firm"
    path = tmp_path / "old.hdf5"
    with h5py.File(path, "w") as f:
        f.create_group("data").attrs["env_args"] = json.dumps(
            {"env_kwargs": {"gaze": True, "ik_feedback": "split"}}
        )
    with h5py.File(path, "r") as f:
        assert collection_env(f)["prop_contacts"] == "soft"
    assert PolicyConfig().data_prop_contacts == "soft"  # a run's config from before the option
