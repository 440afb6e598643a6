"""Path metrics: the columns of every table the project prints, in one registry
(:data:`METRICS`) that the CLI, the benchmark harness's database and reports all read.

All functions take a path as an ``(N, 2)`` float array of points in map coordinates (1 unit =
1 cell; multiply lengths by ``grid.resolution`` for metres) and treat it as the polyline
through those points. Consecutive duplicate points are ignored everywhere.

Definitions
-----------
length
    Sum of segment lengths (map units).
nodes
    Number of points N of the path as given (for a grid path: its cells).
key waypoints
    The path with every point dropped that lies on the straight line through its neighbours
    (collinear steps merged) and with duplicates removed; start and goal always kept.
inflection points
    Interior key waypoints: the places where the direction of motion changes by more than
    ``angle_tol`` (the paper's "inflection points" of a grid path). On a densely sampled
    smooth curve nearly every vertex turns, so compare smoothed paths by:
curvature sign changes
    How often the path switches between turning left and turning right, ignoring turns
    below ``angle_tol`` (default 1e-3 rad): the inflection points of a curve in the
    differential-geometry sense, comparable between grid paths and smoothed curves.
turning angles
    At each interior vertex, the absolute angle between the incoming and the outgoing
    segment, in radians in ``[0, pi]``; total and maximum turning are their sum and maximum.
curvature
    Discrete curvature at a vertex: its turning angle divided by the mean length of its two
    segments (1/map units). For a polyline this depends on the sampling (a sharp corner has
    curvature turn/segment); compare paths sampled alike.
clearance
    Distance (map units) from the path, as a continuous curve, to the nearest obstacle
    square (see :mod:`improved_astar.smoothing.distance`). The map border does not count: paths that
    start in a corner cell would otherwise all score 0.5. ``min_clearance`` is its minimum
    along the path, ``mean_clearance`` its mean over arc length (how far from the obstacles
    the path runs on average; a path that passes one corner closely but otherwise keeps
    away scores low on the first and high on the second).
smoothness
    Total turning divided by length (radians per map unit): the mean absolute curvature. It
    is zero for a straight line, does not change when collinear points are inserted or a
    segment is subdivided, so unlike OMPL's ``PathGeometric.smoothness()`` it does not grow
    with the number of waypoints. Lower is smoother.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .maps import GridMap

__all__ = [
    "METRICS",
    "Metric",
    "curvature_sign_changes",
    "curvatures",
    "inflection_points",
    "key_waypoints",
    "max_curvature",
    "max_turning",
    "mean_clearance",
    "metric",
    "min_clearance",
    "path_length",
    "path_metrics",
    "smoothness",
    "total_turning",
    "turning_angles",
]

_ANGLE_TOL = 1e-9  # radians: below this a vertex counts as straight (float round-off only)


def _points(path) -> np.ndarray:
    p = np.asarray(path, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ParameterError(f"a path must be an (N, 2) array, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ParameterError("path contains NaN or infinite coordinates")
    if len(p) > 1:
        keep = np.ones(len(p), bool)
        keep[1:] = np.any(np.diff(p, axis=0) != 0, axis=1)
        p = p[keep]
    return p


def path_length(path) -> float:
    """Sum of segment lengths, map units."""
    p = _points(path)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


def turning_angles(path) -> np.ndarray:
    """``(max(N - 2, 0),)`` absolute turning angle at each interior vertex, radians."""
    p = _points(path)
    if len(p) < 3:
        return np.zeros(0)
    d = np.diff(p, axis=0)
    a, b = d[:-1], d[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = np.einsum("ij,ij->i", a, b)
    return np.abs(np.arctan2(cross, dot))


def key_waypoints(path, angle_tol: float = _ANGLE_TOL) -> np.ndarray:
    """``(M, 2)``: start, every vertex turning by more than ``angle_tol`` radians, goal."""
    p = _points(path)
    if len(p) < 3:
        return p.copy()
    turns = turning_angles(p)
    keep = np.concatenate([[True], turns > angle_tol, [True]])
    return p[keep]


def inflection_points(path, angle_tol: float = _ANGLE_TOL) -> int:
    """Number of direction changes: vertices turning by more than ``angle_tol`` radians."""
    return int(np.count_nonzero(turning_angles(path) > angle_tol))


def curvature_sign_changes(path, angle_tol: float = 1e-3) -> int:
    """Number of switches between left and right turns (turns below ``angle_tol`` rad
    ignored)."""
    p = _points(path)
    if len(p) < 3:
        return 0
    d = np.diff(p, axis=0)
    cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    side = np.sign(cross)[turning_angles(p) > angle_tol]
    return int(np.count_nonzero(side[1:] != side[:-1]))


def total_turning(path) -> float:
    """Sum of turning angles, radians."""
    return float(turning_angles(path).sum())


def max_turning(path) -> float:
    """Largest turning angle, radians (0 for fewer than three distinct points)."""
    t = turning_angles(path)
    return float(t.max()) if len(t) else 0.0


def curvatures(path) -> np.ndarray:
    """Discrete curvature at each interior vertex, 1/map units (see module docstring)."""
    p = _points(path)
    if len(p) < 3:
        return np.zeros(0)
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    return turning_angles(p) / (0.5 * (seg[:-1] + seg[1:]))


def max_curvature(path) -> float:
    """Largest discrete curvature, 1/map units."""
    c = curvatures(path)
    return float(c.max()) if len(c) else 0.0


def smoothness(path) -> float:
    """Total turning / length, radians per map unit (0 for a straight line)."""
    length = path_length(path)
    return total_turning(path) / length if length > 0 else 0.0


def min_clearance(path, grid: GridMap, *, spacing: float = 0.01) -> float:
    """Smallest distance from the polyline to an obstacle square (inf on an empty map).

    The polyline is sampled every ``spacing`` map units (vertices always included); since
    distance is 1-Lipschitz, the result exceeds the exact minimum by at most
    ``spacing / 2``. 0 when the path touches or enters an obstacle.
    """
    from .smoothing.distance import DistanceField

    p = _points(path)
    if spacing <= 0 or not math.isfinite(spacing):
        raise ParameterError(f"spacing must be a positive number, got {spacing}")
    samples = resample(p, spacing)
    return float(DistanceField.of(grid, border_is_obstacle=False).distance(samples).min())


def mean_clearance(path, grid: GridMap, *, spacing: float = 0.01) -> float:
    """Mean distance from the polyline to the obstacle squares over its arc length (inf on
    an empty map; the distance at the point for a single point).

    The polyline is sampled every ``spacing`` map units (vertices included) and the distance
    integrated with the trapezoidal rule, whose error is below ``spacing / 2`` (distance is
    1-Lipschitz). The map border does not count, as for :func:`min_clearance`.
    """
    from .smoothing.distance import DistanceField

    p = _points(path)
    if spacing <= 0 or not math.isfinite(spacing):
        raise ParameterError(f"spacing must be a positive number, got {spacing}")
    samples = resample(p, spacing)
    d = DistanceField.of(grid, border_is_obstacle=False).distance(samples)
    if len(samples) < 2 or not np.all(np.isfinite(d)):
        return float(d.mean()) if np.all(np.isfinite(d)) else math.inf
    step = np.linalg.norm(np.diff(samples, axis=0), axis=1)
    return float(np.sum(0.5 * (d[1:] + d[:-1]) * step) / step.sum())


def resample(path, spacing: float) -> np.ndarray:
    """Points along the polyline at most ``spacing`` apart, every vertex included."""
    p = _points(path)
    if len(p) < 2:
        return p.copy()
    pieces = [p[:1]]
    for a, b in zip(p[:-1], p[1:]):
        n = max(int(math.ceil(np.linalg.norm(b - a) / spacing)), 1)
        t = np.arange(1, n + 1)[:, None] / n
        pieces.append(a + t * (b - a))
    return np.concatenate(pieces)


# -- the registry ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Metric:
    """One column of every table: ``name`` (dict key, CSV field, database column suffix),
    ``function`` of ``(path (N, 2), grid or None)``, ``label`` and ``unit`` (the heading is
    ``label (unit)``), ``short`` (a terminal table's heading), ``sql_type`` in OMPL's log
    (REAL or INTEGER), ``digits`` shown in tables, and whether it needs the grid."""

    name: str
    function: Callable[[np.ndarray, GridMap | None], float]
    label: str
    unit: str
    short: str
    sql_type: str
    digits: int
    needs_grid: bool = False

    @property
    def heading(self) -> str:
        return f"{self.label} ({self.unit})" if self.unit else self.label

    def format(self, value) -> str:
        """``value`` as a table shows it ("-" when missing or NaN)."""
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return "-"
        return f"{value:.{self.digits}f}"


def _count(fn: Callable) -> Callable[[np.ndarray, GridMap | None], int]:
    return lambda path, grid: int(fn(path))


def _of_path(fn: Callable) -> Callable[[np.ndarray, GridMap | None], float]:
    return lambda path, grid: float(fn(path))


#: Every path metric, in table order (see the module docstring for the definitions).
METRICS: tuple[Metric, ...] = (
    Metric("length", _of_path(path_length), "length", "cells", "length", "REAL", 2),
    Metric("nodes", lambda path, grid: len(path), "nodes", "", "nodes", "INTEGER", 0),
    Metric("key_waypoints", lambda path, grid: len(key_waypoints(path)), "key waypoints", "",
           "key pts", "INTEGER", 0),
    Metric("inflection_points", _count(inflection_points), "inflection points", "", "inflect",
           "INTEGER", 0),
    Metric("curvature_sign_changes", _count(curvature_sign_changes), "sign changes", "",
           "sign chg", "INTEGER", 0),
    Metric("total_turning", _of_path(total_turning), "total turning", "rad", "turn[rad]", "REAL",
           2),
    Metric("max_turning", _of_path(max_turning), "max turning", "rad", "max turn", "REAL", 2),
    Metric("max_curvature", _of_path(max_curvature), "max curvature", "1/cell", "max curv",
           "REAL", 2),
    Metric("min_clearance", lambda path, grid: min_clearance(path, grid), "min clearance",
           "cells", "clearance", "REAL", 2, needs_grid=True),
    Metric("mean_clearance", lambda path, grid: mean_clearance(path, grid), "mean clearance",
           "cells", "mean clr", "REAL", 2, needs_grid=True),
    Metric("smoothness", _of_path(smoothness), "smoothness", "rad/cell", "smooth", "REAL", 3),
)
_BY_NAME = {m.name: m for m in METRICS}


def metric(name: str) -> Metric:
    """The registered metric called ``name`` (``KeyError`` listing the names otherwise)."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise KeyError(f"no metric {name!r}; metrics: {', '.join(_BY_NAME)}") from None


def path_metrics(path, grid: GridMap | None = None) -> dict[str, float]:
    """Every metric of :data:`METRICS` of ``path`` ``(N, 2)`` (map coordinates) in one dict,
    keyed by name; ``min_clearance`` only when ``grid`` is given (NaN for an empty path).

    Examples
    --------
    >>> m = path_metrics([[0, 0], [1, 0], [1, 1]])
    >>> m["length"], m["inflection_points"], round(m["total_turning"], 4)
    (2.0, 1, 1.5708)
    """
    raw = np.asarray(path, dtype=float)
    _points(raw)  # validates
    out: dict[str, float] = {}
    for m in METRICS:
        if m.needs_grid:
            if grid is None:
                continue
            out[m.name] = m.function(raw, grid) if len(raw) else math.nan
        else:
            out[m.name] = m.function(raw, grid)
    return out
