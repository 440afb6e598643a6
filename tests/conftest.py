"""Shared fixtures: the steering side's MovingAI data lives beside the repository."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
MOVINGAI = SHARED / "data" / "movingai"
PAPER_MAPS = REPO / "examples" / "maps"


@pytest.fixture(scope="session")
def movingai() -> Path:
    """Folder of the MovingAI sample; CI always has it, so there a missing copy fails."""
    if not MOVINGAI.is_dir():
        if os.environ.get("CI"):
            pytest.fail(f"MovingAI data not found at {MOVINGAI}")
        pytest.skip(f"MovingAI data not found at {MOVINGAI}")
    return MOVINGAI
