"""The collection config (a frozen dataclass) and the `env_args` record stored in each file."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from typing import Any

from faf_sim.robot import constants as C
from faf_sim.tracking.episode import RecordConfig
from faf_sim.tracking.tracker import TrackConfig


@dataclass(frozen=True)
class CollectConfig:
    """How demos are collected and stored.

    record: what each episode records (image size, cameras, grid, post-success steps).
    compression: HDF5 filter of the image datasets ("gzip", "lzf" or "none").
    compression_level: gzip level 0-9.
    valid_fraction, test_fraction: split sizes; the highest seeds go to test, the ones before
        them to valid (at least one each once a file has 3 demos).
    max_attempts_factor: give up on a task after this many attempts per demo asked for.
    gaze, ik_feedback, prop_contacts: the env's head gaze control, IK feedback and light props'
        contacts (faf_sim.envs.base_env); `gaze=False, ik_feedback="measured",
        prop_contacts="soft"` collects with the physics of the flow studies.
    """

    record: RecordConfig = field(default_factory=RecordConfig)
    compression: str = "gzip"
    compression_level: int = 4
    valid_fraction: float = 0.1
    test_fraction: float = 0.1
    max_attempts_factor: float = 3.0
    gaze: bool = True
    ik_feedback: str = "split"
    prop_contacts: str = "firm"

    def __post_init__(self):
        if self.compression not in ("gzip", "lzf", "none"):
            raise ValueError(f"compression {self.compression!r} not in gzip, lzf, none")

    def to_json(self) -> str:
        return json.dumps(dataclasses.asdict(self), sort_keys=True)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> CollectConfig:
        d = {"prop_contacts": "soft", **d}  # files from before the option had soft contacts
        rec = dict(d["record"])
        rec["track"] = TrackConfig(**rec["track"])
        rec["cameras"] = tuple(rec["cameras"])
        return cls(**{**d, "record": RecordConfig(**rec)})


def env_kwargs(config: CollectConfig) -> dict[str, Any]:
    """Constructor kwargs of the env that collects (it renders nothing itself)."""
    return {
        "obs_mode": "state",
        "image_size": config.record.image_size,
        "gaze": config.gaze,
        "ik_feedback": config.ik_feedback,
        "prop_contacts": config.prop_contacts,
    }


def make_env_args(task: str, env_id: str, config: CollectConfig) -> dict[str, Any]:
    """The `data.attrs["env_args"]` record (robomimic's keys plus faf-sim's)."""
    import faf_sim

    return {
        "env_name": env_id,
        "type": "faf_sim",
        "task": task,
        "env_kwargs": env_kwargs(config),
        "image_size": config.record.image_size,
        "camera": C.FIXED_CAMERA,
        "cameras": list(config.record.cameras),
        "grid_size": config.record.track.grid_size,
        "faf_sim_version": faf_sim.__version__,
        "config": dataclasses.asdict(config),
    }
