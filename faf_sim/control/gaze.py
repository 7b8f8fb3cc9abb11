"""Gaze control: head pan/tilt keep a point in the middle of `head_rgbd_sensor`'s view.

HSR's teleoperators (and its `gaze_point` API) turn the head to keep the hand and the object in
the head camera's view while the base drives; a policy that sees through the moving head
camera needs the same, or the objects leave its image as the base approaches them (DESIGN §4).
Each control step the controller reads where the point lies in the camera frame, turns the
angular offsets into pan/tilt targets (a proportional step of `gain` of the offset, at most the
joints' velocity limits, within their ranges) and hands them to the head's position servos.

The default point is halfway between the grasp site and the *view anchor*: where the optical
axis of `head_fixed` (the flow camera, which frames the task's objects and their destination at
reset) first meets the scene, the robot left out, i.e. the depth of its centre pixel at reset.
On the hand alone, the head looks down the arm, whose links then cover the objects (checked on
StackCup, BinPicking, PushChair and WaterPlant expert episodes); on the anchor alone, the
destination leaves the view when the base turns to it (BinPicking's bin). Both points come from
the robot's state and a depth reading, never from object poses, so the head angles carry no
privileged information into the observations.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from faf_sim.robot import constants as C


@dataclass(frozen=True)
class GazeConfig:
    """How the head follows its point.

    gain: fraction of the angular offset removed per control step (1 = all at once).
    deadband_rad: offsets below this are left alone, so the head does not jitter.
    hand_weight: where the default point lies from the view anchor (0) to the grasp site (1).
    """

    gain: float = 0.5
    deadband_rad: float = 0.02
    hand_weight: float = 0.5


def view_anchor(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    camera: str,
    skip_geoms: np.ndarray,
    default_m: float = 1.5,
) -> np.ndarray:
    """(3,) first point of the scene on `camera`'s optical axis [m], geoms in `skip_geoms` (the
    robot's own) seen through; `default_m` along the axis if the ray meets nothing."""
    cam = model.camera(camera).id
    origin = data.cam_xpos[cam].copy()
    axis = -data.cam_xmat[cam].reshape(3, 3)[:, 2]  # MuJoCo cameras look along -z
    skip = set(np.asarray(skip_geoms).tolist())
    hit = np.zeros(1, np.int32)
    travelled = 0.0
    for _ in range(32):  # each pass steps through one robot geom
        distance = mujoco.mj_ray(model, data, origin + travelled * axis, axis, None, 1, -1, hit)
        if distance < 0:
            return origin + default_m * axis
        travelled += distance
        if int(hit[0]) not in skip:
            return origin + travelled * axis
        travelled += 1e-3
    return origin + travelled * axis


class GazeController:
    """Pan/tilt targets that centre a world point in the `head_rgbd_sensor` image."""

    def __init__(self, model: mujoco.MjModel, control_dt: float, config: GazeConfig | None = None):
        self.config = config or GazeConfig()
        self.camera_id = model.camera(C.HEAD_CAMERA).id
        self.limits = np.array([C.JOINT_RANGES[name] for name in C.HEAD_JOINTS])  # (2, 2)
        self.max_step = np.array([C.VELOCITY_LIMITS[name] for name in C.HEAD_JOINTS]) * control_dt

    def offsets(self, data: mujoco.MjData, point_world: np.ndarray) -> np.ndarray:
        """(2,) angles [rad] of `point_world` from the optical axis: to the right and up."""
        rel = np.asarray(point_world, dtype=float) - data.cam_xpos[self.camera_id]
        p = data.cam_xmat[self.camera_id].reshape(3, 3).T @ rel  # MuJoCo camera: looks along -z
        forward = -p[2]
        return np.array([np.arctan2(p[0], forward), np.arctan2(p[1], forward)])

    def targets(
        self, data: mujoco.MjData, head_qpos: np.ndarray, previous: np.ndarray, point_world
    ) -> np.ndarray:
        """(2,) pan, tilt targets [rad] one control step on from `previous` (the last targets),
        given the head's measured angles `head_qpos` (2,)."""
        right, up = self.offsets(data, point_world)
        error = np.array([-right, up])  # pan turns left about +z; tilt turns up about -y
        error[np.abs(error) < self.config.deadband_rad] = 0.0
        desired = head_qpos + self.config.gain * error
        step = np.clip(desired - previous, -self.max_step, self.max_step)
        return np.clip(previous + step, self.limits[:, 0], self.limits[:, 1])
