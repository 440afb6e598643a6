"""The package's exceptions: one base, so a caller (the CLI, a harness) can tell a user's bad
input from a bug.

Every error the library raises on purpose for bad input derives from
:class:`ImprovedAStarError`; anything else that escapes is a bug. The concrete classes also
derive from ``ValueError`` (they are about bad values), so ``except ValueError`` keeps
working::

    ImprovedAStarError
    +-- MapFormatError      a map or scenario file that cannot be read (file and line)
    +-- PlanningError       bad input to a planning or smoothing call
        +-- ParameterError  a parameter out of range or an unknown option (names it)
        +-- InvalidStart    the start is outside the map or in collision
        +-- InvalidGoal     the goal is outside the map or in collision

The harness adds ``ConfigError`` and ``ProblemError`` (:mod:`improved_astar.bench`) under the
same base.
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "ImprovedAStarError",
    "InvalidGoal",
    "InvalidStart",
    "MapFormatError",
    "ParameterError",
    "PlanningError",
]


class ImprovedAStarError(Exception):
    """Base of every error the package raises on purpose for bad input."""


class MapFormatError(ImprovedAStarError, ValueError):
    """A map or scenario file that cannot be read; the message names the file and line."""

    def __init__(self, path: str | Path, message: str, line: int | None = None):
        where = f"{path}:{line}" if line is not None else f"{path}"
        super().__init__(f"{where}: {message}")
        self.path = str(path)
        self.line = line


class PlanningError(ImprovedAStarError, ValueError):
    """Bad input to a planning or smoothing call: a parameter, the start or the goal."""


class ParameterError(PlanningError):
    """A parameter out of its range, of the wrong type, or an unknown option value; the
    message names the parameter."""


class InvalidStart(PlanningError):
    """The start is outside the map or in collision (OMPL: ``INVALID_START``)."""


class InvalidGoal(PlanningError):
    """The goal is outside the map or in collision (OMPL: ``INVALID_GOAL``)."""
