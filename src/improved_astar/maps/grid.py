"""The occupancy grid, :class:`GridMap`, and its coordinate conventions.

Conventions (the same everywhere in the library):

* ``occupancy`` is a boolean array of shape ``(height, width)`` indexed ``[y, x]``:
  ``x`` is the column, ``y`` the row, exactly as MovingAI writes them, so a MovingAI map
  loads without transposition and its scenario coordinates index it directly.
* Cell ``(x, y)`` is the unit square ``[x, x+1) x [y, y+1)`` in *map coordinates*; its
  centre is ``(x + 0.5, y + 0.5)``.
* World coordinates (metres) are ``origin + R(yaw) @ (resolution * map_coordinates)``: the map
  frame is rotated by ``yaw`` about ``origin`` (map_server's ``origin: [x, y, yaw]``; ``yaw`` is
  0 for every format but a map_server YAML); the readers (:mod:`improved_astar.maps.readers`)
  say how each file format maps onto the grid.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

__all__ = ["MAX_WORLD_COORDINATE", "GridMap"]

#: Largest absolute world coordinate (metres) of a map corner: beyond it float64 resolves less
#: than 0.25 mm, and ``resolution * size`` could overflow (a YAML's ``resolution: 1e308``).
MAX_WORLD_COORDINATE = 1e12


@dataclass(frozen=True, eq=False)
class GridMap:
    """An occupancy grid with a resolution and a pose in the world.

    Parameters
    ----------
    occupancy
        Boolean (or numeric: nonzero = obstacle) array, shape ``(height, width)``, indexed
        ``[y, x]``; ``True`` = obstacle.
    resolution
        Side of one cell in metres (> 0).
    origin
        World coordinates ``(x, y)`` of map point ``(0, 0)``, the outer corner of cell ``(0, 0)``.
    name
        Free-form label (the file stem when loaded from disk).
    yaw
        Rotation of the map frame in the world, radians, about ``origin`` (map_server's
        ``origin[2]``); only world coordinates (:meth:`to_world`, :meth:`to_map`) depend on it.
    cost
        map_server's occupancy value per cell, ``int8`` ``(height, width)`` indexed like
        ``occupancy``: -1 unknown, 0 free, 100 occupied and, in ``mode: scale``, 1-99 for the
        shades between the thresholds. Set by the image readers (None for other maps); read
        it for a cost-aware search, ``occupancy`` stays the binary map the planners use.

    Every corner of the map must lie within :data:`MAX_WORLD_COORDINATE` of the world origin.
    """

    occupancy: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    name: str = ""
    yaw: float = 0.0
    cost: np.ndarray | None = None

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupancy)
        if occ.ndim != 2 or occ.shape[0] < 1 or occ.shape[1] < 1:
            raise ParameterError(f"occupancy must be a non-empty 2-D array, got shape {occ.shape}")
        if occ.dtype != np.bool_:
            # a string array compares unequal to 0 everywhere: an all-obstacle map, silently
            if occ.dtype.kind not in "iuf":
                raise ParameterError("occupancy must be a boolean, integer or float array, got "
                                     f"dtype {occ.dtype}")
            if occ.dtype.kind == "f" and not np.all(np.isfinite(occ)):
                raise ParameterError("occupancy contains NaN or infinite values")
            occ = occ != 0
        occ = np.ascontiguousarray(occ)
        occ.setflags(write=False)
        res = _real(self.resolution, "resolution")
        if not (math.isfinite(res) and res > 0):
            raise ParameterError("resolution must be a positive finite number, got "
                                 f"{self.resolution}")
        try:
            ox, oy = (_real(v, "origin") for v in self.origin)
        except (TypeError, ValueError):
            raise ParameterError(f"origin must be an (x, y) pair of numbers, got "
                                 f"{self.origin!r}") from None
        yaw = _real(self.yaw, "yaw")
        if not (math.isfinite(ox) and math.isfinite(oy) and math.isfinite(yaw)):
            raise ParameterError(f"origin and yaw must be finite, got {self.origin}, {self.yaw}")
        reach = max(abs(ox), abs(oy)) + res * math.hypot(*occ.shape)
        if not reach <= MAX_WORLD_COORDINATE:
            raise ParameterError(
                f"resolution {res:g} and origin ({ox:g}, {oy:g}) put a corner of the "
                f"{occ.shape[1]} x {occ.shape[0]} map {reach:.3g} m from the world origin; "
                f"the limit is {MAX_WORLD_COORDINATE:g} m")
        object.__setattr__(self, "occupancy", occ)
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "origin", (ox, oy))
        object.__setattr__(self, "yaw", yaw)
        if self.cost is not None:
            object.__setattr__(self, "cost", _cost_array(self.cost, occ.shape))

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
        """Map coordinates ``(N, 2)`` -> world coordinates ``(N, 2)`` in metres (rotated by
        ``yaw`` about ``origin``)."""
        p = self.resolution * np.asarray(points, dtype=float)
        if self.yaw:
            c, s = math.cos(self.yaw), math.sin(self.yaw)
            p = p @ np.array([[c, s], [-s, c]])  # row vectors: p R^T
        return np.asarray(self.origin) + p

    def to_map(self, points: np.ndarray) -> np.ndarray:
        """World coordinates ``(N, 2)`` in metres -> map coordinates ``(N, 2)``."""
        p = np.asarray(points, dtype=float) - np.asarray(self.origin)
        if self.yaw:
            c, s = math.cos(self.yaw), math.sin(self.yaw)
            p = p @ np.array([[c, -s], [s, c]])  # row vectors: p R
        return p / self.resolution

    def unrotated(self) -> GridMap:
        """The same grid with ``yaw = 0``: world coordinates in the map's own axes (for
        components whose world frame must be axis-aligned with the cells, such as the OMPL
        layer's state-space bounds). Map coordinates, and so every path in cells, are the
        same as this grid's."""
        if not self.yaw:
            return self
        return GridMap(self.occupancy, self.resolution, self.origin, self.name, 0.0, self.cost)

    def check_unrotated(self, user: str) -> None:
        """Raise :class:`~improved_astar.errors.ParameterError` if ``yaw != 0``, for ``user``:
        a component that describes the map in world coordinates with axis-aligned boxes and
        bounds (the OMPL layer: state-space bounds, FCL boxes, validity by cell index)."""
        if self.yaw:
            raise ParameterError(
                f"{user} needs a map whose axes are the world's, but this map's origin yaw is "
                f"{self.yaw:g} rad: pass grid.unrotated() (the same cells, world axes along "
                "the map's) and turn its results into world coordinates with this grid's "
                "to_world")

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


def _real(value, name: str) -> float:
    """``value`` as a float; a bool (``True`` is 1 to ``float``) or a string is refused."""
    if isinstance(value, bool | np.bool_ | str | bytes):
        raise ParameterError(f"{name} must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int beyond float64
        raise ParameterError(f"{name} must be a finite number, got {value!r}") from None


def _cost_array(cost, shape: tuple[int, int]) -> np.ndarray:
    c = np.asarray(cost)
    if c.shape != shape or c.dtype.kind not in "iu":
        raise ParameterError(f"cost must be an integer array of shape {shape}, got "
                             f"{c.dtype} {c.shape}")
    if c.size and (c.min() < -1 or c.max() > 100):
        raise ParameterError("cost values must be -1 (unknown) or 0-100")
    c = np.ascontiguousarray(c, dtype=np.int8)
    c.setflags(write=False)
    return c
