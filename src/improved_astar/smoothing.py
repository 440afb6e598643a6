"""RK4 force-field path smoothing (paper section 3.2, eq. 6-9), as a function and as an OMPL
path-simplifier stage, plus pipelines that mix it with OMPL's own simplifier stages.

The model: every path point is a unit mass whose velocity is the resultant force
(``dP/dt = F(P)``), integrated with classical RK4 (eq. 6),

* ``F_attract = alpha * (P_original - P)`` (eq. 7), pulls each point back to its input place;
* ``F_smooth  = beta * (P_prev + P_next - 2 P)`` (eq. 8), a discrete spring / Laplacian;
* ``F_repel   = gamma * (1/d - 1/r) * d_vec / d**2`` for ``d < r``, else 0 (eq. 9), with ``d``
  the distance to the nearest obstacle and ``d_vec`` the unit vector away from it.

The choices the paper leaves open, each a parameter of :func:`smooth_rk4`:

``spacing = 1.0`` (cells)
    Every input segment longer than this is split into equal pieces before smoothing (input
    vertices are kept). Why: eq. 8 acts between neighbours, so its strength depends on the
    point spacing (the smoothing length is about ``spacing * sqrt(beta / alpha)``, 1.7 cells
    with the defaults). One cell is the density of the A* paths the paper smooths, and a
    path whose long segments were left sparse (e.g. after ``reduceVertices``) would let the
    springs pull chords through obstacles. Splitting only adds points on the input, so the
    resampled input is exactly as valid as the input: it is the fallback of the repair.
``radius = 0.5`` (cells), the detection radius ``r``
    Half the narrowest gap between two obstacle squares that do not touch (one cell). The
    repulsion comes from the *nearest* obstacle, so on the centre line of a corridor its
    direction flips; with ``r <= 0.5`` the force is already zero there and points settle,
    with a larger ``r`` they chatter from wall to wall (seen with ``r = 1``: paths got longer
    and never converged). Grid paths run through cell centres, half a cell from the walls
    they follow, so they start with no repulsion; it acts where the springs pull the path
    toward an obstacle, which is the role the paper gives it (keep the path out).
``step = 1.0``, the RK4 step ``h``
    The largest round step inside RK4's stability interval (about ``-2.78 < h*lambda < 0``)
    for the paper's spring terms: their stiffest mode is ``alpha + 4 beta = 1.3``. With
    ``h = 1``, 100 iterations integrate to ``t = 100``, well past the slowest relaxation time
    ``1 / alpha = 10``. The repulsion is much stiffer near obstacles (the slope of eq. 9 grows
    like ``3 gamma / d**4``), so each iteration uses ``h = min(step, 2.5 / L)`` with ``L`` the
    largest stiffness bound over the points (springs plus ``gamma * |d/dd eq. 9|``), and is
    redone with a smaller ``h`` when the RK4 stages reach stiffer places than the start. One
    ``h`` for all points, as eq. 6 is written; a fixed ``h = 1`` makes points next to walls
    oscillate and blow up. (Near obstacles ``h`` is typically 0.1-0.2, so 100 iterations may
    end before ``threshold`` is met: ``report.converged`` says so.)
``threshold = 0.01`` and what "change" measures
    ``change`` = the largest displacement of any point in one iteration, in cells, scaled by
    ``step / h_used`` when the step was reduced (i.e. ``step`` times the largest point
    velocity), so a smaller step cannot fake convergence. Iteration stops when
    ``change < threshold`` or after ``max_iterations = 100``.
``fix_endpoints = True``
    Start and goal are not moved (a planner's path must still connect them). With ``False``
    the end points feel attraction and repulsion (they have no second neighbour for eq. 8).
``min_distance = 0.05`` (cells)
    Eq. 9 tends to infinity as ``d -> 0``; ``d`` is floored at this value so the ODE stays
    finite for a point that an RK4 stage carries into an obstacle (its direction then comes
    from the signed distance, pointing out of the obstacle). The step never drops below
    ``step / 1000`` (bounded work); a point that close is left to the repair.
Sum over obstacles in eq. 9
    On a grid the blocked squares form one obstacle set and ``d``, ``d_vec`` are its exact
    distance and direction (:mod:`improved_astar.distance`). Summing over cells instead would
    count one straight wall several times, more at finer resolution. In a polygon world
    (:class:`SpaceInformationChecker` with ``world=``) it is the nearest polygon, from exact
    2-D distances (shapely; python-fcl's GJK distances are unreliable, see
    :mod:`improved_astar.collision`).

The guarantee (after the iterations): the paper corrects points inside obstacles by linear
interpolation between their valid neighbours; this is done first. Then every segment is
checked as a continuous curve (exactly on a grid, through the validity checker at a fine
resolution otherwise). On each stretch that is still invalid the points are pulled back
toward the (resampled) input, ``P = P_in + lam * (P_smoothed - P_in)`` with ``lam`` halved
round by round (and tapered over a few neighbours to avoid kinks) until valid; ``lam = 0`` is
the input itself, so the result is never less valid than the input. End points are kept.

Speed: on a grid (a :class:`GridMap`, or :class:`SpaceInformationChecker` with ``grid=``) and
``radius < 1`` the iterations run as one compiled loop (``_kernels.rk4_integrate_grid``, the
grid repulsion inline: below one cell only the 3 x 3 cells around a point can be nearest); the
numpy :func:`_integrate_reference` serves every other checker and is what the tests hold the
kernel to (same trajectory to ~1e-9). What remains is the validity check of the result
(``benchmarks/bench_smoothing.py``).

Observed: on any-angle paths (Theta*), whose chords graze obstacle corners, eq. 9 bends the
chords around the corners and can add an inflection per grazed corner; on 8-connected A*
paths the smoothed curve has never shown more inflections (curvature sign changes) than
the input has key waypoints (``tests/test_smoothing.py``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from scipy.ndimage import grey_erosion

from .distance import DistanceField, segment_pairs_free
from .maps import GridMap

__all__ = [
    "GridChecker",
    "PathChecker",
    "RK4Report",
    "RK4Smoother",
    "SimplifyReport",
    "SpaceInformationChecker",
    "STAGES",
    "StageResult",
    "force_terms",
    "resample_path",
    "simplify_path",
    "smooth_rk4",
]

# RK4's stability interval on the negative real axis ends near -2.785; aim at 2.5, accept
# up to 2.75 when the stages turn out stiffer than the start.
_RK4_STABLE = 2.5
_RK4_LIMIT = 2.75
# The step is never reduced below this fraction of ``step`` (bounded work per iteration).
_MIN_STEP_FRACTION = 1e-3
# lam below this becomes 0 (the stretch is put back on the input path).
_LAM_FLOOR = 1.0 / 32.0
# Repair rounds before giving up on blending and reverting every unresolved stretch.
_MAX_REPAIR_ROUNDS = 40


# -- validity / repulsion back ends ------------------------------------------------------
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


class GridChecker:
    """Point robot on a :class:`GridMap`, in map coordinates: exact distances and exact
    continuous segment checks (see :mod:`improved_astar.distance`).

    ``margin`` (cells, >= 0): the clearance a valid path must keep (strictly more than it).
    """

    def __init__(self, grid: GridMap, *, margin: float = 0.0, border_is_obstacle: bool = True):
        if not (math.isfinite(margin) and margin >= 0):
            raise ValueError(f"margin must be a finite number >= 0, got {margin}")
        self.grid = grid
        self.margin = float(margin)
        self.border_is_obstacle = border_is_obstacle
        self.field = DistanceField.of(grid, border_is_obstacle=border_is_obstacle)
        self._padded: np.ndarray | None = None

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


# -- the report --------------------------------------------------------------------------
@dataclass
class RK4Report:
    """What :func:`smooth_rk4` did.

    ``iterations``: RK4 iterations run; ``final_change``: the last iteration's change (see the
    module doc); ``converged``: ``final_change < threshold``; ``input_points`` / ``points``:
    before and after resampling; ``interpolated``: points inside obstacles replaced by linear
    interpolation (the paper's correction); ``pulled_back``: points moved part of the way
    back toward the input to repair a stretch; ``reverted``: points put back on the input;
    ``repair_rounds``: validity rounds needed; ``valid``: the output passed the continuous
    check; ``input_valid``: the input passed it (``None``: not fully checked, which
    ``invalid_input="smooth"`` does only where needed); ``min_step``: the smallest RK4 step used;
    ``passthrough``: why the input was returned unchanged, or ``None``; ``blend``: each
    output point's final ``lam`` (1 = as smoothed, 0 = on the input).
    """

    iterations: int = 0
    final_change: float = 0.0
    converged: bool = False
    input_points: int = 0
    points: int = 0
    interpolated: int = 0
    pulled_back: int = 0
    reverted: int = 0
    repair_rounds: int = 0
    valid: bool = True
    min_step: float = math.nan
    passthrough: str | None = None
    input_valid: bool | None = True
    time_s: float = 0.0
    change_history: list[float] = field(default_factory=list, repr=False)
    step_history: list[float] = field(default_factory=list, repr=False)
    blend: np.ndarray | None = field(default=None, repr=False)


# -- the forces ----------------------------------------------------------------------------
def _repel_magnitude(d: np.ndarray, radius: float) -> np.ndarray:
    """Eq. 9 without gamma: ``(1/d - 1/r) / d**2`` (for ``d < r``)."""
    return (1.0 / d - 1.0 / radius) / (d * d)


def _repel_slope(d: np.ndarray, radius: float) -> np.ndarray:
    """Derivative of :func:`_repel_magnitude` with respect to ``d``."""
    return -3.0 / d**4 + 2.0 / (radius * d**3)


def force_terms(
    path: np.ndarray,
    original: np.ndarray,
    checker: PathChecker | GridMap,
    *,
    alpha: float = 0.1,
    beta: float = 0.3,
    gamma: float = 0.6,
    radius: float = 0.5,
    min_distance: float = 0.05,
    fix_endpoints: bool = True,
) -> dict[str, np.ndarray]:
    """The three forces of eq. 7-9 at ``path`` (N, 2) for input points ``original`` (N, 2).

    Returns ``{"attract", "smooth", "repel", "total"}``, each ``(N, 2)``; with
    ``fix_endpoints`` the first and last rows of ``total`` are zero. ``"distance"`` (N,) is
    the obstacle distance used (``inf`` beyond ``radius``).
    """
    world = GridChecker(checker) if isinstance(checker, GridMap) else checker
    p = np.asarray(path, float)
    p0 = np.asarray(original, float)
    attract = alpha * (p0 - p)
    smooth = np.zeros_like(p)
    smooth[1:-1] = beta * (p[:-2] + p[2:] - 2.0 * p[1:-1])
    d, direction = world.repulsion(p, radius)
    repel = np.zeros_like(p)
    near = d < radius
    de = np.maximum(d[near], min_distance)
    repel[near] = (gamma * _repel_magnitude(de, radius))[:, None] * direction[near]
    total = attract + smooth + repel
    if fix_endpoints:
        total[[0, -1]] = 0.0
    return {"attract": attract, "smooth": smooth, "repel": repel, "total": total, "distance": d}


# -- resampling ------------------------------------------------------------------------------
def resample_path(path: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Split every segment longer than ``spacing`` into equal pieces no longer than it.

    Returns ``(points (M, 2), source (M,))`` where ``source[i]`` is the (fractional) index
    along the input: vertex ``j`` of the input is ``source == j``. Input vertices are kept.
    """
    p = np.asarray(path, float)
    seg = np.diff(p, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    pieces = np.maximum(np.ceil(length / spacing - 1e-9), 1).astype(np.intp)
    seg_id = np.repeat(np.arange(len(seg)), pieces)
    first = np.cumsum(pieces) - pieces
    t = (np.arange(len(seg_id)) - first[seg_id]) / pieces[seg_id]
    out = np.empty((len(seg_id) + 1, 2))
    out[:-1] = p[seg_id] + t[:, None] * seg[seg_id]
    out[-1] = p[-1]
    source = np.append(seg_id + t, len(p) - 1.0)
    return out, source


# -- the smoother ----------------------------------------------------------------------------
def smooth_rk4(
    path: np.ndarray,
    grid_or_checker: GridMap | PathChecker,
    *,
    alpha: float = 0.1,
    beta: float = 0.3,
    gamma: float = 0.6,
    radius: float = 0.5,
    step: float = 1.0,
    max_iterations: int = 100,
    threshold: float = 0.01,
    spacing: float = 1.0,
    fix_endpoints: bool = True,
    min_distance: float = 0.05,
    margin: float = 0.0,
    invalid_input: str = "raise",
) -> tuple[np.ndarray, RK4Report]:
    """Smooth a path with the RK4 force field of the paper (eq. 6-9), keeping it valid.

    Parameters
    ----------
    path
        ``(N, 2)`` points, map coordinates (cells) when ``grid_or_checker`` is a grid.
        Consecutive duplicate points are dropped first. Fewer than 3 distinct points (a
        single segment) are returned unchanged (``report.passthrough`` says so); fewer than
        2 points, NaN or infinite values raise ``ValueError``.
    grid_or_checker
        A :class:`GridMap` (point robot, exact checks; ``margin`` applies) or any
        :class:`PathChecker` (e.g. :class:`SpaceInformationChecker` for OMPL footprints).
    alpha, beta, gamma
        Eq. 7, 8, 9 gains (>= 0; the paper's 0.1, 0.3, 0.6).
    radius, step, max_iterations, threshold, spacing, fix_endpoints, min_distance
        The paper's open choices; see the module documentation for each default and why.
    margin
        Clearance (cells, >= 0) a valid path keeps, for a grid; a checker has its own.
    invalid_input
        What to do when the input path itself is not valid: ``"raise"`` (``ValueError``,
        default), ``"passthrough"`` (return it unchanged, ``report.passthrough`` set) or
        ``"smooth"`` (smooth anyway: every segment of the result is valid, or lies on an
        invalid segment of the input; so the result is never less valid than the input,
        and ``report.valid`` says whether it is valid everywhere).

    Returns
    -------
    smoothed
        ``(M, 2)``, ``M >= N`` (resampled), same end points, collision-free as a polyline.
    report
        :class:`RK4Report`.
    """
    t0 = time.perf_counter()
    _check_params(alpha=alpha, beta=beta, gamma=gamma, radius=radius, step=step,
                  max_iterations=max_iterations, threshold=threshold, spacing=spacing,
                  min_distance=min_distance)
    if invalid_input not in ("raise", "passthrough", "smooth"):
        raise ValueError("invalid_input must be 'raise', 'passthrough' or 'smooth', "
                         f"got {invalid_input!r}")
    world = (GridChecker(grid_or_checker, margin=margin) if isinstance(grid_or_checker, GridMap)
             else grid_or_checker)
    raw = _check_path(path)
    report = RK4Report(input_points=len(raw))
    keep = np.ones(len(raw), bool)
    keep[1:] = np.any(np.diff(raw, axis=0) != 0, axis=1)
    distinct = raw[keep]
    if len(distinct) < 3:
        report.passthrough = "fewer than 3 distinct points: a single segment is already smooth"
        report.points = len(raw)
        report.valid = bool(world.segments_valid(raw, np.zeros(len(raw)),
                                                 np.arange(len(raw) - 1)).all())
        report.time_s = time.perf_counter() - t0
        return raw.copy(), report

    p0, _ = resample_path(distinct, spacing)
    params = dict(alpha=alpha, beta=beta, gamma=gamma, radius=radius,
                  min_distance=min_distance, fix_endpoints=fix_endpoints)
    p = _smooth_resampled(p0, world, params, step, max_iterations, threshold, invalid_input,
                          report)
    report.time_s = time.perf_counter() - t0
    return (raw.copy() if report.passthrough else p), report


def _smooth_resampled(p0, world, params, step, max_iterations, threshold, invalid_input,
                      report) -> np.ndarray:
    """Input check, RK4 iterations and repair on the resampled input ``p0`` (M >= 3)."""
    m = len(p0)
    report.points = m
    if invalid_input == "smooth":
        # Input segments are checked only where an output segment fails (the checks can be
        # the expensive part with an OMPL validity checker); -1 = not checked.
        input_ok = np.full(m - 1, -1, np.int8)
        report.input_valid = None
    else:
        input_ok = world.segments_valid(p0, np.zeros(m), np.arange(m - 1)).astype(np.int8)
        report.input_valid = bool(input_ok.all())
        if not report.input_valid:
            if invalid_input == "raise":
                bad = int(np.flatnonzero(input_ok == 0)[0])
                raise ValueError(f"the input path is not collision-free (near point {p0[bad]}); "
                                 "invalid_input='passthrough' returns it unchanged, 'smooth' "
                                 "smooths it without making it worse")
            report.passthrough = "the input path is not collision-free"
            report.valid = False
            return p0
    p = _integrate(p0, world, params, step, max_iterations, threshold, report)
    return _repair(p, p0, input_ok, world, report, params["fix_endpoints"])


def _integrate(p0, world, params, step, max_iterations, threshold, report) -> np.ndarray:
    """The RK4 iterations: compiled for a grid's repulsion with ``radius < 1`` (one loop, no
    per-call overhead; the numpy version is hundreds of small array calls per iteration),
    else :func:`_integrate_reference`. Both follow the same trajectory (tests compare them)."""
    grid = _compiled_grid(world, params["radius"])
    if grid is None:
        return _integrate_reference(p0, world, params, step, max_iterations, threshold, report)
    return _integrate_compiled(p0, grid, params, step, max_iterations, threshold, report)


def _compiled_grid(world, radius: float) -> GridChecker | None:
    """The :class:`GridChecker` whose repulsion the kernel reproduces, if there is one."""
    if (isinstance(world, SpaceInformationChecker)
            and type(world).repulsion is SpaceInformationChecker.repulsion):
        world = world.grid_checker
    if (isinstance(world, GridChecker) and type(world).repulsion is GridChecker.repulsion
            and radius < 1.0):
        return world
    return None


def _integrate_compiled(p0, grid: GridChecker, params, step, max_iterations, threshold,
                        report) -> np.ndarray:
    from ._kernels import rk4_integrate_grid

    p, iterations, change, min_step, changes, steps, diverged = rk4_integrate_grid(
        np.ascontiguousarray(p0, float), grid.padded_occupancy(), bool(grid.border_is_obstacle),
        float(params["alpha"]), float(params["beta"]), float(params["gamma"]),
        float(params["radius"]), float(params["min_distance"]), float(step),
        int(max_iterations), float(threshold), bool(params["fix_endpoints"]),
        _RK4_STABLE, _RK4_LIMIT, float(step) * _MIN_STEP_FRACTION)
    if diverged:
        raise FloatingPointError("RK4 integration diverged; lower step or gamma")
    report.iterations = int(iterations)
    report.change_history = changes[:iterations].tolist()
    report.step_history = steps[:iterations].tolist()
    if iterations:
        report.final_change = float(change)
        report.converged = bool(change < threshold)
    report.min_step = float(min_step) if math.isfinite(min_step) else math.nan
    return p


def _integrate_reference(p0, world, params, step, max_iterations, threshold,
                         report) -> np.ndarray:
    """The RK4 iterations in numpy, for any :class:`PathChecker`."""
    alpha, beta, gamma = params["alpha"], params["beta"], params["gamma"]
    radius, dmin = params["radius"], params["min_distance"]
    fixed = params["fix_endpoints"]
    m = len(p0)
    spring_stiffness = alpha + 4.0 * beta

    def force(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eq. 7-9 and each point's stiffness bound (springs + |d/dd| of eq. 9)."""
        f = alpha * (p0 - p)
        f[1:-1] += beta * (p[:-2] + p[2:] - 2.0 * p[1:-1])
        stiff = np.full(m, spring_stiffness)
        if gamma == 0:
            if fixed:
                f[0] = 0.0
                f[-1] = 0.0
            return f, stiff
        d, direction = world.repulsion(p, radius)
        near = np.flatnonzero(d < radius)
        if len(near):
            de = np.maximum(d[near], dmin)
            f[near] += (gamma * _repel_magnitude(de, radius))[:, None] * direction[near]
            stiff[near] += gamma * np.abs(_repel_slope(de, radius))
        if fixed:
            f[0] = 0.0
            f[-1] = 0.0
        return f, stiff

    def allowed(stiff: np.ndarray) -> float:
        """Largest stable step for the whole path (one h for all points: eq. 6 as written)."""
        return float(np.clip(_RK4_STABLE / stiff.max(), floor, step))

    p = p0.copy()
    min_step = math.inf
    floor = step * _MIN_STEP_FRACTION
    for it in range(max_iterations):
        k1, stiff1 = force(p)
        h = allowed(stiff1)
        # Step control: the stages may carry points into stiffer places (closer to an
        # obstacle) than where they start; retry with the step those places allow. The
        # target 2.5 leaves 10 % to RK4's real limit (2.785) before a retry is needed.
        for _attempt in range(8):
            k2, s2 = force(p + 0.5 * h * k1)
            k3, s3 = force(p + 0.5 * h * k2)
            k4, s4 = force(p + h * k3)
            worst = float(max(s2.max(), s3.max(), s4.max()))
            if h * worst <= _RK4_LIMIT or h <= floor:
                break
            h = max(_RK4_STABLE / worst, floor)
        delta = (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        p = p + delta
        if not np.all(np.isfinite(p)):
            raise FloatingPointError("RK4 integration diverged; lower step or gamma")
        # change = step * the largest point velocity (the displacement an h = step would give).
        change = float(np.sqrt(np.max(np.einsum("ij,ij->i", delta, delta)))) * (step / h)
        report.change_history.append(change)
        report.step_history.append(h)
        report.iterations = it + 1
        report.final_change = change
        min_step = min(min_step, h)
        if change < threshold:
            report.converged = True
            break
    report.min_step = min_step if math.isfinite(min_step) else math.nan
    return p


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs ``[start, stop)`` of True in a 1-D bool array."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def _repair(p, p0, input_ok, world, report, fixed) -> np.ndarray:
    m = len(p)
    if fixed:  # exactly, not to round-off
        p[0], p[-1] = p0[0], p0[-1]
    # 1. The paper's correction: points inside obstacles -> linear interpolation between the
    #    nearest valid points, by the input's arc length.
    bad = ~world.points_valid(p)
    bad[[0, -1]] = False  # end points are valid input points (or fixed)
    if bad.any():
        s0 = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p0, axis=0).T))])
        for a, b in _runs(bad):
            lo, hi = a - 1, b
            t = (s0[a:b] - s0[lo]) / max(s0[hi] - s0[lo], 1e-300)
            p[a:b] = p[lo] + t[:, None] * (p[hi] - p[lo])
        report.interpolated = int(bad.sum())
    # 2. Continuous check; pull invalid stretches back toward the input until valid.
    smoothed = p.copy()
    lam = np.ones(m)
    taper = 3
    cone = -np.abs(np.arange(-taper, taper + 1)) / (taper + 1.0)
    check = np.arange(m - 1)
    seg_ok = np.ones(m - 1, bool)
    rounds = 0
    while True:
        current = p0 + lam[:, None] * (smoothed - p0)
        seg_ok[check] = world.segments_valid(current, lam, check)
        # Acceptable: valid, or exactly an (invalid) input segment - never worse than it.
        on_input = (lam[:-1] == 0) & (lam[1:] == 0)
        unknown = np.flatnonzero(~seg_ok & on_input & (input_ok < 0))
        if len(unknown):
            input_ok[unknown] = world.segments_valid(p0, np.zeros(m), unknown)
        bad_seg = np.flatnonzero(~seg_ok & ~(on_input & (input_ok == 0)))
        if len(bad_seg) == 0:
            break
        rounds += 1
        target = lam.copy()
        ends = np.unique(np.concatenate([bad_seg, bad_seg + 1]))
        if rounds > _MAX_REPAIR_ROUNDS:
            target[ends] = 0.0
        else:
            target[ends] *= 0.5
        target[target < _LAM_FLOOR] = 0.0
        # Taper: no point may keep more than its neighbour's lam plus a ramp (no kinks).
        new_lam = np.minimum(lam, grey_erosion(target, structure=cone, mode="nearest"))
        new_lam[new_lam < _LAM_FLOOR] = 0.0
        changed = np.flatnonzero(new_lam != lam)
        lam = new_lam
        check = np.unique(np.clip(np.concatenate([changed - 1, changed]), 0, m - 2))
    report.repair_rounds = rounds
    moved = np.any(smoothed != p0, axis=1)
    report.pulled_back = int(np.sum((lam > 0) & (lam < 1) & moved))
    report.reverted = int(np.sum((lam == 0) & moved))
    report.valid = bool(seg_ok.all())
    if report.input_valid is None and np.any(input_ok == 0):
        report.input_valid = False
    report.blend = lam
    return p0 + lam[:, None] * (smoothed - p0)


def _check_params(**kw) -> None:
    for name in ("alpha", "beta", "gamma"):
        v = kw[name]
        if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
    for name in ("radius", "step", "spacing", "min_distance"):
        v = kw[name]
        finite = math.isfinite(v) if isinstance(v, int | float) else False
        if not (isinstance(v, int | float) and v > 0 and (finite or name == "spacing")):
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}"
                             + (" (inf: no resampling)" if name == "spacing" else ""))
    if kw["min_distance"] >= kw["radius"]:
        raise ValueError(f"min_distance ({kw['min_distance']}) must be < radius ({kw['radius']})")
    mi = kw["max_iterations"]
    if isinstance(mi, bool) or not isinstance(mi, int | np.integer) or mi < 0:
        raise ValueError(f"max_iterations must be an integer >= 0, got {mi!r}")
    th = kw["threshold"]
    if not (isinstance(th, int | float) and math.isfinite(th) and th >= 0):
        raise ValueError(f"threshold must be a finite number >= 0, got {th!r}")


def _check_path(path) -> np.ndarray:
    p = np.array(path, dtype=float, copy=True)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"path must have shape (N, 2), got {p.shape}")
    if len(p) < 2:
        raise ValueError(f"path needs at least 2 points (start and goal), got {len(p)}")
    if not np.all(np.isfinite(p)):
        raise ValueError("path contains NaN or infinite coordinates")
    return p


# -- OMPL ------------------------------------------------------------------------------------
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
    """A :class:`PathChecker` backed by an OMPL ``SpaceInformation``: validity is the space
    information's own (its validity checker, so a robot footprint counts, and the bounds),
    checked along every segment at ``check_step``; repulsion comes from ``grid`` (exact
    distance field) or ``world`` (a polygon :class:`~improved_astar.collision.CollisionWorld`,
    exact 2-D distances), measured from the robot's reference point.

    Coordinates: the smoother's frame is ``grid``'s map coordinates (cells) when a grid is
    known (``grid`` or ``world.grid``), else world coordinates (metres); ``to_world`` maps it.

    For SE2 every interior state's yaw follows the path tangent (central difference),
    blended with the input's yaw by the repair's ``lam``; the end states keep their yaw.
    Motions are sampled with SE2 interpolation (straight in x, y; shortest arc in yaw), the
    same as OMPL's, at ``check_step`` (in the smoother's frame, default 0.05 cells or a fifth
    of the space information's own motion-check step without a grid).
    """

    def __init__(self, si, *, grid: GridMap | None = None, world=None,
                 check_step: float | None = None):
        from .ompl_support import space_kind

        self.si = si
        self.se2 = space_kind(si) == "se2"
        if grid is None and world is not None:
            grid = world.grid
        self.grid = grid
        if grid is not None:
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
            raise ValueError(f"check_step must be a positive number, got {check_step}")
        self.check_step = float(check_step)
        self.input_yaw: np.ndarray | None = None  # (M,) yaw of the resampled input (SE2)

    # coordinates
    def to_world(self, points: np.ndarray) -> np.ndarray:
        return self.origin + self.scale * np.asarray(points, float)

    def from_world(self, points: np.ndarray) -> np.ndarray:
        return (np.asarray(points, float) - self.origin) / self.scale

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
        if self.se2:
            s.setXY(x, y)
            s.setYaw(yaw)
        else:
            s[0] = x
            s[1] = y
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
    ``params`` are :func:`smooth_rk4`'s (in cells when a grid is known). A path with fewer
    than 3 distinct points is left unchanged (returns False). A path that is not valid at
    the fine ``check_step`` (OMPL's own stages check at the space information's coarser
    resolution and can clip corners) is smoothed without becoming worse
    (``invalid_input="smooth"``, see :func:`smooth_rk4`) or left unchanged
    (``"passthrough"``). ``last_report`` holds the :class:`RK4Report` of the last call.
    """

    def __init__(self, si, *, grid: GridMap | None = None, world=None,
                 check_step: float | None = None, invalid_input: str = "smooth", **params):
        if invalid_input not in ("passthrough", "smooth"):
            raise ValueError(f"invalid_input must be 'passthrough' or 'smooth', "
                             f"got {invalid_input!r}")
        self.invalid_input = invalid_input
        unknown = set(params) - _SMOOTH_PARAMS
        if unknown:
            raise TypeError(f"unknown RK4 parameter(s) {sorted(unknown)}; "
                            f"valid: {sorted(_SMOOTH_PARAMS)}")
        self.checker = SpaceInformationChecker(si, grid=grid, world=world, check_step=check_step)
        self.params = params
        self.spacing = float(params.pop("spacing", 1.0))
        _check_params(**{**_DEFAULTS, **params, "spacing": self.spacing})
        self.last_report: RK4Report | None = None

    def smooth(self, path) -> bool:
        from .ompl_support import array_to_path, path_to_array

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
        p0, source = resample_path(xy, self.spacing)
        if chk.se2:  # the input's yaw along each subdivided segment (shortest arc, as OMPL)
            yaw_in = arr[keep, 2]
            j = np.minimum(np.floor(source).astype(np.intp), len(xy) - 2)
            frac = source - j
            chk.input_yaw = _wrap(yaw_in[j] + frac * _wrap(yaw_in[j + 1] - yaw_in[j]))
        params = {**_DEFAULTS, **self.params}
        core = {k: params[k] for k in ("alpha", "beta", "gamma", "radius", "min_distance")}
        core["fix_endpoints"] = params.get("fix_endpoints", True)
        try:
            smoothed = _smooth_resampled(p0, chk, core, params["step"], params["max_iterations"],
                                         params["threshold"], self.invalid_input, report)
            if report.passthrough is not None:
                return False
            if chk.se2:  # the very states the repair verified
                out = np.column_stack([chk.to_world(smoothed), chk.yaws(smoothed, report.blend)])
                out[[0, -1], 2] = arr[[0, -1], 2]  # the same angles, unwrapped as given
            else:
                out = chk.to_world(smoothed)
            if core["fix_endpoints"]:  # bit-exact, not through the map <-> world round trip
                out[[0, -1], :2] = arr[[0, -1], :2]
        finally:
            chk.input_yaw = None
            report.time_s = time.perf_counter() - t0
        if out.shape == arr.shape and np.array_equal(out, arr):
            return False
        path.assign(array_to_path(chk.si, out))
        return True


_DEFAULTS = dict(alpha=0.1, beta=0.3, gamma=0.6, radius=0.5, step=1.0, max_iterations=100,
                 threshold=0.01, spacing=1.0, min_distance=0.05)
_SMOOTH_PARAMS = set(_DEFAULTS) | {"fix_endpoints"}


# -- pipelines -------------------------------------------------------------------------------
#: Stage names :func:`simplify_path` accepts: OMPL's ``PathSimplifier`` stages and ``"rk4"``.
STAGES = ("reduceVertices", "partialShortcutPath", "smoothBSpline", "perturbPath",
          "collapseCloseVertices", "rk4")


@dataclass
class StageResult:
    """One stage of :func:`simplify_path`: its name, wall time (s), whether it changed the
    path, the state count after it, and OMPL's ``path.check()`` after it."""

    name: str
    time_s: float
    changed: bool
    states: int
    valid: bool


@dataclass
class SimplifyReport:
    """Per-stage results of :func:`simplify_path`, in order, and the RK4 reports."""

    stages: list[StageResult] = field(default_factory=list)
    rk4: list[RK4Report] = field(default_factory=list)

    @property
    def time_s(self) -> float:
        return sum(s.time_s for s in self.stages)

    @property
    def changed(self) -> bool:
        return any(s.changed for s in self.stages)


def simplify_path(
    path,
    si,
    stages: Sequence[str] = ("reduceVertices", "rk4"),
    *,
    grid: GridMap | None = None,
    world=None,
    rk4: RK4Smoother | dict | None = None,
    stage_options: dict[str, dict] | None = None,
) -> SimplifyReport:
    """Run simplifier ``stages`` on an ``og.PathGeometric`` in place, in the given order.

    ``stages`` mixes OMPL's ``PathSimplifier`` stages (``reduceVertices``,
    ``partialShortcutPath``, ``smoothBSpline``, ``perturbPath``, ``collapseCloseVertices``)
    with ``"rk4"`` (an :class:`RK4Smoother`: pass one as ``rk4``, or a dict of its parameters;
    ``grid``/``world`` give it its repulsion). ``stage_options`` maps a stage name to keyword
    arguments for it (``perturbPath`` needs ``stepSize``; default: 4 motion-check steps).
    Unknown names raise ``ValueError`` listing the valid ones.
    Returns a :class:`SimplifyReport` with each stage's time and whether it changed the path.
    """
    from ompl import geometric as og

    from .ompl_support import path_to_array

    names = [stages] if isinstance(stages, str) else list(stages)
    unknown = [n for n in names if n not in STAGES]
    if unknown:
        raise ValueError(f"unknown simplifier stage(s) {unknown}; valid stages: {list(STAGES)}")
    options = dict(stage_options or {})
    bad = [n for n in options if n not in STAGES]
    if bad:
        raise ValueError(f"stage_options for unknown stage(s) {bad}; valid: {list(STAGES)}")
    simplifier = og.PathSimplifier(si)
    smoother = None
    if "rk4" in names:
        if isinstance(rk4, RK4Smoother):
            smoother = rk4
        else:
            smoother = RK4Smoother(si, grid=grid, world=world, **dict(rk4 or {}),
                                   **options.get("rk4", {}))
    report = SimplifyReport()
    for name in names:
        before = path_to_array(path)
        kwargs = dict(options.get(name, {}))
        t0 = time.perf_counter()
        if name == "rk4":
            result = smoother.smooth(path)
            report.rk4.append(smoother.last_report)
        elif name == "perturbPath":
            step = kwargs.pop("stepSize", None)
            if step is None:
                space = si.getStateSpace()
                step = 4 * si.getStateValidityCheckingResolution() * space.getMaximumExtent()
            result = simplifier.perturbPath(path, step, **kwargs)
        else:
            result = getattr(simplifier, name)(path, **kwargs)
        elapsed = time.perf_counter() - t0
        after = path_to_array(path)
        changed = bool(result) if result is not None else not (
            before.shape == after.shape and np.array_equal(before, after))
        report.stages.append(StageResult(name, elapsed, changed, path.getStateCount(),
                                         bool(path.check())))
    return report
