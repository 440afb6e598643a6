"""A set-up OMPL ``SpaceInformation`` for a grid map: its space, a validity checker and a
state validity checking resolution that sees cell-sized obstacles (OMPL's default, 1 % of the
space's extent, steps over them)."""

from __future__ import annotations

import math
from collections.abc import Callable

from ompl import base as ob

from ..errors import ParameterError
from ..maps import GridMap
from .spaces import make_space
from .validity import GridValidityChecker

__all__ = ["DEFAULT_CHECK_STEP", "DEFAULT_YAW_STEP", "make_space_information"]

#: Default distance between two validity checks along a motion, in cells (a quarter cell,
#: so a motion cannot step over a one-cell obstacle).
DEFAULT_CHECK_STEP = 0.25
#: Default yaw change between two validity checks along an SE2 motion, in radians (a robot
#: corner 2.5 cells from its centre moves a quarter cell).
DEFAULT_YAW_STEP = math.pi / 32



def make_space_information(
    grid: GridMap,
    checker: Callable[[ob.SpaceInformation], ob.StateValidityChecker] | None = None,
    *,
    kind: str = "se2",
    check_step: float = DEFAULT_CHECK_STEP,
    yaw_step: float = DEFAULT_YAW_STEP,
) -> ob.SpaceInformation:
    """A set-up ``SpaceInformation`` over :func:`make_space` ``(grid, kind)``.

    Parameters
    ----------
    grid
        The map; it sets the bounds and, with ``checker=None``, the obstacles.
    checker
        Factory ``si -> StateValidityChecker`` (e.g.
        ``lambda si: FCLValidityChecker(si, world, footprint)``); ``None`` uses
        :class:`~improved_astar.ompl.validity.GridValidityChecker` (point robot on the
        grid's cells).
    check_step
        Largest translation between two validity checks along a motion, in cells
        (``grid.resolution`` metres each).
    yaw_step
        SE2 only: largest yaw change between two checks, in radians. OMPL applies one
        resolution *fraction* to every subspace, so the translation's fraction alone would
        check a 45-degree turn in place ~1400 times on a 1000 x 1000 map; the SO2 subspace
        gets its own fraction instead. (The number of checks of a motion is the larger of
        the two subspaces' counts.)

    To change the resolution later, set it and call ``si.getStateSpace().setup()``: the
    segment length is only recomputed in ``setup()``.
    """
    if not (math.isfinite(check_step) and check_step > 0):
        raise ParameterError(f"check_step must be a positive number of cells, got {check_step}")
    if not (math.isfinite(yaw_step) and yaw_step > 0):
        raise ParameterError(f"yaw_step must be a positive angle in radians, got {yaw_step}")
    space = make_space(grid, kind)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(
        GridValidityChecker(si, grid) if checker is None else checker(si)
    )
    xy_extent = math.hypot(grid.width, grid.height) * grid.resolution
    si.setStateValidityCheckingResolution(min(1.0, check_step * grid.resolution / xy_extent))
    if kind == "se2":
        space.getSubspace(0).setLongestValidSegmentFraction(
            min(1.0, check_step * grid.resolution / xy_extent))
        space.getSubspace(1).setLongestValidSegmentFraction(min(1.0, yaw_step / math.pi))
    si.setup()
    return si
