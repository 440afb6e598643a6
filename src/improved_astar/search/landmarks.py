"""Landmarks: a per-map differential heuristic for repeated basic A* queries.

A landmark l is a free cell whose exact path length ``d(l, c)`` to every cell c is stored. By
the triangle inequality ``|d(l, u) - d(l, t)| <= d(u, t)``, so the largest such difference
over the landmarks is a consistent lower bound on the distance from u to the goal t (Goldberg
& Harrelson 2005, "ALT"; Sturtevant et al. 2009, "differential heuristics"). On maps where the
true distance is well above the octile one - random obstacles make paths ~13 % longer - it
cuts the expansions of ``plan(method="astar")`` by orders of magnitude; the result is still
the exact optimum.

Building costs one Dijkstra over the whole map per landmark and ``8 * count`` bytes per cell
of memory, so it pays only for maps that are queried repeatedly.
``plan(..., heuristic="landmarks")`` builds them on first use and keeps them with the map.

Placement is farthest-first: the first landmark is the free cell farthest from the map centre
(straight line), each next one the free cell farthest from all chosen so far (in path length,
on the component of the first). Landmarks on the rim of the map bound well for most queries.
"""

from __future__ import annotations

import time
import weakref
from dataclasses import dataclass

import numpy as np

from .._enum import choice
from .._kernels.dijkstra import distance_field
from ..errors import ParameterError
from ..maps import GridMap
from .options import Diagonal
from .padded import PAD, cells_of, flat_index, padded_free

__all__ = ["DEFAULT_COUNT", "Landmarks", "landmarks_for"]

#: Landmarks per map (8 * count bytes per cell).
DEFAULT_COUNT = 4


@dataclass(frozen=True, eq=False)
class Landmarks:
    """Landmark cells and their distance fields on one map.

    Attributes
    ----------
    cells
        ``(L, 2)`` int64 landmark cells ``(x, y)``.
    distances
        ``(L, (H + 2P) * (W + 2P))`` float64: path length from each landmark to every cell of
        the padded, flattened grid (:mod:`.padded`), in cells; inf
        where unreachable or blocked.
    corner_cutting
        The diagonal rule the distances were computed under.
    build_seconds
        Wall time of :meth:`build`.
    """

    cells: np.ndarray
    distances: np.ndarray
    corner_cutting: bool
    build_seconds: float
    _wp: int

    @classmethod
    def build(cls, grid: GridMap, count: int = DEFAULT_COUNT, *,
              diagonal: Diagonal | str = Diagonal.NO_CORNER_CUTTING) -> Landmarks:
        """Place ``count`` landmarks farthest-first on ``grid`` and compute their distances."""
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
            raise ParameterError(f"landmark count must be an integer >= 1, got {count!r}")
        cut = choice(Diagonal, diagonal, "diagonal") is Diagonal.CORNER_CUTTING
        free = np.ascontiguousarray(padded_free(grid)).ravel()
        wp = grid.width + 2 * PAD
        open_cells = np.flatnonzero(free)
        if len(open_cells) == 0:
            raise ParameterError("the map has no free cell to place a landmark on")
        t0 = time.perf_counter()
        # the first landmark: the free cell farthest (straight line) from the map centre
        cx, cy = grid.width / 2 + PAD, grid.height / 2 + PAD
        pick = int(open_cells[np.argmax((open_cells % wp - cx) ** 2 +
                                        (open_cells // wp - cy) ** 2)])
        chosen, fields = [], []
        nearest = np.full(free.shape, np.inf)  # path length to the nearest chosen landmark
        while True:
            field = distance_field(free, wp, pick, cut)
            chosen.append(pick)
            fields.append(field)
            np.minimum(nearest, field, out=nearest)
            if len(fields) == count:
                break
            # the next: the reachable cell farthest (path length) from all chosen so far
            reach = np.where(np.isfinite(nearest), nearest, -1.0)
            pick = int(np.argmax(reach))
            if reach[pick] <= 0.0:
                break  # every reachable cell is a landmark already
        flat = np.array(chosen, np.int64)
        cells = cells_of(flat, wp)
        distances = np.ascontiguousarray(np.stack(fields))
        distances.setflags(write=False)
        return cls(cells, distances, cut, time.perf_counter() - t0, wp)

    def bound(self, a: tuple[int, int], b: tuple[int, int]) -> float:
        """Lower bound on the path length between cells ``a`` and ``b`` (inf when the
        landmarks prove b unreachable from a)."""
        ia = flat_index(a[0], a[1], self._wp)
        ib = flat_index(b[0], b[1], self._wp)
        with np.errstate(invalid="ignore"):
            diff = np.abs(self.distances[:, ia] - self.distances[:, ib])
        diff = diff[~np.isnan(diff)]
        return float(diff.max() * (1.0 - 1e-12)) if len(diff) else 0.0

    def goal_distances(self, goal_flat: int) -> np.ndarray:
        """``(L,)`` distances from each landmark to padded flat cell ``goal_flat``."""
        return np.ascontiguousarray(self.distances[:, goal_flat])


_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def landmarks_for(grid: GridMap, count: int = DEFAULT_COUNT, *,
                  diagonal: Diagonal | str = Diagonal.NO_CORNER_CUTTING) -> Landmarks:
    """The map's landmarks, built on first use and kept while ``grid`` lives."""
    per_map = _CACHE.setdefault(grid, {})
    key = (int(count), choice(Diagonal, diagonal, "diagonal"))
    if key not in per_map:
        per_map[key] = Landmarks.build(grid, count, diagonal=diagonal)
    return per_map[key]
