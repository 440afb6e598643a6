"""RK4 force-field path smoothing (paper section 3.2, eq. 6-9), with a clearance constraint.
The OMPL path-simplifier stage built on it is :mod:`improved_astar.ompl.rk4_stage`.

The model: every path point is a unit mass whose velocity is the resultant force
(``dP/dt = F(P)``), integrated with classical RK4 (eq. 6),

* ``F_attract = alpha * (P_original - P)`` (eq. 7), pulls each point back to its input place;
* ``F_smooth  = beta * (P_prev + P_next - 2 P)`` (eq. 8), a discrete spring / Laplacian;
* ``F_repel   = gamma * (1/d - 1/r) * d_vec / d**2`` for ``d < r``, else 0 (eq. 9), with ``d``
  the distance to the obstacle and ``d_vec`` the unit vector away from it.

How the repulsion scales: ``d`` and ``r`` are in the path's units (cells on a grid, so the
force does not depend on the map's resolution in metres). Eq. 9 is zero at ``d = r`` and
grows like ``gamma / d**3`` close to an obstacle (``(1/d - 1/r) / d**2``): at ``r = 0.5``,
``gamma = 0.6`` gives 0 at 0.5 cells, 1.9 at 0.4, 8.9 at 0.3, 480 at 0.1 (cells per unit
time), against springs of ``beta = 0.3`` times a kink of a fraction of a cell. So it is a
wall that stops the springs close to the obstacle, not a force that holds the path half a
cell away: measured on 100 random 20 x 20 maps (seeds 1-50 at 20 % and 30 %, corner to
corner, basic and improved A*), eq. 6-9 alone shorten grid paths by 6.6 % and lower their
minimum clearance from 0.50 to 0.36 cells on average (the ``paper`` preset; issue 15
measured the same); with the constraint (the default) they are 3.1 % shorter and keep 0.50
cells on every path. Keeping the clearance is the constraint's job, and the repulsion's
``r`` is chosen for the springs: with ``r > 0.5`` it acts on grid paths
already (they run half a cell from the walls they follow) and pushes them off the walls,
which costs the length the springs gained (``r = 0.75``, summed, on 20 of these maps: 2.0 %
shorter instead of 3.1 %, mean clearance +0.03 cells).

Where the rest lives: the parameters, each default and why, their ranges and presets in
:mod:`improved_astar.smoothing.rk4_params`; the clearance constraint (its targets, and eq. 9
held at them) in :mod:`improved_astar.smoothing.clearance`; the guarantee after the
iterations (the repair toward the input) in :mod:`improved_astar.smoothing.repair`; the report
in :mod:`improved_astar.smoothing.rk4_report`. This module integrates eq. 6-9 with the step
control and runs the whole smoother (:func:`smooth_rk4`: resampling, integration, repair);
every name of those modules that was defined here before is importable from here too.

Speed: when the checker's ``repulsion_grid`` is a grid (a :class:`GridMap`, or the OMPL
stage with a grid) and ``radius <= 1``, the iterations run as one compiled loop
(:mod:`improved_astar._kernels.rk4`); every other checker gets the numpy
:func:`integrate_reference`, which the tests hold the compiled loop to (same trajectory to
~1e-9). The constraint costs time: on the 100 maps above 2.8 ms a path against 1.4 ms
without it (the ``paper`` preset; the projection runs after every step).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .._enum import Option, choice
from ..errors import ParameterError, PlanningError
from ..maps import GridMap
from .checkers import GridChecker, PathChecker
from .clearance import PROJECTION_SWEEPS, clearance_targets, repulsion_floors
from .repair import repair_path
from .rk4_params import (
    MAX_ITERATIONS,
    MAX_PATH_POINTS,
    MIN_STEP_FRACTION,
    PARAMETER_RANGES,
    PRESETS,
    RK4_LIMIT,
    RK4_STABLE,
    Repulsion,
    RK4Params,
    as_params,
)
from .rk4_report import RK4Report

# A name imported as itself (``X as X``) is only re-exported: importable from here, as
# before the split.
__all__ = [
    "MAX_ITERATIONS",
    "MAX_PATH_POINTS",
    "PARAMETER_RANGES",
    "PRESETS",
    "PROJECTION_SWEEPS",
    "InvalidInput",
    "RK4Params",
    "Repulsion",
    "as_params",
    "RK4Report",
    "force_terms",
    "clearance_targets",
    "integrate_reference",
    "resample_path",
    "smooth_resampled",
    "smooth_rk4",
]


class InvalidInput(Option):
    """What the smoother does with an input path that is not valid itself: ``raise``
    (:class:`~improved_astar.errors.PlanningError`), ``passthrough`` (return it unchanged) or
    ``smooth`` (smooth it without making it worse anywhere)."""

    RAISE = "raise"
    PASSTHROUGH = "passthrough"
    SMOOTH = "smooth"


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
    params: RK4Params | None = None,
    **overrides,
) -> dict[str, np.ndarray]:
    """The three forces of eq. 7-9 at ``path`` (N, 2) for input points ``original`` (N, 2).

    ``params`` (default :class:`RK4Params`) with ``overrides`` gives alpha, beta, gamma,
    radius, min_distance and fix_endpoints. Returns ``{"attract", "smooth", "repel",
    "total"}``, each ``(N, 2)`` (with ``fix_endpoints`` the first and last rows of
    ``total`` are zero), and ``"distance"`` (N,), the obstacle distance used (``inf`` beyond
    ``radius``).
    """
    prm = as_params(params).replace(**overrides)
    world = GridChecker(checker) if isinstance(checker, GridMap) else checker
    attract, smooth, repel, d, _ = _forces(np.asarray(path, float), np.asarray(original, float),
                                           world, prm)
    total = attract + smooth + repel
    if prm.fix_endpoints:
        total[[0, -1]] = 0.0
    return {"attract": attract, "smooth": smooth, "repel": repel, "total": total, "distance": d}


def _forces(p: np.ndarray, p0: np.ndarray, world: PathChecker, prm: RK4Params,
            floors: np.ndarray | None = None):
    """Eq. 7, 8 and 9 at the points ``p`` ``(N, 2)`` of input points ``p0``: attraction,
    springs (zero at the end points, which have one neighbour) and repulsion, each ``(N, 2)``;
    the obstacle distance used ``(N,)`` (inf beyond ``radius``); and each point's stiffness
    bound ``(N,)``, springs ``alpha + 4 beta`` plus ``gamma |d/dd eq. 9|`` where the
    repulsion acts (what the step control of the integration needs). ``floors`` ``(N,)``:
    each point's floor of ``d`` (default ``min_distance``; no repulsion where it reaches
    ``radius``), see :func:`repulsion_floors`."""
    attract = prm.alpha * (p0 - p)
    smooth = np.zeros_like(p)
    smooth[1:-1] = prm.beta * (p[:-2] + p[2:] - 2.0 * p[1:-1])
    d, direction = world.repulsion(p, prm.radius)
    repel = np.zeros_like(p)
    stiffness = np.full(len(p), prm.alpha + 4.0 * prm.beta)
    if floors is None:
        floors = np.full(len(p), prm.min_distance)
    near = np.flatnonzero((d < prm.radius) & (floors < prm.radius))
    if prm.gamma != 0 and len(near):
        terms = getattr(world, "repulsion_terms", None) if prm.repulsion is Repulsion.SUM \
            else None
        if terms is not None:  # outside the obstacles: the sum over them (inside: the way out)
            out = near[d[near] > 0]
            near = near[d[near] == 0]
            if len(out):
                dk, uk = terms(p[out], prm.radius)
                used = np.isfinite(dk)
                de = np.maximum(np.where(used, dk, prm.radius), floors[out, None])
                mag = np.where(used, _repel_magnitude(de, prm.radius), 0.0)
                slope = np.where(used, np.abs(_repel_slope(de, prm.radius)), 0.0)
                repel[out] = prm.gamma * np.einsum("nk,nkj->nj", mag, uk)
                stiffness[out] += prm.gamma * slope.sum(axis=1)
        de = np.maximum(d[near], floors[near])
        repel[near] = (prm.gamma * _repel_magnitude(de, prm.radius))[:, None] * direction[near]
        stiffness[near] += prm.gamma * np.abs(_repel_slope(de, prm.radius))
    return attract, smooth, repel, d, stiffness


# -- resampling ------------------------------------------------------------------------------
def resample_path(path: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Split every segment longer than ``spacing`` into equal pieces no longer than it.

    Returns ``(points (M, 2), source (M,))`` where ``source[i]`` is the (fractional) index
    along the input: vertex ``j`` of the input is ``source == j``. Input vertices are kept.
    ``M`` may be at most :data:`MAX_PATH_POINTS` (else :class:`ParameterError`, before
    anything is allocated).
    """
    p = np.asarray(path, float)
    seg = np.diff(p, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    pieces = np.maximum(np.ceil(length / spacing - 1e-9), 1)  # float: a tiny spacing overflows
    points = float(pieces.sum()) + 1
    if not points <= MAX_PATH_POINTS:
        total = float(length.sum())
        raise ParameterError(
            f"spacing {spacing:g} would resample the path ({total:.6g} long, {len(p)} points) "
            f"into {points:.3g} points, more than the limit of {MAX_PATH_POINTS:,}; use "
            f"spacing >= {total / (MAX_PATH_POINTS - len(p)):.3g}" if len(p) < MAX_PATH_POINTS
            else f"the path has {len(p):,} points, more than the limit of {MAX_PATH_POINTS:,}")
    pieces = pieces.astype(np.intp)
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
    params: RK4Params | str | None = None,
    *,
    margin: float = 0.0,
    invalid_input: InvalidInput | str = InvalidInput.RAISE,
    **overrides,
) -> tuple[np.ndarray, RK4Report]:
    """Smooth a path with the RK4 force field of the paper (eq. 6-9), keeping it valid and
    at least as clear of the obstacles as asked.

    Parameters
    ----------
    path
        ``(N, 2)`` points, map coordinates (cells) when ``grid_or_checker`` is a grid.
        Consecutive duplicate points are dropped first. Fewer than 3 distinct points (a
        single point, as ``plan`` returns for start == goal, or a single segment) are
        returned unchanged (``report.passthrough`` says so); no point at all, NaN or
        infinite values raise :class:`~improved_astar.errors.ParameterError`.
    grid_or_checker
        A :class:`GridMap` (point robot, exact checks; ``margin`` applies) or any
        :class:`~improved_astar.smoothing.checkers.PathChecker` (the OMPL stage's checker for
        footprints, :class:`improved_astar.ompl.rk4_stage.SpaceInformationChecker`).
    params
        :class:`RK4Params` or a preset name (``"default"``, ``"paper"``; default: the
        defaults).
    **overrides
        Fields of :class:`RK4Params` to change, e.g. ``gamma=0.0`` or ``min_clearance=0.8``.
    margin
        Clearance (cells, >= 0) a *valid* path keeps, for a grid (strictly more than it); a
        checker has its own. ``min_clearance`` is the constraint the smoothing keeps.
    invalid_input
        What to do when the input path itself is not valid (:class:`InvalidInput`):
        ``"raise"`` (:class:`~improved_astar.errors.PlanningError`, default),
        ``"passthrough"`` (return it unchanged, ``report.passthrough`` set) or ``"smooth"``
        (smooth anyway: every segment of the result is valid, or lies on an invalid segment
        of the input; so the result is never less valid than the input, and
        ``report.valid`` says whether it is valid everywhere).

    Returns
    -------
    smoothed : ndarray, shape (M, 2)
        ``M >= N`` (resampled), same end points, collision-free as a polyline.
    report : RK4Report

    Notes
    -----
    The clearance constraint (``min_clearance = c``; on a grid the exact distance to the
    closed obstacle squares, map border included): segment ``i`` of the resampled input
    has clearance ``e_i``; segment ``i`` of the result keeps at least ``min(c, e_i)``, as a
    continuous segment. So no part of the result is closer than ``c`` except where the
    input is, and there it is not closer than the input was. It is a constraint of the
    integration: after every RK4 step each segment closer than its target is pushed out
    along the normal from its nearest obstacle point (:data:`PROJECTION_SWEEPS` passes);
    the repair after the iterations checks it exactly and pulls any stretch still short of
    it back toward the input (``report.clearance_repairs``). By default ``c`` is the input's
    own clearance (0.5 cells for a grid path); pass ``min_clearance=0`` for a tighter,
    shorter path.

    Examples
    --------
    >>> import numpy as np
    >>> from improved_astar import GridMap
    >>> grid = GridMap(np.zeros((5, 5), bool))
    >>> smoothed, report = smooth_rk4([[0.5, 0.5], [4.5, 0.5], [4.5, 4.5]], grid)
    >>> smoothed[0].tolist(), smoothed[-1].tolist(), report.valid
    ([0.5, 0.5], [4.5, 4.5], True)
    """
    t0 = time.perf_counter()
    prm = as_params(params).replace(**overrides)
    policy = choice(InvalidInput, invalid_input, "invalid_input")
    world = (GridChecker(grid_or_checker, margin=margin) if isinstance(grid_or_checker, GridMap)
             else grid_or_checker)
    raw = _check_path(path)
    report = RK4Report(input_points=len(raw))
    keep = np.ones(len(raw), bool)
    keep[1:] = np.any(np.diff(raw, axis=0) != 0, axis=1)
    distinct = raw[keep]
    if len(distinct) < 3:
        report.passthrough = ("a single point: nothing to smooth" if len(distinct) == 1 else
                              "fewer than 3 distinct points: a single segment is already smooth")
        report.points = len(raw)
        report.valid = bool(world.points_valid(distinct).all() and world.segments_valid(
            raw, np.zeros(len(raw)), np.arange(len(raw) - 1)).all())
        report.time_s = time.perf_counter() - t0
        return raw.copy(), report

    p0, _ = resample_path(distinct, prm.spacing)
    p = smooth_resampled(p0, world, prm, policy, report)
    report.time_s = time.perf_counter() - t0
    return (raw.copy() if report.passthrough else p), report


def smooth_resampled(p0: np.ndarray, world: PathChecker, params: RK4Params,
                     invalid_input: InvalidInput, report: RK4Report) -> np.ndarray:
    """The smoother after resampling: input check, RK4 iterations and repair on ``p0``
    ``(M, 2)``, ``M >= 3`` (``params.spacing`` is not used here); fills ``report``. The
    OMPL stage calls this with its own resampling (it carries yaws along)."""
    m = len(p0)
    report.points = m
    if invalid_input is InvalidInput.SMOOTH:
        # Input segments are checked only where an output segment fails (the checks can be
        # the expensive part with an OMPL validity checker); -1 = not checked.
        input_ok = np.full(m - 1, -1, np.int8)
        report.input_valid = None
    else:
        input_ok = world.segments_valid(p0, np.zeros(m), np.arange(m - 1)).astype(np.int8)
        report.input_valid = bool(input_ok.all())
        if not report.input_valid:
            if invalid_input is InvalidInput.RAISE:
                bad = int(np.flatnonzero(input_ok == 0)[0])
                raise PlanningError(f"the input path is not collision-free (near point "
                                    f"{p0[bad]}); invalid_input='passthrough' returns it "
                                    "unchanged, 'smooth' smooths it without making it worse")
            report.passthrough = "the input path is not collision-free"
            report.valid = False
            return p0
    targets = clearance_targets(p0, world, params, input_ok)
    frame = None
    if targets is not None:
        convert = getattr(world, "frame_targets", None)
        frame = targets if convert is None else convert(p0, targets)
        report.min_clearance = float(targets.min())
    p = _integrate(p0, world, params, report, frame)
    return repair_path(p, p0, input_ok, world, report, params.fix_endpoints, targets)


def _integrate(p0, world, params: RK4Params, report, targets=None) -> np.ndarray:
    """The RK4 iterations: compiled when the checker's repulsion is a grid's, ``radius <= 1``
    and the targets are below one cell (one loop, no per-call overhead; the numpy version is
    hundreds of small array calls per iteration), else :func:`integrate_reference`. Both
    follow the same trajectory (the tests compare them)."""
    grid = getattr(world, "repulsion_grid", None)
    if grid is None or params.radius > 1.0:
        return integrate_reference(p0, world, params, report, targets)
    return _integrate_compiled(p0, grid, params, report, targets)


def _integrate_compiled(p0, grid: GridChecker, params: RK4Params, report,
                        targets=None) -> np.ndarray:
    from .._kernels.rk4 import rk4_integrate_grid

    step = float(params.step)
    tg = np.zeros(len(p0) - 1) if targets is None else np.ascontiguousarray(targets, float)
    p, iterations, change, min_step, changes, steps, diverged = rk4_integrate_grid(
        np.ascontiguousarray(p0, float), grid.padded_occupancy(), bool(grid.border_is_obstacle),
        float(params.alpha), float(params.beta), float(params.gamma), float(params.radius),
        repulsion_floors(targets, len(p0), params), step, int(params.max_iterations),
        float(params.threshold),
        bool(params.fix_endpoints), RK4_STABLE, RK4_LIMIT, step * MIN_STEP_FRACTION,
        params.repulsion is Repulsion.SUM, tg, PROJECTION_SWEEPS)
    if diverged:
        raise FloatingPointError("RK4 integration diverged; lower step or gamma")
    report.iterations = int(iterations)
    report.change_history = changes[:iterations].tolist()
    report.step_history = steps[:iterations].tolist()
    if iterations:
        report.final_change = float(change)
        report.converged = bool(change < params.threshold)
    report.min_step = float(min_step) if math.isfinite(min_step) else math.nan
    return p


def integrate_reference(p0: np.ndarray, world: PathChecker, params: RK4Params,
                        report: RK4Report, targets: np.ndarray | None = None) -> np.ndarray:
    """The RK4 iterations in numpy, for any checker; fills ``report``'s iteration fields and
    returns the integrated points ``(M, 2)``. ``targets`` ``(M - 1,)``: each segment's
    clearance in the path's frame, enforced after every step by the checker's ``project``
    (when it has one)."""
    step, max_iterations, threshold = params.step, params.max_iterations, params.threshold
    project = getattr(world, "project", None) if targets is not None else None

    floors = repulsion_floors(targets, len(p0), params)

    def force(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eq. 7-9 summed (zero at fixed end points) and each point's stiffness bound."""
        attract, smooth, repel, _, stiff = _forces(p, p0, world, params, floors)
        f = attract + smooth + repel
        if params.fix_endpoints:
            f[[0, -1]] = 0.0
        return f, stiff

    def allowed(stiff: np.ndarray) -> float:
        """Largest stable step for the whole path (one h for all points: eq. 6 as written)."""
        return float(np.clip(RK4_STABLE / stiff.max(), floor, step))

    p = p0.copy()
    min_step = math.inf
    floor = step * MIN_STEP_FRACTION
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
            if h * worst <= RK4_LIMIT or h <= floor:
                break
            h = max(RK4_STABLE / worst, floor)
        before = p
        p = p + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if not np.all(np.isfinite(p)):
            raise FloatingPointError("RK4 integration diverged; lower step or gamma")
        if project is not None:
            project(p, before, targets, params.fix_endpoints, PROJECTION_SWEEPS)
        # change = step * the largest point velocity (the displacement an h = step would
        # give), after the projection: a step the constraint undoes is no change.
        delta = p - before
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


def _check_path(path) -> np.ndarray:
    p = np.array(path, dtype=float, copy=True)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ParameterError(f"path must have shape (N, 2), got {p.shape}")
    if len(p) < 1:
        raise ParameterError("path has no points")
    if not np.all(np.isfinite(p)):
        raise ParameterError("path contains NaN or infinite coordinates")
    return p
