"""The occupancy grid, :class:`GridMap`, and its coordinate conventions.

Conventions (the same everywhere in the library):

* ``occupancy`` is a boolean array of shape ``(height, width)`` indexed ``[y, x]``:
  ``x`` is the column, ``y`` the row, exactly as MovingAI writes them, so a MovingAI map
  loads without transposition and its scenario coordinates index it directly.
* Cell ``(x, y)`` is the unit square ``[x, x+1) x [y, y+1)`` in *map coordinates*; its
  centre is ``(x + 0.5, y + 0.5)``.
* World coordinates (metres) are ``origin + resolution * map_coordinates``; the readers
  (:mod:`improved_astar.maps.readers`) say how each file format maps onto the grid.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

__all__ = ["GridMap"]


@dataclass(frozen=True, eq=False)
class GridMap:
    """An occupancy grid with a resolution and an origin.

    Parameters
    ----------
    occupancy
        Boolean array, shape ``(height, width)``, indexed ``[y, x]``; ``True`` = obstacle.
    resolution
        Side of one cell in metres (> 0).
    origin
        World coordinates ``(x, y)`` of map point ``(0, 0)``, the outer corner of cell ``(0, 0)``.
    name
        Free-form label (the file stem when loaded from disk).
    """

    occupancy: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    name: str = ""

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupancy)
        if occ.ndim != 2 or occ.shape[0] < 1 or occ.shape[1] < 1:
            raise ParameterError(f"occupancy must be a non-empty 2-D array, got shape {occ.shape}")
        if occ.dtype != np.bool_:
            if np.issubdtype(occ.dtype, np.floating) and not np.all(np.isfinite(occ)):
                raise ParameterError("occupancy contains NaN or infinite values")
            occ = occ != 0
        occ = np.ascontiguousarray(occ)
        occ.setflags(write=False)
        res = float(self.resolution)
        if not (math.isfinite(res) and res > 0):
            raise ParameterError("resolution must be a positive finite number, got "
                                 f"{self.resolution}")
        ox, oy = (float(v) for v in self.origin)
        if not (math.isfinite(ox) and math.isfinite(oy)):
            raise ParameterError(f"origin must be finite, got {self.origin}")
        object.__setattr__(self, "occupancy", occ)
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", (ox, oy))

    # -- shape -----------------------------------------------------------------------------
    @property
    def height(self) -> int:
        return int(self.occupancy.shape[0])

    @property
    def width(self) -> int:
        return int(self.occupancy.shape[1])

    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)``, as numpy."""
        return self.height, self.width

    @property
    def free(self) -> np.ndarray:
        """Boolean ``(height, width)`` array, ``True`` where the cell is free."""
        return ~self.occupancy

    @property
    def obstacle_ratio(self) -> float:
        return float(self.occupancy.mean())

    def in_bounds(self, x: int, y: int) -> bool:
        return 0 <= x < self.width and 0 <= y < self.height

    def is_free(self, x: int, y: int) -> bool:
        """True when cell ``(x, y)`` is inside the map and not an obstacle."""
        return self.in_bounds(x, y) and not bool(self.occupancy[y, x])

    # -- coordinates -----------------------------------------------------------------------
    def to_world(self, points: np.ndarray) -> np.ndarray:
        """Map coordinates ``(N, 2)`` -> world coordinates ``(N, 2)`` in metres."""
        p = np.asarray(points, dtype=float)
        return np.asarray(self.origin) + self.resolution * p

    def to_map(self, points: np.ndarray) -> np.ndarray:
        """World coordinates ``(N, 2)`` in metres -> map coordinates ``(N, 2)``."""
        p = np.asarray(points, dtype=float)
        return (p - np.asarray(self.origin)) / self.resolution

    def cell_centers(self, cells: np.ndarray) -> np.ndarray:
        """Integer cells ``(N, 2)`` of ``(x, y)`` -> their centres in map coordinates."""
        return np.asarray(cells, dtype=float) + 0.5

    # -- construction ----------------------------------------------------------------------
    @classmethod
    def from_polygons(
        cls,
        polygons: Iterable,
        width: int,
        height: int,
        *,
        resolution: float = 1.0,
        origin: tuple[float, float] = (0.0, 0.0),
        name: str = "",
    ) -> GridMap:
        """Rasterise shapely polygons given in world coordinates.

        A cell is an obstacle when a polygon overlaps its square with positive area: a
        polygon that only touches a cell's edge does not block it. This is conservative
        for collision (any cell a polygon enters is blocked).
        """
        import shapely

        if width < 1 or height < 1:
            raise ParameterError(f"width and height must be >= 1, got {width} x {height}")
        probe = cls(np.zeros((height, width), bool), resolution, origin, name)
        occ = np.zeros((height, width), dtype=bool)
        geoms = list(polygons)
        for geom in geoms:
            if not isinstance(geom, shapely.Geometry) or geom.is_empty:
                raise ParameterError(f"expected a non-empty shapely geometry, got {geom!r}")
            bx0, by0, bx1, by1 = probe.to_map(np.reshape(geom.bounds, (2, 2))).ravel()
            x0, y0 = max(int(math.floor(bx0)), 0), max(int(math.floor(by0)), 0)
            x1, y1 = min(int(math.ceil(bx1)), width), min(int(math.ceil(by1)), height)
            if x0 >= x1 or y0 >= y1:
                continue
            xs, ys = np.meshgrid(np.arange(x0, x1), np.arange(y0, y1))
            corners = probe.to_world(np.stack([xs.ravel(), ys.ravel()], axis=1))
            r = probe.resolution
            cells = shapely.box(corners[:, 0], corners[:, 1], corners[:, 0] + r, corners[:, 1] + r)
            hit = shapely.intersection(cells, geom)
            blocked = shapely.area(hit) > 1e-12 * r * r
            occ[ys.ravel()[blocked], xs.ravel()[blocked]] = True
        return cls(occ, resolution, origin, name)
