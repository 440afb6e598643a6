"""Files shipped with the package: the paper's maps and the planner configurations.

They are copies of the repository's ``examples/maps`` and ``planners/`` (a test keeps them
identical), so the commands that need them work from any directory after a normal install.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["paper_maps_dir", "planners_dir"]


def _here() -> Path:
    return Path(str(resources.files(__name__)))


def paper_maps_dir() -> Path:
    """The paper's four 20 x 20 maps (map_server YAML + PGM) and ``paper.scen``."""
    return _here() / "maps"


def planners_dir() -> Path:
    """The planner configurations (``*.toml``) and their ``pipelines/``."""
    return _here() / "planners"
