"""The base Gymnasium env of faf-sim: the robot, its controller and cameras; tasks subclass it.

A task overrides the hooks `_build_scene` (add props to the MjSpec), `_initialize_episode`
(randomize from the generator), `_evaluate` (success from physical state), `instruction`
and `make_expert`; everything else (control, observations, rendering, determinism) is here.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from faf_sim.cameras import projection
from faf_sim.cameras.rendering import CameraRenderer, make_fast
from faf_sim.control.action_spaces import ActionSpec, make_action_spec
from faf_sim.control.gaze import GazeController, view_anchor
from faf_sim.control.ik import IKConfig, WholeBodyIK, quat_angle
from faf_sim.envs.state_case import StateCase
from faf_sim.robot import constants as C
from faf_sim.robot.state import RobotIndex
from faf_sim.scene.assets import asset_path
from faf_sim.scene.contacts import PROP_CONTACTS, apply_prop_contacts

OBS_MODES = ("state", "rgb", "rgbd")
CONTROL_MODES = ("ee_pose", "joint")
# Where whole-body IK starts each step: "split" (base from the commanded joints, arm from the
# measured ones: WholeBodyIK.solve_split) or "measured" (every joint from its measured
# position, as faf-sim did before; a hand held back by contact then drifts the base).
IK_FEEDBACK = ("split", "measured")
# MuJoCo's checks for a diverged simulation: on a NaN, Inf or huge qpos / qvel / qacc it warns
# (and writes MUJOCO_LOG.TXT) and then *resets mjData to the model's defaults* and goes on.
_DIVERGENCE_WARNINGS = {
    mujoco.mjtWarning.mjWARN_BADQPOS: "position",
    mujoco.mjtWarning.mjWARN_BADQVEL: "velocity",
    mujoco.mjtWarning.mjWARN_BADQACC: "acceleration",
}


class PhysicsDivergedError(RuntimeError):
    """The simulation diverged and MuJoCo reset its state: the episode cannot go on.

    Raised by `reset` and `step` instead of returning the observation of a silently reset
    scene (whose "success" would then be judged from the model's default pose). The env needs
    a `reset` before it is stepped again."""


def set_free_pose(data: mujoco.MjData, qpos_adr: int, dof_adr: int, pos, quat) -> None:
    """Write a free joint's pose (its qpos at `qpos_adr`: `pos` [m], `quat` wxyz) and zero its
    six velocities (at `dof_adr`): the body is put there at rest."""
    data.qpos[qpos_adr : qpos_adr + 3] = pos
    data.qpos[qpos_adr + 3 : qpos_adr + 7] = quat
    data.qvel[dof_adr : dof_adr + 6] = 0.0


class FafEnv(gym.Env):
    """HSR-like mobile manipulator in a household scene (DESIGN §3-5).

    ## Action space
    `control_mode="ee_pose"` (default): Box(8) `[x, y, z, qw, qx, qy, qz, gripper]`, the
    grasp-site target in the world frame [m] and its orientation (a quaternion, normalized
    here), and the gripper command in [0, 1] (1 = closed). Whole-body IK (mink) turns it into
    base and arm joint targets each control step, at most the velocity limits away.
    `control_mode="joint"`: Box(11) joint targets in the order of `qpos` [m, rad], approached
    at the velocity limits. Out-of-bounds finite actions are clipped (`info["action_clipped"]`);
    a wrong shape or a NaN/inf raises ValueError and leaves the env as it was.

    ## Observation space (a Dict)
    | key | shape | meaning |
    |---|---|---|
    | qpos | (11,) | joints in DESIGN §3 order (`faf_sim.robot.constants.JOINTS`) [m, rad] |
    | qvel | (11,) | their velocities [m/s, rad/s] |
    | ee_pose | (7,) | grasp site in the world: position [m], quaternion wxyz (w >= 0) |
    | gripper | (1,) | hand opening on the command scale (0 open, 1 closed) |
    | `<camera>_rgb` | (S, S, 3) uint8 | with obs_mode rgb or rgbd |
    | `<camera>_depth` | (S, S) float32 | depth along the optical axis [m], obs_mode rgbd |

    ## Head and IK
    `gaze=True` (default): in ee_pose mode the head pan/tilt keep `gaze_point()` (halfway
    between the hand and where head_fixed looked at reset) in head_rgbd_sensor's view
    (faf_sim/control/gaze.py); `gaze=False` holds the head where reset put it.
    `ik_feedback="split"` (default): whole-body IK takes the base from the commanded joints and
    the arm from the measured ones, so a target a few cm into a surface keeps the hand at the
    contact with bounded base motion; `"measured"`: every joint from its measured position.
    `gaze=False, ik_feedback="measured", prop_contacts="soft"` is the physics of the flow
    studies in results/ (data collected before these options existed), bit for bit.

    ## Contacts
    `prop_contacts="firm"` (default): the loose props under 0.5 kg take the finger pads' 4 ms
    contact time constant, so a hand cannot press one centimetres into the table
    (faf_sim/scene/contacts.py); `"soft"`: MuJoCo's defaults, the physics of the data in
    results/ made before the option.

    ## Timing
    Policy at 10 Hz, physics at 500 Hz (50 substeps). Rewards are sparse: 1 on success.

    ## Info
    `success` (judged from physical state), `ik_pos_residual_m` / `ik_rot_residual_rad` (what
    whole-body IK could not reach this step, kinematically), `ee_pos_error_m` /
    `ee_rot_error_rad` (target vs the grasp site after physics), `action_clipped`, and
    on reset `instruction`.

    ## Divergence
    If the physics diverges (MuJoCo's NaN / Inf checks on qpos, qvel and qacc), `reset` and
    `step` raise `PhysicsDivergedError` instead of going on from MuJoCo's automatic reset of
    the state; the env needs a `reset` after it.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    # Task settings (override in subclasses).
    head_pan_rad: float = 0.0
    head_tilt_rad: float = -0.6
    control_dt: float = 0.1  # policy period [s]
    settle_time_s: float = 0.3  # physics run at reset so that props come to rest
    ik_config: IKConfig | None = None  # whole-body IK weights; None: IKConfig()

    def __init__(
        self,
        obs_mode: str = "state",
        control_mode: str = "ee_pose",
        cameras: tuple[str, ...] = (C.FIXED_CAMERA, C.HAND_CAMERA),
        image_size: int = 128,
        render_mode: str | None = None,
        render_size: int = 256,
        render_camera: str = C.FIXED_CAMERA,
        terminate_on_success: bool = True,
        gaze: bool = True,
        ik_feedback: str = "split",
        prop_contacts: str = "firm",
    ):
        if obs_mode not in OBS_MODES:
            raise ValueError(f"obs_mode {obs_mode!r} not in {OBS_MODES}")
        if control_mode not in CONTROL_MODES:
            raise ValueError(f"control_mode {control_mode!r} not in {CONTROL_MODES}")
        if ik_feedback not in IK_FEEDBACK:
            raise ValueError(f"ik_feedback {ik_feedback!r} not in {IK_FEEDBACK}")
        if prop_contacts not in PROP_CONTACTS:
            raise ValueError(f"prop_contacts {prop_contacts!r} not in {PROP_CONTACTS}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode {render_mode!r} not in {self.metadata['render_modes']}")
        for camera in cameras:
            if camera not in C.CAMERAS:
                raise ValueError(f"camera {camera!r} not in {C.CAMERAS}")
        self.obs_mode = obs_mode
        self.control_mode = control_mode
        self.cameras = tuple(cameras)
        self.image_size = int(image_size)
        self.render_mode = render_mode
        self.render_size = int(render_size)
        self.render_camera = render_camera
        self.terminate_on_success = terminate_on_success
        self.gaze = bool(gaze)
        self.ik_feedback = ik_feedback
        self.prop_contacts = prop_contacts

        self.model = self._compile()
        apply_prop_contacts(self.model, prop_contacts)
        make_fast(self.model)
        self.data = mujoco.MjData(self.model)
        self.robot = RobotIndex.from_model(self.model)
        self.n_substeps = int(round(self.control_dt / self.model.opt.timestep))
        self._head_fixed_id = self.model.camera(C.FIXED_CAMERA).id
        self._head_sensor_id = self.model.camera(C.HEAD_CAMERA).id

        self.ik = WholeBodyIK(self.ik_config)
        self.gaze_controller = GazeController(self.model, self.control_dt)
        self._head_index = np.array([C.JOINTS.index(name) for name in C.HEAD_JOINTS])
        ranges = [C.JOINT_RANGES[name] or (-np.inf, np.inf) for name in C.IK_JOINTS]
        self._ik_low, self._ik_high = np.array(ranges).T
        self.action_spec: ActionSpec = make_action_spec(control_mode)
        self.action_space = self.action_spec.space
        self.observation_space = self._make_observation_space()
        self._obs_renderer: CameraRenderer | None = None
        self._render_renderer: CameraRenderer | None = None
        self._joint_target = np.zeros(len(C.JOINTS))  # last commanded targets, C.JOINTS order

    # ------------------------------------------------------------------ task hooks
    def _build_scene(self, spec: mujoco.MjSpec) -> None:
        """Add the task's props to the scene spec (the robot and floor are there)."""

    def _initialize_episode(self, rng: np.random.Generator, options: dict[str, Any]) -> None:
        """Randomize props and the robot's start (`set_robot_qpos`) from `rng`."""

    def _evaluate(self) -> dict[str, Any]:
        """Success and any task terms, from the physical state only."""
        return {"success": False}

    def success_terms(self) -> dict[str, bool | float]:
        """The success check's terms now (`_evaluate`, physical state), as plain Python bools
        and floats: what an episode's end looked like to the check, e.g. StackCup's
        `axis_offset_m` for a cup released beside the other. Reading them changes nothing."""
        terms = {}
        for name, value in self._evaluate().items():
            if isinstance(value, (bool, np.bool_)):
                terms[name] = bool(value)
            elif isinstance(value, (int, float, np.integer, np.floating)):
                terms[name] = float(value)
        return terms

    def instruction(self) -> str:
        """The language instruction of the current episode."""
        return ""

    def carried_body(self) -> int | None:
        """The body the task carries to a place (tasks that pick an object up), else None. Its
        height above where reset left it is `info["carried_lift_m"]`: whether a failed episode
        got the object off the table at all (physical state, not a success criterion)."""
        return None

    def _progress(self) -> dict[str, Any]:
        body = self.carried_body()
        if body is None:
            return {}
        return {"carried_lift_m": float(self.data.xipos[body][2] - self._carried_z0_m)}

    def make_expert(self, rng: np.random.Generator):
        """The task's scripted expert for the current episode: an object with `act(obs)`
        returning an ee_pose action and `done` (see faf_sim.envs.expert). It may read the
        privileged state (object poses) to plan, and draws its variation from `rng`."""
        raise NotImplementedError(f"{type(self).__name__} has no scripted expert")

    def gaze_point(self) -> np.ndarray:
        """(3,) world point the head camera keeps in view with `gaze=True` [m]: halfway
        between the grasp site and the view anchor of reset (faf_sim/control/gaze.py). A task
        may name another point, derived from the robot's state and its sensors only (never from
        object poses: the head angles are observations)."""
        hand = self.data.site_xpos[self.robot.grasp_site_id]
        weight = self.gaze_controller.config.hand_weight
        return self._gaze_anchor + weight * (hand - self._gaze_anchor)

    def state_cases(self) -> list[StateCase]:
        """Hand-made states for the tests: one success, and near misses that must fail."""
        return []

    # ------------------------------------------------------------------ building
    def _compile(self) -> mujoco.MjModel:
        spec = mujoco.MjSpec.from_file(str(asset_path("hsr", "scene.xml")))
        for key in list(spec.keys):  # the robot's keyframe would not fit the task's qpos
            spec.delete(key)
        fovy = spec.camera(C.HEAD_CAMERA).fovy
        spec.worldbody.add_camera(name=C.FIXED_CAMERA, fovy=fovy)
        self._build_scene(spec)
        return spec.compile()

    def _make_observation_space(self) -> spaces.Dict:
        n = len(C.JOINTS)
        inf = np.inf
        obs = {
            "qpos": spaces.Box(-inf, inf, (n,), np.float64),
            "qvel": spaces.Box(-inf, inf, (n,), np.float64),
            "ee_pose": spaces.Box(-inf, inf, (7,), np.float64),
            "gripper": spaces.Box(-inf, inf, (1,), np.float64),
        }
        size = self.image_size
        if self.obs_mode in ("rgb", "rgbd"):
            for camera in self.cameras:
                obs[f"{camera}_rgb"] = spaces.Box(0, 255, (size, size, 3), np.uint8)
        if self.obs_mode == "rgbd":
            for camera in self.cameras:
                obs[f"{camera}_depth"] = spaces.Box(0, inf, (size, size), np.float32)
        return spaces.Dict(obs)

    # ------------------------------------------------------------------ robot helpers
    def set_robot_qpos(self, q: dict[str, float]) -> None:
        """Place the robot (joint positions by name) and hold it there."""
        self.robot.set_qpos(self.model, self.data, q)
        self._joint_target = self.robot.qpos(self.data)
        self._apply_joint_target()

    def set_free_joint_pose(self, joint: str, pos, quat) -> None:
        """Put the body of free joint `joint` at `pos` [m] / `quat` (wxyz), at rest."""
        j = self.model.joint(joint)
        set_free_pose(self.data, int(j.qposadr[0]), int(j.dofadr[0]), pos, quat)

    def _apply_joint_target(self) -> None:
        self.data.ctrl[self.robot.actuator_ids] = self._joint_target

    def ee_pose(self) -> np.ndarray:
        """(7,) grasp-site pose in the world, wxyz."""
        return self.robot.ee_pose(self.data)

    def gripper_state(self) -> float:
        """Hand opening on the command scale (0 open, 1 closed)."""
        angle = self.data.qpos[self.robot.qpos_adr[C.JOINTS.index(C.GRIPPER_JOINT)]]
        return C.gripper_rad_to_command(float(angle))

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        mujoco.mj_resetData(self.model, self.data)
        self.set_robot_qpos(
            {
                **C.READY_QPOS,
                "head_pan_joint": self.head_pan_rad,
                "head_tilt_joint": self.head_tilt_rad,
            }
        )
        self._initialize_episode(self.np_random, options)
        mujoco.mj_forward(self.model, self.data)
        mujoco.mj_step(
            self.model, self.data, nstep=int(round(self.settle_time_s / self.model.opt.timestep))
        )
        self._check_diverged("reset", seed)
        self._place_fixed_camera()
        self._gaze_anchor = view_anchor(
            self.model, self.data, C.FIXED_CAMERA, self.robot.robot_geom_ids
        )
        self._last_target_pose = self.ee_pose()
        body = self.carried_body()
        self._carried_z0_m = None if body is None else float(self.data.xipos[body][2])
        obs = self._get_obs()
        info = {"instruction": self.instruction(), **self._evaluate(), **self._progress()}
        if options.get("goal"):  # goal image and reference flow from an expert run on a twin
            from faf_sim.tracking.goal import goal_specification

            info.update(goal_specification(self, seed, options))
        return obs, info

    def step(self, action):
        action, clipped = self.action_spec.validate(action)
        if self.control_mode == "ee_pose":
            ik_info = self._ee_pose_targets(action)
            if self.gaze:
                self._gaze_targets()
        else:
            ik_info = self._joint_targets(action)
        self._apply_joint_target()
        mujoco.mj_step(self.model, self.data, nstep=self.n_substeps)
        self._check_diverged("step")
        obs = self._get_obs()
        evaluation = self._evaluate()
        success = bool(evaluation["success"])
        info = {**evaluation, **self._progress(), "action_clipped": clipped, **ik_info}
        terminated = success and self.terminate_on_success
        return obs, float(success), terminated, False, info

    def _check_diverged(self, where: str, seed: int | None = None) -> None:
        """Raise PhysicsDivergedError if MuJoCo reset the state since the last mj_resetData."""
        for warning, quantity in _DIVERGENCE_WARNINGS.items():
            stat = self.data.warning[warning]
            if stat.number:
                name = self.spec.id if self.spec is not None else type(self).__name__
                seeded = "" if seed is None else f" (seed {seed})"
                raise PhysicsDivergedError(
                    f"{name}: the simulation diverged during {where}{seeded}: NaN, Inf or huge "
                    f"{quantity} at DOF {stat.lastinfo}; MuJoCo reset the state. Call reset()."
                )

    def _ee_pose_targets(self, action: np.ndarray) -> dict[str, Any]:
        target = action[:7].copy()
        target[3:] /= np.linalg.norm(target[3:])
        self._last_target_pose = target
        n_ik = len(C.IK_JOINTS)
        # Base from the commanded joints, arm from the measured ones (WholeBodyIK.solve_split:
        # bounded base motion when contact holds the hand back). The commanded joints are
        # clipped to the ranges, which a task's start pose may exceed by a joint's margin.
        q_command = np.clip(self._joint_target[:n_ik], self._ik_low, self._ik_high)
        q_measured = self.robot.qpos(self.data)[:n_ik]
        if self.ik_feedback == "measured":
            result = self.ik.solve(q_measured, target, self.control_dt)
        else:
            result = self.ik.solve_split(q_command, q_measured, target, self.control_dt)
        self._joint_target[:n_ik] = result.q
        self._set_gripper_target(C.gripper_command_to_rad(float(action[7])))
        ee = self.ee_pose()
        return {
            "ik_pos_residual_m": result.pos_residual_m,
            "ik_rot_residual_rad": result.rot_residual_rad,
            "ik_reached_pose": result.reached_pose,
            "ee_pos_error_m": float(np.linalg.norm(ee[:3] - target[:3])),
            "ee_rot_error_rad": quat_angle(ee[3:], target[3:]),
        }

    def _gaze_targets(self) -> None:
        """Head pan/tilt targets that keep `gaze_point()` in head_rgbd_sensor's view."""
        head = self._head_index
        self._joint_target[head] = self.gaze_controller.targets(
            self.data, self.robot.qpos(self.data)[head], self._joint_target[head], self.gaze_point()
        )

    def _joint_targets(self, action: np.ndarray) -> dict[str, Any]:
        """Move each commanded joint target towards `action` at most at its velocity limit."""
        n = len(C.JOINTS) - 1
        limits = np.array([C.VELOCITY_LIMITS[name] for name in C.JOINTS[:n]]) * self.control_dt
        current = self.robot.qpos(self.data)[:n]
        self._joint_target[:n] = current + np.clip(action[:n] - current, -limits, limits)
        self._set_gripper_target(float(action[n]))
        return {}

    def _set_gripper_target(self, angle_rad: float) -> None:
        index = C.JOINTS.index(C.GRIPPER_JOINT)
        step = C.VELOCITY_LIMITS[C.GRIPPER_JOINT] * self.control_dt
        previous = self._joint_target[index]
        self._joint_target[index] = previous + np.clip(angle_rad - previous, -step, step)

    # ------------------------------------------------------------------ cameras
    def _place_fixed_camera(self) -> None:
        """Put `head_fixed` at the head camera's current pose (the world body owns it)."""
        mujoco.mj_forward(self.model, self.data)
        self.model.cam_pos[self._head_fixed_id] = self.data.cam_xpos[self._head_sensor_id]
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, self.data.cam_xmat[self._head_sensor_id])
        self.model.cam_quat[self._head_fixed_id] = quat
        mujoco.mj_forward(self.model, self.data)

    def camera_intrinsics(
        self, camera: str = C.FIXED_CAMERA, size: int | None = None
    ) -> np.ndarray:
        """(3, 3) K [px] of `camera` at `size` (default: the observation image size)."""
        size = size or self.image_size
        return projection.intrinsics(self.model, camera, size, size)

    def camera_pose(self, camera: str = C.FIXED_CAMERA) -> np.ndarray:
        """(4, 4) T_world_cam, OpenCV axes."""
        return projection.T_world_cam(self.data, camera)

    def project_to_fixed_camera(self, points_world: np.ndarray, size: int | None = None):
        """World points (..., 3) -> `head_fixed` pixels (..., 2) and depth (...,) [m]."""
        size = size or self.image_size
        return projection.project_points(
            self.model, self.data, C.FIXED_CAMERA, points_world, size, size
        )

    def obs_renderer(self) -> CameraRenderer:
        if self._obs_renderer is None:
            self._obs_renderer = CameraRenderer(self.model, self.image_size, self.image_size)
        return self._obs_renderer

    def _get_obs(self) -> dict[str, np.ndarray]:
        obs = {
            "qpos": self.robot.qpos(self.data),
            "qvel": self.robot.qvel(self.data),
            "ee_pose": self.ee_pose(),
            "gripper": np.array([self.gripper_state()]),
        }
        if self.obs_mode in ("rgb", "rgbd"):
            renderer = self.obs_renderer()
            for camera in self.cameras:
                if self.obs_mode == "rgbd":
                    rgb, depth = renderer.rgb_depth(self.data, camera)
                    obs[f"{camera}_rgb"], obs[f"{camera}_depth"] = rgb, depth
                else:
                    obs[f"{camera}_rgb"] = renderer.rgb(self.data, camera)
        return obs

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._render_renderer is None:
            self._render_renderer = CameraRenderer(self.model, self.render_size, self.render_size)
        return self._render_renderer.rgb(self.data, self.render_camera)

    # ------------------------------------------------------------------ state
    def get_state(self) -> np.ndarray:
        """Full physics state (mjSTATE_INTEGRATION): enough to restore the episode exactly."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, state, spec)
        return state

    def set_state(self, state: np.ndarray) -> None:
        mujoco.mj_setState(
            self.model,
            self.data,
            np.asarray(state, dtype=float),
            mujoco.mjtState.mjSTATE_INTEGRATION,
        )
        mujoco.mj_forward(self.model, self.data)

    def close(self) -> None:
        for renderer in (self._obs_renderer, self._render_renderer):
            if renderer is not None:
                renderer.close()
        self._obs_renderer = self._render_renderer = None
