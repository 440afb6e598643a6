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

    def segments_clearance(self, points: np.ndarray, blend: np.ndarray, index: np.ndarray,
                           limit: float) -> np.ndarray:
        """Optional (the clearance constraint needs it). ``(K,)``: the smallest clearance
        along segment ``i`` for each ``i`` in ``index`` (``inf`` or any value above
        ``limit`` when it exceeds ``limit``), in this checker's clearance units."""
        ...

    def project(self, points: np.ndarray, anchor: np.ndarray, targets: np.ndarray,
                fixed: bool, sweeps: int) -> None:
        """Optional. Push the segments of ``points`` ``(M, 2)`` in place to at least
        ``targets`` ``(M - 1,)`` (path units) from the obstacles, ``anchor`` ``(M, 2)`` being
        the points before the step, which meet the targets (end points stay when ``fixed``;
        ``sweeps`` passes of pushes): the clearance constraint inside the integration."""
        ...

    def repulsion_terms(self, points: np.ndarray, radius: float
                        ) -> tuple[np.ndarray, np.ndarray]:
        """Optional (``repulsion="sum"``; without it, the nearest obstacle). For points
        outside the obstacles, every obstacle closer than ``radius``: distance ``(N, K)``
        (``inf`` in unused slots) and the unit direction away from it ``(N, K, 2)``; eq. 9 is
        summed over them."""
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

    def repulsion_terms(self, points: np.ndarray, radius: float
                        ) -> tuple[np.ndarray, np.ndarray]:
        """Every obstacle square closer than ``radius`` (and not touching): distance
        ``(N, K)`` (``inf`` in unused slots) and unit direction away from it ``(N, K, 2)``,
        see :meth:`PathChecker.repulsion_terms`. The squares of the padded grid (the map and
        one ring of border cells) within ``ceil(radius)`` cells of the point's cell, in
        row-major ``(dy, dx)`` order (as the compiled loop adds them)."""
        p = np.asarray(points, float)
        padded = self.padded_occupancy()
        h, w = padded.shape
        local = p + 1.0
        cell = np.floor(local).astype(np.int64)
        reach = max(int(math.ceil(radius)), 1)
        offsets = [(ox, oy) for oy in range(-reach, reach + 1) for ox in range(-reach, reach + 1)]
        dist = np.full((len(p), len(offsets)), np.inf)
        direction = np.zeros((len(p), len(offsets), 2))
        for k, (ox, oy) in enumerate(offsets):
            sx, sy = cell[:, 0] + ox, cell[:, 1] + oy
            inside = (sx >= 0) & (sx < w) & (sy >= 0) & (sy < h)
            blocked = np.zeros(len(p), bool)
            blocked[inside] = padded[sy[inside], sx[inside]]
            near = np.stack([np.clip(local[:, 0], sx, sx + 1.0),
                             np.clip(local[:, 1], sy, sy + 1.0)], axis=1)
            away = local - near
            d2 = np.einsum("ij,ij->i", away, away)
            use = blocked & (d2 < radius * radius) & (d2 > 0)
            d = np.sqrt(d2[use])
            dist[use, k] = d
            direction[use, k] = away[use] / d[:, None]
        return dist, direction

    def segments_clearance(self, points: np.ndarray, blend: np.ndarray, index: np.ndarray,
                           limit: float) -> np.ndarray:
        """Exact distance (cells) from each segment ``points[i] -> points[i + 1]``, ``i`` in
        ``index``, to the obstacle squares (the border included when it is an obstacle);
        ``inf`` beyond ``limit``."""
        from .._kernels.rk4 import segment_clearances

        p = np.ascontiguousarray(points, float)
        index = np.asarray(index, np.intp)
        if len(index) == 0:
            return np.zeros(0)
        pairs = np.empty((2 * len(index), 2))
        pairs[0::2], pairs[1::2] = p[index], p[index + 1]
        lim = float(limit) if math.isfinite(limit) else float(self.grid.width + self.grid.height)
        d = segment_clearances(pairs, self.padded_occupancy(), bool(self.border_is_obstacle), lim)
        return d[0::2]

    def points_clearance_bound(self, points: np.ndarray) -> float:
        """The smallest exact distance (cells) of ``points`` to the obstacles: a segment
        between two of them is no farther, so it bounds the search of
        :meth:`segments_clearance` for the input's own clearance."""
        return float(self.field.distance(np.asarray(points, float)).min())

    def project(self, points: np.ndarray, anchor: np.ndarray, targets: np.ndarray,
                fixed: bool, sweeps: int) -> None:
        """The clearance constraint on the grid (the compiled loop's own projection, see
        :func:`improved_astar._kernels.rk4.project_clearance`), in place."""
        from .._kernels.rk4 import project_clearance

        project_clearance(points, np.ascontiguousarray(anchor, float),
                          self.padded_occupancy(), bool(self.border_is_obstacle),
                          np.ascontiguousarray(targets, float), bool(fixed), int(sweeps))

    def points_valid(self, points: np.ndarray) -> np.ndarray:
        d = self.field.distance(points, max_distance=self.margin + 1e-6)
        return d > self.margin + 1e-9

    def segments_valid(self, points: np.ndarray, blend: np.ndarray,
                       index: np.ndarray) -> np.ndarray:
        return segment_pairs_free(points[index], points[index + 1], self.grid, margin=self.margin,
                                  border_is_obstacle=self.border_is_obstacle)
