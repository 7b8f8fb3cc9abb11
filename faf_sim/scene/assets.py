"""The one resolver for asset files: works from a checkout and from an installed wheel."""

from __future__ import annotations

import importlib.resources
from pathlib import Path


def asset_path(*parts: str) -> Path:
    """Path of a file under `assets/`, e.g. `asset_path("hsr", "scene.xml")`."""
    root = Path(str(importlib.resources.files("faf_sim.assets")))
    path = root.joinpath(*parts)
    if not path.exists():
        raise FileNotFoundError(f"asset {'/'.join(parts)!r} not found under {root}")
    return path
