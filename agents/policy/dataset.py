"""Policy training samples from the demo HDF5 files (DESIGN §8), loaded into memory.

A sample at control step t of a demo is (O_t, s_t, c, a_{t:t+C}):
- O_t: the frames of the policy's cameras at t (`obs/<camera>_rgb`, resized to the model size);
- s_t: the robot state (agents/policy/actions.robot_state) in the episode frame (and, for
  the privileged diagnostic only, the carried object's position: agents/policy/privileged.py);
- c: the conditioning of the whole episode: the exact flow Ξ of the demo (the tracks at the H
  frames from 0 to the success step, as the flow models are trained on, normalized
  x = 2 uv / R - 1) with the EE labels of its points, or the goal frame G, or the
  instruction's word ids;
- a_{t:t+C}: the next C `ee_pose` actions in the episode frame (actions.encode_actions), or
  relative to the grasp site's pose at t (`action_frame = "ee"`, actions.to_ee_frame), past
  the demo's end padded with its last action (Diffusion Policy's padding: the policy learns to
  hold still once done).
"""

from __future__ import annotations

import hashlib
import json
import re
from contextlib import ExitStack, closing
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
import torch
import torch.nn.functional as F

from faf_sim.data.reader import demo_sort_key, frame_indices

from ..common.data_record import make_record
from ..flow.dataset import task_files, to_normalized
from .actions import EpisodeFrame, encode_actions, robot_state, to_ee_frame
from .config import PolicyConfig
from .privileged import PRIVILEGED_DIM, DemoObjectReader, DemoReplayError, object_state

MAX_WORDS = 12  # instruction length in words (the longest of the 13 tasks' has 8)
PAD, UNKNOWN = 0, 1  # word ids below the vocabulary's


class DataError(ValueError):
    """The demo files cannot train this policy (a user's mistake, e.g. a missing camera)."""


def words(instruction: str) -> list[str]:
    return re.findall(r"[a-z]+", instruction.lower())


def vocabulary(instructions) -> tuple[str, ...]:
    """The sorted words of `instructions`: DP-Lang's learned embedding has one row per word."""
    return tuple(sorted({w for text in instructions for w in words(text)}))


def word_ids(instruction: str, vocab: tuple[str, ...]) -> np.ndarray:
    """(MAX_WORDS,) int64 ids (PAD after the end, UNKNOWN for a word not in `vocab`)."""
    index = {w: i + 2 for i, w in enumerate(vocab)}
    ids = [index.get(w, UNKNOWN) for w in words(instruction)][:MAX_WORDS]
    return np.array(ids + [PAD] * (MAX_WORDS - len(ids)), dtype=np.int64)


def collection_env(f: h5py.File) -> dict:
    """The gaze, IK-feedback and contact settings a demo file was collected with (its
    env_args); files from before they existed were collected without gaze, with IK from the
    measured joints and MuJoCo's default (soft) contacts."""
    try:
        kwargs = json.loads(f["data"].attrs["env_args"]).get("env_kwargs", {})
    except (KeyError, ValueError):
        kwargs = {}
    return {
        "gaze": bool(kwargs.get("gaze", False)),
        "ik_feedback": str(kwargs.get("ik_feedback", "measured")),
        "prop_contacts": str(kwargs.get("prop_contacts", "soft")),
    }


def resize_images(images: np.ndarray, size: int) -> np.ndarray:
    """(M, R, R, 3) uint8 -> (M, 3, S, S) uint8 (antialiased bilinear), in chunks."""
    out = np.empty((len(images), 3, size, size), dtype=np.uint8)
    for start in range(0, len(images), 256):
        x = torch.from_numpy(np.ascontiguousarray(images[start : start + 256]))
        x = x.permute(0, 3, 1, 2).float()
        if x.shape[-1] != size:
            x = F.interpolate(x, size=(size, size), mode="bilinear", antialias=True)
        out[start : start + 256] = x.round().clamp(0, 255).to(torch.uint8).numpy()
    return out


@dataclass
class PolicyDemos:
    """Every demo of a policy training set, frames at the model size (numpy)."""

    images: dict[str, np.ndarray]  # camera -> (F, 3, S, S) uint8, all demos' frames in a row
    state: np.ndarray  # (F, cfg.state_dim) float32
    actions: np.ndarray  # (A, ACTION_DIM) float32, all demos' actions in a row
    frame_start: np.ndarray  # (D,) first frame of each demo in `images` / `state`
    action_start: np.ndarray  # (D,) first action of each demo
    num_actions: np.ndarray  # (D,) T of each demo
    flow: np.ndarray  # (D, H, N, 2) float32 normalized
    point_is_ee: np.ndarray  # (D, N) bool
    goal: np.ndarray  # (D, 3, S, S) uint8
    instruction: list[str]  # (D,)
    image_px: int  # R, the side of the data's images [px]
    env: dict  # the env settings of the collection: {"gaze", "ik_feedback", "prop_contacts"}
    task: list[str]  # (D,)
    seed: np.ndarray  # (D,) int64

    def __len__(self) -> int:
        return len(self.task)

    @property
    def num_samples(self) -> int:
        return int(self.num_actions.sum())


def load_policy_demos(
    data_dir, cfg: PolicyConfig, split: str | None = None, extra_dirs=()
) -> PolicyDemos:
    """Every demo of `cfg.tasks` (all task files when empty) under `data_dir`; `split`: a
    `mask/` split (train, valid, test) or None for every demo. `extra_dirs`: more demo
    directories (e.g. recovery demos, faf_sim/data/recovery.py) whose every demo of those tasks
    joins the set, whatever `split`."""
    files = task_files(data_dir)
    tasks = cfg.tasks or tuple(files)
    missing = [t for t in tasks if t not in files]
    if missing:
        raise DataError(f"{data_dir} has no demo file for {missing}")
    extras = [task_files(d) for d in extra_dirs]
    size = cfg.model.image_size
    cols: dict[str, list] = {k: [] for k in ("state", "actions", "flow", "ee", "goal", "text")}
    images: dict[str, list] = {camera: [] for camera in cfg.model.cameras}
    task_of, seed_of, num_actions, sizes, envs = [], [], [], set(), {}
    for task in tasks:
        paths = [(files[task], split)] + [(e[task], None) for e in extras if task in e]
        for path, file_split in paths:
            with h5py.File(path, "r") as f, ExitStack() as stack:
                envs[str(path)] = collection_env(f)
                reader = None
                if cfg.privileged_object:  # closed however the file's loading ends
                    reader = stack.enter_context(closing(DemoObjectReader(task, envs[str(path)])))
                for g in _demo_groups(f, path, file_split):
                    _check_cameras(g, path, cfg)
                    for camera in cfg.model.cameras:
                        images[camera].append(resize_images(g[f"obs/{camera}_rgb"][()], size))
                    cond = _conditioning(g, cfg.horizon)
                    qpos = g["obs/qpos"][()]
                    frame = EpisodeFrame.from_qpos(cond["episode_qpos"])
                    state = robot_state(frame, qpos, g["obs/ee_pose"][()], g["obs/gripper"][()])
                    if reader is not None:  # the diagnostic's object position (privileged.py)
                        state = np.concatenate([state, demo_object_state(reader, g, frame)], -1)
                    cols["state"].append(state.astype(np.float32))
                    actions = encode_actions(frame, g["actions"][()]).astype(np.float32)
                    cols["actions"].append(actions)
                    R = float(g["obs/head_fixed_rgb"].shape[1])
                    sizes.add(int(R))
                    cols["flow"].append(to_normalized(cond["flow_px"].astype(np.float32), R))
                    cols["ee"].append(cond["point_is_ee"])
                    cols["goal"].append(resize_images(cond["goal_rgb"][None], size)[0])
                    cols["text"].append(str(g.attrs["instruction"]))
                    task_of.append(task)
                    seed_of.append(int(g.attrs["seed"]))
                    num_actions.append(len(actions))
    if not task_of:
        raise DataError(f"{data_dir} has no demos for tasks {list(tasks)}")
    if len(sizes) > 1:
        raise DataError(f"{data_dir} mixes image sizes {sorted(sizes)}: collect one size")
    if len({json.dumps(e, sort_keys=True) for e in envs.values()}) > 1:
        raise DataError(f"{data_dir} mixes env settings across files: {envs}")
    frames = np.array([len(s) for s in cols["state"]])
    counts = np.array(num_actions)
    return PolicyDemos(
        images={camera: np.concatenate(images[camera]) for camera in cfg.model.cameras},
        state=np.concatenate(cols["state"]),
        actions=np.concatenate(cols["actions"]),
        frame_start=np.concatenate([[0], np.cumsum(frames)[:-1]]).astype(np.int64),
        action_start=np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64),
        num_actions=counts.astype(np.int64),
        flow=np.stack(cols["flow"]),
        point_is_ee=np.stack(cols["ee"]),
        goal=np.stack(cols["goal"]),
        instruction=cols["text"],
        image_px=sizes.pop(),
        env=next(iter(envs.values())),
        task=task_of,
        seed=np.array(seed_of, dtype=np.int64),
    )


def _demo_groups(f: h5py.File, path, split: str | None) -> list[h5py.Group]:
    """The demo groups of one file in seed order, or those of its `mask/<split>`."""
    names = sorted(f["data"].keys(), key=demo_sort_key)
    if split is not None:
        if split not in f.get("mask", {}):
            raise DataError(f"{path} has no split {split!r} (mask/)")
        names = [n.decode() if isinstance(n, bytes) else str(n) for n in f["mask"][split]]
    return [f["data"][name] for name in names]


def _check_cameras(g: h5py.Group, path, cfg: PolicyConfig) -> None:
    """DataError for a demo without a policy camera or with images smaller than the policy's."""
    size = cfg.model.image_size
    for camera in cfg.model.cameras:
        key = f"obs/{camera}_rgb"
        if key not in g:
            raise DataError(
                f"{path} has no {key}: collect the policy's data with "
                f"--cameras head_fixed,{','.join(cfg.model.cameras)}"
            )
        side = g[key].shape[1]
        if side < size:  # refused before any image is resized, not upsampled
            raise DataError(
                f"{path}: its images are {side} px, smaller than the policy's "
                f"{size} px observations: collect with --image-size {size} or more, "
                f"or train with --image-size {side}"
            )


def _conditioning(g: h5py.Group, horizon: int) -> dict[str, np.ndarray]:
    """The conditioning of a demo's samples and the robot qpos at its episode's reset: a demo's
    own flow (its tracks at `horizon` frames from 0 to success), EE labels, G and frame 0; a
    recovery demo's `cond/` group instead, those of the episode whose state it starts from."""
    if "cond" in g:
        c = g["cond"]
        return {
            "flow_px": c["flow"][()],
            "point_is_ee": c["point_is_ee"][()].astype(bool),
            "goal_rgb": c["goal_rgb"][()],
            "episode_qpos": c["episode_qpos"][()],
        }
    success = int(g.attrs["success_step"])
    return {
        "flow_px": g["flow/tracks"][frame_indices(0, success, horizon)],
        "point_is_ee": g["flow/point_is_ee"][()].astype(bool),
        "goal_rgb": g["goal_rgb"][()],
        "episode_qpos": g["obs/qpos"][0],
    }


def demo_object_state(reader: DemoObjectReader, g: h5py.Group, frame: EpisodeFrame):
    """(T + 1, PRIVILEGED_DIM): the privileged object state at each frame of demo `g`."""
    states = g["states"][()]
    try:
        positions = reader.positions(int(g.attrs["seed"]), states)
    except DemoReplayError as err:
        raise DataError(str(err)) from None
    if positions is None:
        return np.zeros((len(states), PRIVILEGED_DIM))
    return object_state(frame, positions)


def demos_digest(demos: PolicyDemos) -> str:
    """SHA-256 (hex) of the tasks, seeds and arrays the policy is fed."""
    h = hashlib.sha256()
    h.update("\n".join(f"{t}:{s}" for t, s in zip(demos.task, demos.seed.tolist())).encode())
    arrays = [demos.images[c] for c in sorted(demos.images)]
    arrays += [demos.state, demos.actions, demos.num_actions, demos.flow, demos.point_is_ee]
    arrays += [demos.goal]
    for arr in arrays:
        h.update(np.ascontiguousarray(arr).tobytes())
    h.update("\n".join(demos.instruction).encode())
    return h.hexdigest()


def data_record(data_dir: str | Path, demos: PolicyDemos, extra_dirs=()) -> dict:
    """The training-data record of a policy run (agents/common/data_record.py), naming the
    extra demo directories where there are any."""
    record = make_record(data_dir, demos.task, demos.seed.tolist(), demos_digest(demos))
    if extra_dirs:
        record["extra_data_dirs"] = [str(Path(d).resolve()) for d in extra_dirs]
    return {**record, "steps": demos.num_samples}


def chunk_steps(demos: PolicyDemos, d: int, t, chunk: int) -> np.ndarray:
    """(..., chunk) indices into `demos.actions` of the chunks at steps t (an int or an array)
    of demo d: the demo's last action repeated past its end."""
    steps = np.asarray(t)[..., None] + np.arange(chunk)
    return int(demos.action_start[d]) + np.minimum(steps, int(demos.num_actions[d]) - 1)


def chunk_actions(demos: PolicyDemos, cfg: PolicyConfig, d: int, t) -> np.ndarray:
    """(..., chunk, ACTION_DIM) float32: the actions the policy learns to predict at steps t
    (an int or an array) of demo d, in `cfg.action_frame` (relative to the grasp site at
    frame t for "ee")."""
    actions = demos.actions[chunk_steps(demos, d, t, cfg.chunk)]
    if cfg.action_frame == "ee":
        ee = demos.state[int(demos.frame_start[d]) + np.asarray(t), :9]
        actions = to_ee_frame(ee, actions).astype(np.float32)
    return actions


def normalizer_actions(demos: PolicyDemos, cfg: PolicyConfig) -> np.ndarray:
    """(M, ACTION_DIM): the actions the action normalizer is fitted on. In the episode frame,
    every demo action once (runs from before `action_frame` are fitted so); relative to the
    EE, every action of every sample's chunk, since the same action differs chunk to chunk."""
    if cfg.action_frame == "episode":
        return demos.actions
    chunks = [
        chunk_actions(demos, cfg, d, np.arange(int(demos.num_actions[d])))
        for d in range(len(demos))
    ]
    return np.concatenate([c.reshape(-1, c.shape[-1]) for c in chunks])


class PolicyDataset(torch.utils.data.Dataset):
    """Torch view of `PolicyDemos`: one dict sample per control step of every demo.

    Keys: `<camera>` (3, S, S) float in [0, 1] for each policy camera, `state` (cfg.state_dim,),
    `actions` (C, ACTION_DIM) (raw: the model normalizes), and the conditioning: `flow`
    (H, N, 2) and `point_is_ee` (N,), `goal` (3, S, S), or `words` (MAX_WORDS,) int64.
    """

    def __init__(self, demos: PolicyDemos, cfg: PolicyConfig):
        self.demos, self.cfg = demos, cfg
        self.index = np.array(
            [(d, t) for d in range(len(demos)) for t in range(int(demos.num_actions[d]))],
            dtype=np.int64,
        )  # (samples, 2): demo, step
        self.words = np.stack([word_ids(text, cfg.vocabulary) for text in demos.instruction])

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, i: int) -> dict:
        d, t = (int(v) for v in self.index[i])
        demos, cfg = self.demos, self.cfg
        frame = int(demos.frame_start[d]) + t
        sample = {
            camera: torch.from_numpy(demos.images[camera][frame]).float() / 255.0
            for camera in cfg.model.cameras
        }
        sample["state"] = torch.from_numpy(demos.state[frame])
        sample["actions"] = torch.from_numpy(chunk_actions(demos, cfg, d, t))
        if cfg.cond == "flow":
            sample["flow"] = torch.from_numpy(demos.flow[d])
            sample["point_is_ee"] = torch.from_numpy(demos.point_is_ee[d])
        elif cfg.cond == "goal":
            sample["goal"] = torch.from_numpy(demos.goal[d]).float() / 255.0
        else:
            sample["words"] = torch.from_numpy(self.words[d])
        return sample
