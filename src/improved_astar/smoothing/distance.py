"""Exact obstacle distances and exact continuous path checks on a :class:`GridMap`.

Geometry (map coordinates, 1 unit = 1 cell; multiply by ``grid.resolution`` for metres):

* An obstacle cell ``(x, y)`` is the *closed* unit square ``[x, x+1] x [y, y+1]``. Free space
  is the open complement of the union of those squares, so a point on an obstacle's edge or
  corner is in collision (distance 0). Treating the boundary as blocked makes the check
  symmetric (the half-open cell convention would let a path slide along one side of a wall
  but not the other) and conservative.
* The map border counts as an obstacle by default (``border_is_obstacle=True``): everything
  outside ``[0, W] x [0, H]`` is blocked, so clearance also measures the distance to the map
  edge. Why: planners never leave the map, a smoothed path must not either, and on a real map
  the unknown outside is not safe. Pass ``border_is_obstacle=False`` for maps that are a
  window onto open space (then the outside is free and only occupied cells count).

Exactness: the nearest point of a union of closed squares, seen from a point ``p`` outside
it, is either a *convex corner* of the union (a lattice point touching exactly one obstacle
cell, or two diagonal ones) or the foot of a perpendicular onto an edge, in which case the
edge lies in ``p``'s own row (vertical edges) or column (horizontal edges). So the distance
is the minimum of three exact queries, all vectorised: a k-d tree over the convex corners,
and per-row / per-column "nearest obstacle on either side" tables. No approximation, no
centre-to-centre distance, no loop over obstacle cells.
"""

from __future__ import annotations

import math
import weakref

import numpy as np
from scipy.ndimage import binary_dilation, distance_transform_edt
from scipy.spatial import cKDTree

from ..errors import ParameterError
from ..maps import GridMap

__all__ = [
    "DistanceField",
    "distance_to_obstacles",
    "path_is_free",
    "segment_pairs_free",
    "segments_free",
]

# Distances within this of the margin count as touching (collision): float round-off on a
# segment through an obstacle corner must never turn a touch into a pass.
_TOUCH_EPS = 1e-9


_NEIGHBOUR_DY = np.repeat([-1, 0, 1], 3)[None, :]
_NEIGHBOUR_DX = np.tile([-1, 0, 1], 3)[None, :]
_NEIGHBOUR_OFFSETS = np.stack([_NEIGHBOUR_DX[0], _NEIGHBOUR_DY[0]], axis=1)  # (9, 2) (dx, dy)


class _SquareUnion:
    """Distances from points to the union of closed unit squares ``mask[y, x]`` (local coords)."""

    def __init__(self, mask: np.ndarray):
        h, w = mask.shape
        self.mask = mask
        self.h, self.w = h, w
        cols = np.arange(w)
        rows = np.arange(h)[:, None]
        # Nearest obstacle column at or left of / at or right of each cell, per row.
        self.left = np.maximum.accumulate(np.where(mask, cols, -1), axis=1).astype(np.int32)
        self.right = np.minimum.accumulate(np.where(mask, cols, w)[:, ::-1], axis=1)[:, ::-1]
        self.right = self.right.astype(np.int32)
        # Nearest obstacle row at or below / at or above each cell, per column.
        self.down = np.maximum.accumulate(np.where(mask, rows, -1), axis=0).astype(np.int32)
        self.up = np.minimum.accumulate(np.where(mask, rows, h)[::-1], axis=0)[::-1]
        self.up = self.up.astype(np.int32)
        # Convex corners of the union: lattice points touching one cell or two diagonal cells.
        m = np.pad(mask, 1)
        a, b = m[:-1, :-1], m[:-1, 1:]  # cells below-left / below-right of lattice (i, j)
        c, d = m[1:, :-1], m[1:, 1:]    # cells above-left / above-right
        count = a.astype(np.int8) + b + c + d
        convex = (count == 1) | ((count == 2) & ((a & d) | (b & c)))
        jy, ix = np.nonzero(convex)
        self.corners = np.stack([ix, jy], axis=1).astype(float)
        self.tree = cKDTree(self.corners) if len(self.corners) else None

    def query(self, p: np.ndarray, max_distance: float) -> tuple[np.ndarray, np.ndarray]:
        """Distance (N,) and nearest union point (N, 2) for points ``p`` (N, 2), local coords.

        Exact where the distance is <= ``max_distance``; ``inf`` (nearest = NaN) beyond.
        Points inside the union get 0 and themselves as nearest point.
        """
        n = len(p)
        best = np.full(n, np.inf)
        near = np.full((n, 2), np.nan)
        if not self.mask.any():
            return best, near
        px, py = p[:, 0], p[:, 1]
        fx, fy = np.floor(px), np.floor(py)
        cx = np.clip(fx, 0, self.w - 1).astype(np.intp)
        cy = np.clip(fy, 0, self.h - 1).astype(np.intp)

        def consider(dist: np.ndarray, nx: np.ndarray, ny: np.ndarray, ok: np.ndarray) -> None:
            better = ok & (dist < best)
            best[better] = dist[better]
            near[better, 0] = nx[better]
            near[better, 1] = ny[better]

        # Vertical edges: perpendicular foot in the point's own row (valid rows only).
        row_ok = (fy >= 0) & (fy < self.h)
        for col in (self.left[cy, cx], self.right[cy, cx]):
            has = row_ok & (col >= 0) & (col < self.w)
            nx = np.clip(px, col, col + 1.0)
            consider(np.abs(px - nx), nx, py, has)
        # Horizontal edges: perpendicular foot in the point's own column.
        col_ok = (fx >= 0) & (fx < self.w)
        for row in (self.down[cy, cx], self.up[cy, cx]):
            has = col_ok & (row >= 0) & (row < self.h)
            ny = np.clip(py, row, row + 1.0)
            consider(np.abs(py - ny), px, ny, has)
        # Convex corners.
        if self.tree is not None:
            bound = max_distance * (1 + 1e-12) + 1e-12 if math.isfinite(max_distance) else np.inf
            dist, idx = self.tree.query(p, distance_upper_bound=bound)
            hit = np.isfinite(dist)
            safe = np.where(hit, idx, 0)
            consider(dist, self.corners[safe, 0], self.corners[safe, 1], hit)
        # Inside a cell of the union: distance 0 (points on its boundary already got 0 above).
        inside = row_ok & col_ok
        inside[inside] = self.mask[cy[inside], cx[inside]]
        best[inside] = 0.0
        near[inside] = p[inside]
        far = best > max_distance
        best[far] = np.inf
        near[far] = np.nan
        return best, near


class DistanceField:
    """Exact Euclidean distance from points to the obstacles of a grid, and the way out.

    Build once per map (cost O(H W) plus a k-d tree over the obstacle corners), then query
    any number of points. Use :meth:`of` to share one field per map.

    Parameters
    ----------
    grid
        The occupancy grid.
    border_is_obstacle
        Whether everything outside ``[0, W] x [0, H]`` is blocked (default, see module doc).
    """

    _cache: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

    def __init__(self, grid: GridMap, *, border_is_obstacle: bool = True):
        self.grid = grid
        self.border_is_obstacle = bool(border_is_obstacle)
        # One ring of padding cells holds the border (blocked or free); local = map + 1.
        padded = np.pad(grid.occupancy, 1, constant_values=self.border_is_obstacle)
        self._obstacle_union: _SquareUnion | None = None  # built on first general query
        self._free_mask = ~padded
        self._free: _SquareUnion | None = None  # built on first signed query
        self._lower_bound: np.ndarray | None = None  # built on first bounded general query
        # For queries closer than one cell only the 3 x 3 cells around a point can matter.
        self._padded_flat = padded.ravel()
        self._near_any_flat = binary_dilation(padded, np.ones((3, 3), bool)).ravel()
        self._padded = padded

    def _lower(self) -> np.ndarray:
        """Cheap lower bound per padded cell, to skip exact queries beyond ``max_distance``:
        d(p) >= |centre(q) - centre(c)| - sqrt(2) for p in cell q, c the nearest obstacle."""
        if self._lower_bound is None:
            if self._padded.any():
                centre_edt = distance_transform_edt(~self._padded)
                self._lower_bound = (centre_edt - math.sqrt(2.0)).astype(np.float32)
            else:
                self._lower_bound = np.full(self._padded.shape, np.inf, np.float32)
        return self._lower_bound

    def _obstacles(self) -> _SquareUnion:
        # Lazy: queries closer than a cell (the smoother's) never need the corner k-d tree.
        if self._obstacle_union is None:
            self._obstacle_union = _SquareUnion(self._padded)
        return self._obstacle_union

    @classmethod
    def of(cls, grid: GridMap, *, border_is_obstacle: bool = True) -> DistanceField:
        """The shared field of ``grid`` (built on first use, freed with the grid)."""
        per_grid = cls._cache.setdefault(grid, {})
        if border_is_obstacle not in per_grid:
            per_grid[border_is_obstacle] = cls(grid, border_is_obstacle=border_is_obstacle)
        return per_grid[border_is_obstacle]

    def _outside(self, p: np.ndarray) -> np.ndarray:
        """Points beyond the padding ring that count as blocked (border is an obstacle)."""
        if not self.border_is_obstacle:
            return np.zeros(len(p), bool)
        w, h = self.grid.width, self.grid.height
        return (p[:, 0] < 0) | (p[:, 0] > w) | (p[:, 1] < 0) | (p[:, 1] > h)

    def query(
        self, points: np.ndarray, max_distance: float = np.inf
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Distance, direction away from the nearest obstacle, and that nearest obstacle point.

        Parameters
        ----------
        points
            ``(N, 2)`` map coordinates (any values; outside the map see ``border_is_obstacle``).
        max_distance
            Only distances up to this are needed; larger ones come back as ``inf`` (faster).

        Returns
        -------
        distance
            ``(N,)`` exact distance in map units to the nearest obstacle square; 0 inside or on
            an obstacle; ``inf`` if none within ``max_distance``.
        direction
            ``(N, 2)`` unit vector from the nearest obstacle point towards the query point;
            zero where the distance is 0 or ``inf``.
        nearest
            ``(N, 2)`` the nearest obstacle point (NaN where the distance is ``inf``).
        """
        p = _as_points(points)
        local = p + 1.0
        if max_distance < 1.0:
            d, near = self._query_near(local, max_distance)
        elif math.isfinite(max_distance):
            # Exact work only where the cheap bound says the distance may be <= max_distance.
            lower = self._lower()
            h, w = lower.shape
            cx, cy = np.floor(local[:, 0]), np.floor(local[:, 1])
            inside = (cx >= 0) & (cx < w) & (cy >= 0) & (cy < h)
            maybe = ~inside
            maybe[inside] = (lower[cy[inside].astype(np.intp), cx[inside].astype(np.intp)]
                             <= max_distance)
            d = np.full(len(p), np.inf)
            near = np.full((len(p), 2), np.nan)
            if maybe.any():
                d[maybe], near[maybe] = self._obstacles().query(local[maybe], max_distance)
        else:
            d, near = self._obstacles().query(local, max_distance)
        near = near - 1.0
        outside = self._outside(p)
        d[outside] = 0.0
        near[outside] = p[outside]
        direction = np.zeros_like(p)
        ok = np.isfinite(d) & (d > 0)
        direction[ok] = (p[ok] - near[ok]) / d[ok, None]
        return d, direction, near

    def _query_near(self, local: np.ndarray, max_distance: float):
        """:meth:`_SquareUnion.query` for ``max_distance < 1``, padded coordinates.

        A square outside the 3 x 3 cells around a point's cell is at least one cell away,
        so the nearest of those nine (at most) obstacle squares is exact below 1. (The hot
        path of the smoother's repulsion: few, large array operations.)
        """
        n = len(local)
        d = np.full(n, np.inf)
        near = np.full((n, 2), np.nan)
        h, w = self._padded.shape
        corner = np.floor(local)
        cell = corner.astype(np.intp)
        inside = (cell[:, 0] >= 1) & (cell[:, 0] < w - 1) & (cell[:, 1] >= 1) & (cell[:, 1] < h - 1)
        if not inside.all():  # beyond the ring: the general query
            rest = np.flatnonzero(~inside)
            d[rest], near[rest] = self._obstacles().query(local[rest], max_distance)
            cell[rest] = 1  # a harmless in-range cell; these points are masked out below
        flat = cell[:, 1] * w + cell[:, 0]
        idx = np.flatnonzero(self._near_any_flat[flat] & inside)
        if len(idx) == 0:
            return d, near
        frac = local[idx] - corner[idx]  # (K, 2) position inside the cell, in [0, 1)
        # Squared gap to the neighbour square at offset -1, 0, +1 along each axis; the nine
        # neighbours in row-major order (oy, ox), blocked ones only.
        gaps = np.stack([frac, np.zeros_like(frac), 1.0 - frac], axis=2) ** 2  # (K, 2, 3)
        d2 = (gaps[:, 1, :, None] + gaps[:, 0, None, :]).reshape(-1, 9)
        blocked = self._padded_flat[flat[idx, None] + (_NEIGHBOUR_DY * w + _NEIGHBOUR_DX)]
        d2 = np.where(blocked, d2, np.inf)
        best = np.argmin(d2, axis=1)
        dist2 = np.take_along_axis(d2, best[:, None], axis=1)[:, 0]
        ok = dist2 <= max_distance * max_distance
        idx, best = idx[ok], best[ok]
        square = cell[idx] + _NEIGHBOUR_OFFSETS[best]
        d[idx] = np.sqrt(dist2[ok])
        near[idx] = np.clip(local[idx], square, square + 1.0)
        return d, near

    def distance(self, points: np.ndarray, max_distance: float = np.inf) -> np.ndarray:
        """``(N,)`` exact distance (map units) from each point to the nearest obstacle square."""
        return self.query(points, max_distance)[0]

    def signed_distance(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance (N,) and outward unit direction (N, 2).

        Positive in free space (the distance to obstacles), negative inside obstacles (minus
        the distance to the nearest free point), 0 on obstacle boundaries. The direction
        points away from the obstacle in both cases (inside: towards the nearest free point);
        zero where undefined. ``-inf`` inside when the map has no free cell at all.
        """
        p = _as_points(points)
        d, direction, _ = self.query(p)
        inside = d == 0
        if inside.any():
            if self._free is None:
                self._free = _SquareUnion(self._free_mask)
            depth, exit_point = self._free.query(p[inside] + 1.0, np.inf)
            exit_point = exit_point - 1.0
            d[inside] = -depth
            dirs = np.zeros((int(inside.sum()), 2))
            ok = np.isfinite(depth) & (depth > 0)
            dirs[ok] = (exit_point[ok] - p[inside][ok]) / depth[ok, None]
            direction[inside] = dirs
        return d, direction


def distance_to_obstacles(
    grid: GridMap, points: np.ndarray, *, border_is_obstacle: bool = True
) -> np.ndarray:
    """``(N,)`` exact distance in map units from points ``(N, 2)`` to the nearest obstacle.

    Shorthand for ``DistanceField.of(grid, border_is_obstacle=...).distance(points)``.
    """
    return DistanceField.of(grid, border_is_obstacle=border_is_obstacle).distance(points)


# -- continuous path checks ---------------------------------------------------------------
def segments_free(
    path: np.ndarray,
    grid: GridMap,
    *,
    margin: float = 0.0,
    border_is_obstacle: bool = True,
) -> np.ndarray:
    """Exact check of each segment of a polyline against the closed obstacle squares.

    Segment ``i`` (from ``path[i]`` to ``path[i+1]``) is free when its distance to every
    obstacle square is greater than ``margin`` (map units, >= 0): a point robot with that
    clearance. Touching an obstacle (distance exactly ``margin``, within 1e-9) is a
    collision.

    How: candidate cells are all cells within Chebyshev distance ``floor(margin + 1.5)`` of
    points placed along each segment at most one cell apart (this provably contains every
    square closer than ``margin``); the test is then an exact segment-to-square distance on
    the obstacle candidates. Not sampling: the samples only enumerate candidates.

    Returns a boolean array of shape ``(N-1,)`` (empty for fewer than two points).
    """
    p = _as_points(path)
    if len(p) < 2:
        _check_margin(margin)
        return np.zeros(0, bool)
    return segment_pairs_free(p[:-1], p[1:], grid, margin=margin,
                              border_is_obstacle=border_is_obstacle)


def segment_pairs_free(
    a: np.ndarray,
    b: np.ndarray,
    grid: GridMap,
    *,
    margin: float = 0.0,
    border_is_obstacle: bool = True,
) -> np.ndarray:
    """:func:`segments_free` for independent segments ``a[i] -> b[i]`` (both ``(K, 2)``)."""
    _check_margin(margin)
    a, b = _as_points(a), _as_points(b)
    if a.shape != b.shape:
        raise ParameterError(f"a and b must have the same shape, got {a.shape} and {b.shape}")
    n_seg = len(a)
    if n_seg == 0:
        return np.zeros(0, bool)
    # Candidate enumeration: samples <= 1 cell apart in both axes along every segment.
    cheb = np.max(np.abs(b - a), axis=1)
    n_samples = np.maximum(np.ceil(cheb), 1).astype(np.intp) + 1
    seg_of_sample = np.repeat(np.arange(n_seg), n_samples)
    starts = np.cumsum(n_samples) - n_samples
    t = (np.arange(len(seg_of_sample)) - starts[seg_of_sample]) / (n_samples[seg_of_sample] - 1)
    samples = a[seg_of_sample] + t[:, None] * (b - a)[seg_of_sample]
    cells = np.floor(samples).astype(np.int64)
    reach = int(math.floor(margin + 1.5))
    offs = np.arange(-reach, reach + 1)
    ox, oy = np.meshgrid(offs, offs)
    cx = (cells[:, 0, None] + ox.ravel()[None, :]).ravel()
    cy = (cells[:, 1, None] + oy.ravel()[None, :]).ravel()
    blocked = _cells_blocked(grid, cx, cy, border_is_obstacle)
    # Only blocked candidates need the exact test (duplicates are harmless).
    cand_seg = np.repeat(seg_of_sample, ox.size)[blocked]
    cx, cy = cx[blocked], cy[blocked]
    dist = _segment_box_distance(a[cand_seg], b[cand_seg], cx.astype(float), cy.astype(float))
    hit = dist <= margin + _TOUCH_EPS
    free = np.ones(n_seg, bool)
    free[cand_seg[hit]] = False
    return free


def _check_margin(margin: float) -> None:
    if not (math.isfinite(margin) and margin >= 0):
        raise ParameterError(f"margin must be a finite number >= 0, got {margin}")


def path_is_free(
    path: np.ndarray,
    grid: GridMap,
    *,
    margin: float = 0.0,
    border_is_obstacle: bool = True,
) -> bool:
    """True when the whole polyline (a single point included) stays farther than ``margin``
    from every obstacle square, checked exactly (see :func:`segments_free`)."""
    p = _as_points(path)
    if len(p) == 0:
        raise ParameterError("path is empty")
    if len(p) == 1:
        d = DistanceField.of(grid, border_is_obstacle=border_is_obstacle).distance(p)
        return bool(d[0] > margin + _TOUCH_EPS)
    return bool(segments_free(p, grid, margin=margin, border_is_obstacle=border_is_obstacle).all())


def _cells_blocked(grid: GridMap, cx: np.ndarray, cy: np.ndarray, border: bool) -> np.ndarray:
    inside = (cx >= 0) & (cx < grid.width) & (cy >= 0) & (cy < grid.height)
    out = np.full(len(cx), border)
    out[inside] = grid.occupancy[cy[inside], cx[inside]]
    return out


def _segment_box_distance(a: np.ndarray, b: np.ndarray, x0: np.ndarray, y0: np.ndarray):
    """Distance between segments ``a->b`` (K, 2) and closed unit boxes at ``(x0, y0)`` (K,)."""
    lo = np.stack([x0, y0], axis=1)
    hi = lo + 1.0
    d = b - a
    # Liang-Barsky clip of the segment against the closed box: intersecting -> distance 0.
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (lo - a) / d
        t2 = (hi - a) / d
    tmin = np.where(d != 0, np.minimum(t1, t2), -np.inf)
    tmax = np.where(d != 0, np.maximum(t1, t2), np.inf)
    parallel_out = (d == 0) & ((a < lo) | (a > hi))
    enter = np.maximum(tmin.max(axis=1), 0.0)
    leave = np.minimum(tmax.min(axis=1), 1.0)
    intersects = (enter <= leave) & ~parallel_out.any(axis=1)
    # Disjoint convex sets in 2-D: the closest pair involves a vertex of one of them.
    def point_box(q):
        return np.linalg.norm(q - np.clip(q, lo, hi), axis=1)

    best = np.minimum(point_box(a), point_box(b))
    dd = np.einsum("ij,ij->i", d, d)
    for corner in (lo, hi, np.stack([x0 + 1, y0], axis=1), np.stack([x0, y0 + 1], axis=1)):
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(dd > 0, np.einsum("ij,ij->i", corner - a, d) / dd, 0.0)
        s = np.clip(s, 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(a + s[:, None] * d - corner, axis=1))
    return np.where(intersects, 0.0, best)


def _as_points(points: np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim == 1 and p.shape == (2,):
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != 2:
        raise ParameterError(f"points must have shape (N, 2), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ParameterError("points contain NaN or infinite coordinates")
    return p
