"""The gripper holds real objects by friction: lift a 0.3 kg block 20 cm and hold it 5 s."""

from __future__ import annotations

import mujoco
import numpy as np

from faf_sim.control.motion import Segment
from faf_sim.control.rotations import top_down_grasp_quat
from faf_sim.envs.base_env import FafEnv
from faf_sim.envs.expert import SegmentExpert

BLOCK_HALF_M = 0.025
PEDESTAL_TOP_M = 0.5


class BlockEnv(FafEnv):
    """A 5 cm, 0.3 kg block on a pedestal in front of the robot."""

    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        pedestal = spec.worldbody.add_body(name="pedestal", pos=[0.6, 0.078, 0])
        pedestal.add_geom(
            name="pedestal_top",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.15, 0.15, PEDESTAL_TOP_M / 2],
            pos=[0, 0, PEDESTAL_TOP_M / 2],
        )
        block = spec.worldbody.add_body(
            name="block", pos=[0.6, 0.078, PEDESTAL_TOP_M + BLOCK_HALF_M]
        )
        block.add_freejoint(name="block_free")
        block.add_geom(
            name="block_geom",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[BLOCK_HALF_M] * 3,
            mass=0.3,
            friction=[0.8, 0.01, 0.001],
            rgba=[0.8, 0.2, 0.2, 1],
        )


def test_gripper_lifts_and_holds_a_block_without_slip():
    env = BlockEnv()
    env.reset(seed=0)
    block = env.data.body("block")
    above = np.concatenate([block.xpos + [0, 0, 0.12], top_down_grasp_quat(0.0)])
    at = np.concatenate([block.xpos + [0, 0, 0.0], top_down_grasp_quat(0.0)])
    lifted = at.copy()
    lifted[2] += 0.2
    expert = SegmentExpert(
        env,
        [
            Segment(above, 2.0, gripper=0.0),
            Segment(at, 1.5),
            Segment(None, 1.0, gripper=1.0),
            Segment(None, 1.0),  # let the grasp settle
            Segment(lifted, 2.0),
        ],
    )
    while not expert.done:
        env.step(expert.act())
    start_height = PEDESTAL_TOP_M + BLOCK_HALF_M
    assert block.xpos[2] - start_height > 0.19, block.xpos
    T_site = env.data.site("grasp_site")
    offset0 = T_site.xmat.reshape(3, 3).T @ (block.xpos - T_site.xpos)
    hold = lifted.copy()
    for _ in range(50):  # 5 s
        env.step(np.concatenate([hold, [1.0]]).astype(np.float32))
    offset1 = T_site.xmat.reshape(3, 3).T @ (block.xpos - T_site.xpos)
    assert np.linalg.norm(offset1 - offset0) < 0.01, (offset0, offset1)
    assert block.xpos[2] - start_height > 0.19
    # The block touches only the finger pads: a friction grasp, no weld, no other support.
    block_geom = env.model.geom("block_geom").id
    touching = set()
    for i in range(env.data.ncon):
        contact = env.data.contact[i]
        if block_geom in (contact.geom1, contact.geom2):
            other = contact.geom2 if contact.geom1 == block_geom else contact.geom1
            touching.add(env.model.geom(other).name)
    assert touching and touching <= {
        "hand_l_pad",
        "hand_r_pad",
        "hand_l_distal_body",
        "hand_r_distal_body",
    }
    assert env.model.neq == 4  # only the robot's mimic constraints: nothing welds the block
