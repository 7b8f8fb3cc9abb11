"""How the table pick experts (BinPicking, BussingTable) approach their target. With firm prop
contacts the hand cannot brush through a neighbour: the grasp yaw turns the finger line away
from a neighbour that stands on it (tasks/_pick_place.clear_grasp_yaw), within the yaws that
grasp the target the same way, and the hand rises from its start and hovers above every
object's top before it descends. With soft contacts it approaches as the data before it did."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import faf_sim  # noqa: F401  (registers the tasks)
from faf_sim.registry import env_id
from faf_sim.tasks import _pick_place as pp

YAW = 0.3
ON_LINE = 0.12 * np.array([-np.sin(YAW), np.cos(YAW)])  # along the fingers' closing line


def clearance_deg(yaw: float, offset: np.ndarray) -> float:
    return np.degrees(pp.bearing_from_finger_line(offset, yaw))


@pytest.mark.parametrize(
    "step, turns",
    [(0.0, True), (np.pi / 2, True), (np.pi, False)],
    ids=["round", "cube", "box-shaped"],
)
def test_a_neighbour_on_the_finger_line_turns_the_grasp_where_the_target_allows(step, turns):
    yaw = pp.clear_grasp_yaw(YAW, step, np.zeros(2), [ON_LINE])
    if turns:
        assert clearance_deg(yaw, ON_LINE) > 85.0
        if step:  # the cube: a quarter turn, the only other yaw that grasps it the same way
            assert np.isclose(yaw - YAW, step)
    else:
        assert yaw == YAW


def test_far_or_off_the_line_neighbours_keep_the_objects_yaw():
    beside = 0.12 * np.array([np.cos(YAW), np.sin(YAW)])  # along the hand's x axis
    far = 2.0 * ON_LINE  # 24 cm: beyond NEIGHBOUR_NEAR_M
    for neighbours in ([], [beside], [far]):
        assert pp.clear_grasp_yaw(YAW, 0.0, np.zeros(2), neighbours) == YAW


@pytest.mark.parametrize("contacts", ["firm", "soft"])
def test_bussing_table_turns_the_block_from_the_can_with_firm_contacts_only(contacts):
    """BussingTable seed 1023: the block's own grasp yaw puts the can (13 cm away) on the
    finger line; firm contacts turn it a quarter turn, soft ones keep it (the legacy data)."""
    env = gym.make(env_id("BussingTable"), obs_mode="state", prop_contacts=contacts).unwrapped
    env.reset(seed=1023)
    assert env.target == "block"
    block = env._objects["block"]
    others = [o for n, o in env._objects.items() if n != "block"]
    spec = pp.into_receptacle_spec(env, block, "block", env._sites[env.receptacle], 0.2, others)
    own = block.yaw(env.data)
    can = env._objects["can"].pos(env.data)[:2] - block.pos(env.data)[:2]
    assert clearance_deg(own, can) < 5.0
    if contacts == "firm":
        assert np.isclose(abs(spec.grasp_yaw() - own), np.pi / 2)
        assert clearance_deg(spec.grasp_yaw(), can) > 85.0
    else:
        assert spec.grasp_yaw() == own
    env.close()


@pytest.mark.parametrize("contacts", ["firm", "soft"])
def test_the_hand_rises_and_hovers_above_the_tall_neighbours_with_firm_contacts_only(contacts):
    """BussingTable seed 1023: a block beside the 16 cm snack box. Firm: the expert first rises
    straight up, then hovers with the grasp site HOVER_ABOVE_TOPS_M above the box's top
    (a 9-14 cm hover over the block put a finger into the box, which fell onto the block).
    Soft: no rise, the hover 9-14 cm above the block's grasp point."""
    env = gym.make(env_id("BussingTable"), obs_mode="state", prop_contacts=contacts).unwrapped
    env.reset(seed=1023)
    box_top = env._objects["snack_box"].top_z(env.model, env.data)
    assert 0.75 + 0.155 < box_top < 0.75 + 0.165  # the 16 cm box standing on the table top
    expert = env.make_expert(np.random.default_rng(0))
    names = [segment.name for segment in expert.player._queue]
    assert (names[0] == "rise") == (contacts == "firm")
    start = env.ee_pose()[:3].copy()
    grasp_z = env._objects["block"].pos(env.data)[2] + pp.GRASPABLES["block"].grasp_height_m
    first = expert.act()
    hover = first[:3]
    env.step(first)
    while True:  # the hover: the last pose before the descent starts
        action = expert.act()
        if expert.player.current_segment == "descend":
            break
        hover = action[:3]
        env.step(action)
    if contacts == "firm":
        assert np.allclose(first[:2], start[:2], atol=1e-9)  # the rise: straight up
        assert hover[2] >= box_top + pp.HOVER_ABOVE_TOPS_M - 1e-6  # float32 actions
    else:
        assert 0.09 - 1e-6 <= hover[2] - grasp_z <= 0.14 + 1e-6
    env.close()
