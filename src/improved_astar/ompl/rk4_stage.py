"""The RK4 smoother as an OMPL path-simplifier stage: :class:`RK4Smoother` smooths an
``og.PathGeometric`` in place, like ``og.PathSimplifier``'s stages, with validity from the
space information (so a robot footprint counts) through :class:`SpaceInformationChecker`.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .._enum import choice
from ..errors import ParameterError
from ..maps import GridMap
from ..smoothing.checkers import GridChecker
from ..smoothing.rk4 import (
    InvalidInput,
    RK4Params,
    RK4Report,
    as_params,
    resample_path,
    smooth_resampled,
)
from .spaces import array_to_path, path_to_array, set_state, space_kind
from .validity import FCLValidityChecker, GridValidityChecker

__all__ = ["RK4Smoother", "SpaceInformationChecker"]


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


class _ShapelyRepulsion:
    """Exact 2-D nearest-obstacle distance and direction in a polygon world (world units)."""

    def __init__(self, world):
        import shapely

        shapes = [shapely.box(*b) for b in world.boxes] + list(world.polygons)
        if world.bounds is not None:  # the walls outside the bounds, as in the FCL world
            (x0, y0), (x1, y1) = world.bounds
            t = max(x1 - x0, y1 - y0)
            shapes += [shapely.box(x0 - t, y0 - t, x1 + t, y0),
                       shapely.box(x0 - t, y1, x1 + t, y1 + t),
                       shapely.box(x0 - t, y0, x0, y1), shapely.box(x1, y0, x1 + t, y1)]
        self._shapely = shapely
        self._shapes = np.array(shapes, dtype=object)
        self._tree = shapely.STRtree(self._shapes) if shapes else None

    def __call__(self, points: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        shp = self._shapely
        n = len(points)
        d = np.full(n, np.inf)
        direction = np.zeros((n, 2))
        if self._tree is None or n == 0:
            return d, direction
        geoms = shp.points(points)
        (qi, si), dist = self._tree.query_nearest(geoms, max_distance=radius, return_distance=True,
                                                 all_matches=False)
        if len(qi) == 0:
            return d, direction
        d[qi] = dist
        outside = dist > 0
        q_out, s_out = qi[outside], si[outside]
        lines = shp.shortest_line(geoms[q_out], self._shapes[s_out])
        near = shp.get_coordinates(lines).reshape(-1, 2, 2)[:, 1]
        direction[q_out] = (points[q_out] - near) / dist[outside, None]
        q_in, s_in = qi[~outside], si[~outside]
        if len(q_in):  # inside an obstacle: towards its nearest boundary point
            lines = shp.shortest_line(geoms[q_in], shp.boundary(self._shapes[s_in]))
            exit_point = shp.get_coordinates(lines).reshape(-1, 2, 2)[:, 1]
            vec = exit_point - points[q_in]
            norm = np.linalg.norm(vec, axis=1)
            ok = norm > 0
            direction[q_in[ok]] = vec[ok] / norm[ok, None]
        return d, direction


class SpaceInformationChecker:
    """A :class:`~improved_astar.smoothing.checkers.PathChecker` backed by an OMPL
    ``SpaceInformation``: validity is the space
    information's own (its validity checker, so a robot footprint counts, and the bounds),
    checked along every segment at ``check_step``; repulsion comes from ``grid`` (exact
    distance field) or ``world`` (a polygon :class:`~improved_astar.ompl.collision.CollisionWorld`,
    exact 2-D distances), measured from the robot's reference point.

    Coordinates: the smoother's frame is ``grid``'s map coordinates (cells) when a grid is
    known (``grid`` or ``world.grid``), else world coordinates (metres); ``to_world`` maps it.

    For SE2 every interior state's yaw follows the path tangent (central difference),
    blended with the input's yaw by the repair's ``lam``; the end states keep their yaw.
    Motions are sampled with SE2 interpolation (straight in x, y; shortest arc in yaw), the
    same as OMPL's, at ``check_step`` (in the smoother's frame, default 0.05 cells or a fifth
    of the space information's own motion-check step without a grid).

    Clearance (metres, what the clearance constraint of :func:`smooth_rk4` keeps): an
    :class:`~improved_astar.ompl.validity.FCLValidityChecker`'s ``clearance(state)``, the
    footprint's distance to the obstacles, at every ``check_step`` sample of a segment;
    with a :class:`~improved_astar.ompl.validity.GridValidityChecker` (a point robot) and a
    grid, the exact distance of the segment to the obstacle squares. Any other checker
    gives none (``clearance_source`` is None), and the constraint is off. Sampled, a
    segment's clearance between two samples can be lower by at most half the distance a
    footprint point moves between them: ``check_step / 2`` (times the resolution) plus, for
    SE2, the rotation times the footprint's circumscribed radius over 2.

    The integration's projection works on the reference point's distance on ``grid``: a
    target of ``c`` metres for the footprint becomes ``(c + R) / resolution`` cells for the
    point, ``R`` the footprint's circumscribed radius, capped by the input's own point
    distance there (so the input meets it); the repair then checks the footprint itself.
    Without a grid (a polygon ``world`` alone) there is no projection, and the repair alone
    keeps the clearance (pulling stretches back toward the input).
    """

    def __init__(self, si, *, grid: GridMap | None = None, world=None,
                 check_step: float | None = None):
        self.si = si
        self.se2 = space_kind(si) == "se2"
        if grid is None and world is not None:
            grid = world.grid
        self.grid = grid
        if grid is not None:
            grid.check_unrotated("SpaceInformationChecker")  # world = origin + scale * map
            self.scale = grid.resolution
            self.origin = np.asarray(grid.origin, float)
            self.grid_checker: GridChecker | None = GridChecker(grid)
            self._repel = self.grid_checker.repulsion
        else:
            self.scale = 1.0
            self.origin = np.zeros(2)
            self.grid_checker = None
            self._repel = _ShapelyRepulsion(world) if world is not None else None
        if check_step is None:
            if grid is not None:
                check_step = 0.05
            else:
                space = si.getStateSpace()
                check_step = si.getStateValidityCheckingResolution() * space.getMaximumExtent() / 5
        if not (math.isfinite(check_step) and check_step > 0):
            raise ParameterError(f"check_step must be a positive number, got {check_step}")
        self.check_step = float(check_step)
        self.input_yaw: np.ndarray | None = None  # (M,) yaw of the resampled input (SE2)
        checker = si.getStateValidityChecker()
        self.reach = 0.0  # the footprint's circumscribed radius (metres)
        if isinstance(checker, FCLValidityChecker):
            self.clearance_source: str | None = "footprint"
            self._state_clearance = checker.clearance
            self.reach = float(checker.footprint.circumscribed_radius)
        elif isinstance(checker, GridValidityChecker) and self.grid_checker is not None:
            self.clearance_source = "grid"
        else:
            self.clearance_source = None
        if self.clearance_source is None:
            self.segments_clearance = None  # no clearance: the constraint is off
        if self.clearance_source != "grid":
            self.points_clearance_bound = None  # a footprint's clearance is not the point's
        if self.repulsion_grid is None:
            self.project = None
            self.frame_targets = None
            self.repulsion_terms = None

    def repulsion_terms(self, points: np.ndarray, radius: float
                        ) -> tuple[np.ndarray, np.ndarray]:
        """The obstacle squares of ``grid`` closer than ``radius`` (see
        :meth:`~improved_astar.smoothing.checkers.GridChecker.repulsion_terms`)."""
        return self.grid_checker.repulsion_terms(points, radius)

    def project(self, points: np.ndarray, anchor: np.ndarray, targets: np.ndarray,
                fixed: bool, sweeps: int) -> None:
        """The clearance constraint of the integration, on ``grid`` (cells)."""
        self.grid_checker.project(points, anchor, targets, fixed, sweeps)

    def frame_targets(self, p0: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Clearance targets (metres) as the reference point's distance targets (cells) for
        :meth:`project`: ``(c + R) / resolution``, capped by the input's own distance."""
        wanted = np.where(targets > 0, (targets + self.reach) / self.scale, 0.0)
        own = self.grid_checker.segments_clearance(p0, None, np.arange(len(p0) - 1),
                                                   float(wanted.max()))
        return np.minimum(wanted, own)

    def points_clearance_bound(self, points: np.ndarray) -> float:
        """For a point robot on a grid: the smallest distance (metres) of ``points`` to the
        obstacles (bounds the segments' clearance, see
        :meth:`~improved_astar.smoothing.checkers.GridChecker.points_clearance_bound`)."""
        return self.scale * self.grid_checker.points_clearance_bound(points)

    def segments_clearance(self, points: np.ndarray, blend: np.ndarray, index: np.ndarray,
                           limit: float) -> np.ndarray:
        """``(K,)`` clearance (metres) of each segment ``i`` in ``index``: the smallest
        footprint clearance over its ``check_step`` samples, or (point robot on a grid) the
        exact segment distance."""
        index = np.asarray(index, dtype=np.intp)
        if self.clearance_source == "grid":
            return self.scale * self.grid_checker.segments_clearance(points, blend, index,
                                                                     limit / self.scale)
        out = np.full(len(index), np.inf)
        if len(index) == 0:
            return out
        yaw = self.yaws(points, blend) if self.se2 else np.zeros(len(points))
        state = self.si.allocState()  # owned by Python: never si.freeState() it (double free)
        for k, (xy, th) in enumerate(self._samples(points, yaw, index)):
            best = math.inf
            for (x, y), a in zip(xy.tolist(), th.tolist(), strict=True):
                set_state(state, x, y, a, se2=self.se2)
                best = min(best, float(self._state_clearance(state)))
            out[k] = best
        return out

    def _samples(self, points, yaw, index):
        """Per segment of ``index``: ``(world xy (S, 2), yaw (S,))`` at ``check_step``, the
        start included."""
        a, b = points[index], points[index + 1]
        ya, dyaw = yaw[index], _wrap(yaw[index + 1] - yaw[index])
        span = np.hypot(*(b - a).T) + (0.5 * np.abs(dyaw) / self.scale if self.se2 else 0.0)
        n = np.maximum(np.ceil(span / self.check_step), 1).astype(np.intp)
        for k, count in enumerate(n):
            t = np.arange(0, count + 1) / count
            yield self.to_world(a[k] + t[:, None] * (b[k] - a[k])), ya[k] + t * dyaw[k]

    # coordinates
    def to_world(self, points: np.ndarray) -> np.ndarray:
        return self.origin + self.scale * np.asarray(points, float)

    def from_world(self, points: np.ndarray) -> np.ndarray:
        return (np.asarray(points, float) - self.origin) / self.scale

    @property
    def repulsion_grid(self) -> GridChecker | None:
        # the grid's exact field is this checker's repulsion unless a subclass replaced it
        if type(self).repulsion is SpaceInformationChecker.repulsion:
            return self.grid_checker
        return None

    def repulsion(self, points: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        if self._repel is None:
            return np.full(len(points), np.inf), np.zeros((len(points), 2))
        return self._repel(points, radius)

    def yaws(self, points: np.ndarray, blend: np.ndarray) -> np.ndarray:
        """Yaw of each state: the tangent, blended toward the input's yaw by ``1 - blend``."""
        tangent = np.zeros(len(points))
        defined = np.zeros(len(points), bool)
        if len(points) >= 3:
            d = points[2:] - points[:-2]
            tangent[1:-1] = np.arctan2(d[:, 1], d[:, 0])
            defined[1:-1] = np.hypot(d[:, 0], d[:, 1]) > 1e-12
        base = self.input_yaw if self.input_yaw is not None else tangent
        # No tangent where both neighbours coincide (rotations in place): keep the input yaw.
        yaw = base + np.where(defined, blend, 0.0) * _wrap(tangent - base)
        yaw[[0, -1]] = base[[0, -1]]
        return _wrap(yaw)

    def _valid(self, s, x: float, y: float, yaw: float) -> bool:
        set_state(s, x, y, yaw, se2=self.se2)
        return bool(self.si.isValid(s))  # as OMPL's own checks: the checker decides bounds

    def points_valid(self, points: np.ndarray) -> np.ndarray:
        w = self.to_world(points)
        yaw = self.yaws(points, np.ones(len(points))) if self.se2 else np.zeros(len(points))
        state = self.si.allocState()  # owned by Python: never si.freeState() it (double free)
        return np.array([self._valid(state, float(x), float(y), float(a))
                         for (x, y), a in zip(w, yaw, strict=True)], dtype=bool)

    def segments_valid(self, points: np.ndarray, blend: np.ndarray,
                       index: np.ndarray) -> np.ndarray:
        index = np.asarray(index, dtype=np.intp)
        out = np.ones(len(index), bool)
        if len(index) == 0:
            return out
        yaw = self.yaws(points, blend) if self.se2 else np.zeros(len(points))
        a, b = points[index], points[index + 1]
        ya, dyaw = yaw[index], _wrap(yaw[index + 1] - yaw[index])
        # Samples per segment: the translation and (for SE2, OMPL's 0.5 weight) the rotation.
        span = np.hypot(*(b - a).T) + (0.5 * np.abs(dyaw) / self.scale if self.se2 else 0.0)
        n = np.maximum(np.ceil(span / self.check_step), 1).astype(np.intp)
        state = self.si.allocState()  # owned by Python: never si.freeState() it (double free)
        for i, count in enumerate(n):
            t = np.arange(1, count + 1) / count  # the start is the previous segment's end
            if i == 0 or index[i] != index[i - 1] + 1:
                t = np.concatenate([[0.0], t])
            xy = self.to_world(a[i] + t[:, None] * (b[i] - a[i]))
            yy = ya[i] + t * dyaw[i]
            for (x, y), th in zip(xy.tolist(), yy.tolist(), strict=True):
                if not self._valid(state, x, y, th):
                    out[i] = False
                    break
        return out


class RK4Smoother:
    """The RK4 smoother as an OMPL path-simplifier stage.

    ``RK4Smoother(si, grid=..., **params).smooth(path)`` modifies the ``og.PathGeometric`` in
    place and returns whether it changed it, like ``og.PathSimplifier`` stages. Works on
    RealVector(2) and SE2 paths; validity is the space information's (see
    :class:`SpaceInformationChecker`: footprints count; SE2 yaw follows the tangent).
    ``params`` (an :class:`~improved_astar.smoothing.rk4.RK4Params` or a preset name,
    ``"default"`` or ``"paper"``) with ``overrides`` are the smoother's, in cells when a grid
    is known, except ``min_clearance``: metres, the footprint's clearance (an extra margin
    beyond the footprint, which validity already checks), see
    :class:`SpaceInformationChecker`; ``None`` keeps the input's own, ``0`` none. A path with fewer
    than 3 distinct points is left unchanged (returns False). A path that is not valid at
    the fine ``check_step`` (OMPL's own stages check at the space information's coarser
    resolution and can clip corners) is smoothed without becoming worse
    (``invalid_input="smooth"``, see :func:`~improved_astar.smoothing.rk4.smooth_rk4`) or
    left unchanged (``"passthrough"``). ``last_report`` holds the
    :class:`~improved_astar.smoothing.rk4.RK4Report` of the last call.
    """

    def __init__(self, si, params: RK4Params | str | None = None, *,
                 grid: GridMap | None = None, world=None, check_step: float | None = None,
                 invalid_input: InvalidInput | str = InvalidInput.SMOOTH, **overrides):
        policy = choice(InvalidInput, invalid_input, "invalid_input")
        if policy is InvalidInput.RAISE:  # a path simplifier stage reports, it does not raise
            raise ParameterError("invalid_input must be 'passthrough' or 'smooth', got "
                                 f"{invalid_input!r}")
        self.invalid_input = policy
        self.params = as_params(params).replace(**overrides)
        self.checker = SpaceInformationChecker(si, grid=grid, world=world, check_step=check_step)
        self.last_report: RK4Report | None = None

    def smooth(self, path) -> bool:
        t0 = time.perf_counter()
        chk = self.checker
        arr = path_to_array(path)
        report = RK4Report(input_points=len(arr), points=len(arr))
        self.last_report = report
        if len(arr) == 0 or not np.all(np.isfinite(arr)):
            report.passthrough = "empty path or non-finite states"
            return False
        xy = chk.from_world(arr[:, :2])
        # Drop repeated states; in SE2 a repeated position with a new yaw is a rotation in
        # place and stays (the input, with its rotations, is the repair's fallback).
        step_xy = np.any(np.diff(arr[:, :2], axis=0) != 0, axis=1)
        keep = np.ones(len(arr), bool)
        keep[1:] = step_xy | (np.abs(_wrap(np.diff(arr[:, 2]))) > 1e-12 if chk.se2 else False)
        distinct_positions = 1 + int(step_xy.sum())
        if distinct_positions < 3:
            report.passthrough = "fewer than 3 distinct points: a single segment is already smooth"
            return False
        xy = xy[keep]
        p0, source = resample_path(xy, self.params.spacing)
        if chk.se2:  # the input's yaw along each subdivided segment (shortest arc, as OMPL)
            yaw_in = arr[keep, 2]
            j = np.minimum(np.floor(source).astype(np.intp), len(xy) - 2)
            frac = source - j
            chk.input_yaw = _wrap(yaw_in[j] + frac * _wrap(yaw_in[j + 1] - yaw_in[j]))
        try:
            smoothed = smooth_resampled(p0, chk, self.params, self.invalid_input, report)
            if report.passthrough is not None:
                return False
            if chk.se2:  # the very states the repair verified
                out = np.column_stack([chk.to_world(smoothed), chk.yaws(smoothed, report.blend)])
                out[[0, -1], 2] = arr[[0, -1], 2]  # the same angles, unwrapped as given
            else:
                out = chk.to_world(smoothed)
            if self.params.fix_endpoints:  # bit-exact, not through the map <-> world round trip
                out[[0, -1], :2] = arr[[0, -1], :2]
        finally:
            chk.input_yaw = None
            report.time_s = time.perf_counter() - t0
        if out.shape == arr.shape and np.array_equal(out, arr):
            return False
        path.assign(array_to_path(chk.si, out))
        return True
