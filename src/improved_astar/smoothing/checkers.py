"""What the RK4 smoother asks of the world: the :class:`PathChecker` protocol, and
:class:`GridChecker`, a point robot on a :class:`~improved_astar.maps.GridMap` with exact
distances and exact continuous segment checks.

Any object with these methods works (the OMPL stage,
:class:`improved_astar.ompl.rk4_stage.SpaceInformationChecker`, is one). A checker whose
repulsion is a grid's exact distance field says so through ``repulsion_grid``, and the
integration then runs compiled.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from ..errors import ParameterError
from ..maps import GridMap
from .distance import DistanceField, segment_pairs_free

__all__ = ["GridChecker", "PathChecker"]


class PathChecker(Protocol):
    """What :func:`smooth_rk4` needs from the world, in the coordinates of the path."""

    def repulsion(self, points: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Distance ``(N,)`` to the nearest obstacle (``inf`` beyond ``radius``, 0 inside)
        and the unit direction ``(N, 2)`` away from it (out of it when inside)."""
        ...

    def points_valid(self, points: np.ndarray) -> np.ndarray:
        """``(N,)`` bool: each point (as a state) is valid."""
        ...

    def segments_valid(self, points: np.ndarray, blend: np.ndarray,
                       index: np.ndarray) -> np.ndarray:
        """``(K,)`` bool: segment ``points[i] -> points[i + 1]`` is valid for each ``i`` in
        ``index``, as a continuous motion. ``blend`` (N,) is each point's ``lam`` (1 =
        smoothed, 0 = the input's own state), for back ends whose states carry more than
        the position (SE2 yaw)."""
        ...

    @property
    def repulsion_grid(self) -> GridChecker | None:
        """Optional. The :class:`GridChecker` whose :meth:`repulsion` this checker's is, if
        any: the iterations then run as one compiled loop with that grid's repulsion inline.
        None (or no such attribute): the numpy reference calls :meth:`repulsion`."""
        ...


class GridChecker:
    """Point robot on a :class:`GridMap`, in map coordinates: exact distances and exact
    continuous segment checks (see :mod:`improved_astar.smoothing.distance`).

    ``margin`` (cells, >= 0): the clearance a valid path must keep (strictly more than it).
    """

    def __init__(self, grid: GridMap, *, margin: float = 0.0, border_is_obstacle: bool = True):
        if not (math.isfinite(margin) and margin >= 0):
            raise ParameterError(f"margin must be a finite number >= 0, got {margin}")
        self.grid = grid
        self.margin = float(margin)
        self.border_is_obstacle = border_is_obstacle
        self.field = DistanceField.of(grid, border_is_obstacle=border_is_obstacle)
        self._padded: np.ndarray | None = None

    @property
    def repulsion_grid(self) -> GridChecker | None:
        # a subclass with its own repulsion is not what the compiled loop computes
        return self if type(self).repulsion is GridChecker.repulsion else None

    def padded_occupancy(self) -> np.ndarray:
        """Occupancy ``[y, x]`` with one ring of border cells (blocked when the border is an
        obstacle): the compiled integration's view of the grid (map point p = padded p + 1)."""
        if self._padded is None:
            self._padded = np.ascontiguousarray(
                np.pad(self.grid.occupancy, 1, constant_values=self.border_is_obstacle), bool)
        return self._padded

    def repulsion(self, points: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        d, direction, _ = self.field.query(points, max_distance=radius)
        inside = d == 0
        if inside.any():  # a stage carried a point into an obstacle: push it out
            _, out = self.field.signed_distance(points[inside])
            direction[inside] = out
        return d, direction

    def points_valid(self, points: np.ndarray) -> np.ndarray:
        d = self.field.distance(points, max_distance=self.margin + 1e-6)
        return d > self.margin + 1e-9

    def segments_valid(self, points: np.ndarray, blend: np.ndarray,
                       index: np.ndarray) -> np.ndarray:
        return segment_pairs_free(points[index], points[index + 1], self.grid, margin=self.margin,
                                  border_is_obstacle=self.border_is_obstacle)
