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

The clearance constraint (``min_clearance = c``, :func:`smooth_rk4`): segment ``i`` of the
result is at least ``min(c, e_i)`` from the obstacles, ``e_i`` the clearance of segment ``i``
of the (resampled) input, as a continuous segment: never closer than ``c`` except where the
input already is, and there never closer than the input. Default ``c``: the input's own
clearance (its minimum), so a grid path keeps 0.5 cells; ``0`` switches it off (the paper's
behaviour, a shorter and tighter path). It is part of the integration: after every RK4 step
each segment closer than its target is pushed out along the normal from its nearest obstacle
point, and a segment that pushes cannot settle (two constraints meeting exactly, e.g. a gap
exactly ``2 c`` wide) has its step there shortened (its end points pulled toward the points
before the step, which met the constraint): see
:func:`improved_astar._kernels.rk4.project_clearance`. Below its target a point is the
projection's business, so there eq. 9 is held at its value at the target
(:func:`repulsion_floors`): otherwise the RK4 stages, which are not projected, run into a
stiff wall inside the constraint and collapse the step (to its 1/1000 floor on grid paths:
20 ms a 20 x 20 path instead of 2.8 ms, for paths 3.2 % shorter instead of 3.1 %). On a grid
this is exact (distances to the squares, map border included; "at least" to 1e-9 cells of
float round-off); through
another checker it needs ``segments_clearance`` and ``project``
(:class:`~improved_astar.smoothing.checkers.PathChecker`).

Presets (:data:`PRESETS`): ``default`` is :class:`RK4Params` as declared (the constraint on,
``min_clearance=None``); ``paper`` is eq. 6-9 as the paper writes them and the reproduction
runs them (``min_clearance=0``). Both share the paper's gains and the choices below.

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
    Half the narrowest gap between two obstacle squares that do not touch (one cell). With
    the nearest obstacle (below) the repulsion's direction flips on the centre line of a
    corridor; with ``r <= 0.5`` the force is already zero there and points settle, with a
    larger ``r`` they chatter from wall to wall (with ``r = 1`` and no constraint paths got
    longer and never converged; ``r = 0.6`` with the constraint: 2.8 % shorter instead of
    3.1 % on 20 of the maps above, mean clearance +0.01 cells). Grid
    paths run through cell centres, half a cell from the walls they follow, so they start
    with no repulsion; it acts where the springs pull the path toward an obstacle, which is
    the role the paper gives it (keep the path out). ``repulsion="sum"`` allows a larger
    ``r`` (see below).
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
    ``change`` = the largest displacement of any point in one iteration (after the
    constraint's projection: a step it undoes is no change), in cells, scaled by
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
The sum over obstacles in eq. 9 (``repulsion``)
    ``"nearest"`` (default): on a grid the blocked squares form one obstacle set and ``d``,
    ``d_vec`` are its exact distance and direction (:mod:`improved_astar.smoothing.distance`).
    ``"sum"``: eq. 9 summed over every blocked cell's square closer than ``r`` (the compiled
    loop for ``r <= 1``): the two walls of a corridor cancel on its centre line, so larger
    radii settle, but one straight wall counts once or twice depending on where the point is
    along it (twice where the foot of the perpendicular is near a cell boundary). At
    ``r = 0.5`` the two gave nearly the same paths on the 100 maps above (no point more than
    0.007 cells apart). In a polygon world
    (:class:`~improved_astar.ompl.rk4_stage.SpaceInformationChecker` with ``world=``) it is
    the nearest polygon, from exact 2-D distances (shapely; python-fcl's GJK distances are
    unreliable, see :mod:`improved_astar.ompl.collision`).

The guarantee (after the iterations): the paper corrects points inside obstacles by linear
interpolation between their valid neighbours; this is done first. Then every segment is
checked as a continuous curve (exactly on a grid, through the validity checker at a fine
resolution otherwise), and against its clearance target. On each stretch that still fails
the points are pulled back toward the (resampled) input,
``P = P_in + lam * (P_smoothed - P_in)`` with ``lam`` halved round by round (and tapered
over a few neighbours to avoid kinks) until it passes; ``lam = 0`` is the input itself, so
the result is never less valid than the input. End points are kept. With the constraint in
the integration the clearance part of this is a safety net (``report.clearance_repairs``:
0 on the 100 maps above).

Speed: when the checker's ``repulsion_grid`` is a grid (a :class:`GridMap`, or the OMPL
stage with a grid) and ``radius <= 1``, the iterations run as one compiled loop
(:mod:`improved_astar._kernels.rk4`); every other checker gets the numpy
:func:`integrate_reference`, which the tests hold the compiled loop to (same trajectory to
~1e-9). The constraint costs time: on the 100 maps above 2.8 ms a path against 1.4 ms
without it (the ``paper`` preset; the projection runs after every step).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import grey_erosion

from .._enum import Option, choice
from ..errors import ParameterError, PlanningError
from ..maps import GridMap
from .checkers import GridChecker, PathChecker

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
# A segment meets its clearance target when within this of it (the exact distances of the
# input that set the targets are computed the same way, so the input always passes).
_CLEARANCE_EPS = 1e-9

#: The most iterations one call may run (a thousand times the paper's 100; each costs time
#: in proportion to the points).
MAX_ITERATIONS = 100_000
#: The most points a path may have after resampling (time and memory grow with them).
MAX_PATH_POINTS = 1_000_000
#: The valid range of each real parameter of :class:`RK4Params`: ``(low, high, low
#: included, high included)``. The bounds keep every force and stiffness of eq. 7-9 finite
#: (gains up to 1e3 with ``d >= min_distance >= 1e-6``); besides, the springs must be stable
#: at the smallest step: ``step * (alpha + 4 beta) <= 2500``.
PARAMETER_RANGES: dict[str, tuple[float, float, bool, bool]] = {
    "alpha": (0.0, 1e3, True, True),
    "beta": (0.0, 1e3, True, True),
    "gamma": (0.0, 1e3, True, True),
    "radius": (0.0, 1e3, False, True),
    "step": (0.0, 1e3, False, True),
    "threshold": (0.0, 1e3, True, True),
    "spacing": (0.0, math.inf, False, True),
    "min_distance": (1e-6, 1e3, True, False),
    "min_clearance": (0.0, 1e3, True, True),
}
#: Passes of pushes of the projection after each RK4 step (a push away from one obstacle can
#: bring a segment closer to another); what they leave is pulled toward the input (see
#: :func:`improved_astar._kernels.rk4.project_clearance`).
#: Inside the iterations the projection counts a segment as meeting its target within
#: ``STEP_SLACK`` (cells) of it: where two constraints meet exactly (a gap exactly as wide as
#: the target) pushes converge only geometrically, and a step short by less is not worth
#: undoing. After the last step one exact projection (``FINAL_SLACK``; the repair's check
#: accepts 1e-9) settles those with pulls toward the input.
STEP_SLACK = 1e-10
FINAL_SLACK = 1e-10
PROJECTION_SWEEPS = 64


class Repulsion(Option):
    """How eq. 9 meets the obstacles: ``sum`` over every obstacle (on a grid: every blocked
    cell's square) closer than ``r``, the sum sign of eq. 9 (forces from the two walls of a
    corridor cancel on its centre line), or only the ``nearest`` obstacle point (the union
    of the squares as one obstacle; its direction flips on a corridor's centre line)."""

    SUM = "sum"
    NEAREST = "nearest"


# -- the parameters ------------------------------------------------------------------------
@dataclass(frozen=True)
class RK4Params:
    """The smoother's parameters, validated on construction (each default and why: the
    module documentation). Lengths are in the path's units (cells on a grid).

    Attributes
    ----------
    alpha, beta, gamma : float
        Eq. 7, 8, 9 gains (in [0, 1e3]; the paper's 0.1, 0.3, 0.6).
    radius : float
        Detection radius ``r`` of eq. 9 (in (0, 1e3]).
    step : float
        RK4 step ``h`` (in (0, 1e3]), reduced where the repulsion is stiff; the springs must
        be stable at its smallest value, ``step * (alpha + 4 beta) <= 2500``.
    max_iterations : int
        Iteration limit (in [0, :data:`MAX_ITERATIONS`]).
    threshold : float
        Convergence: stop when the change is below it (in [0, 1e3]).
    spacing : float
        Resampling: longer input segments are split (> 0; ``inf``: no resampling); the
        resampled path may have at most :data:`MAX_PATH_POINTS` points.
    fix_endpoints : bool
        Keep start and goal in place.
    min_distance : float
        Floor of ``d`` in eq. 9 (in [1e-6, ``radius``)).
    repulsion : Repulsion or str
        ``"sum"`` (eq. 9 summed over the obstacles within ``radius``) or ``"nearest"`` (the
        nearest obstacle point only), see :class:`Repulsion`.
    min_clearance : float or None
        The clearance constraint (in [0, 1e3], path units; see :func:`smooth_rk4`): no
        segment of the result comes closer than this to an obstacle, except where the
        input itself is closer, and there it is not closer than the input. ``None``
        (default): the input's own clearance (its minimum over the whole path); ``0``: no
        constraint.

    :data:`PRESETS` holds ``"default"`` (these values) and ``"paper"`` (eq. 6-9 as the
    reproduction runs them); ``RK4Params.preset("paper")``.

    The ranges are :data:`PARAMETER_RANGES`; a value outside raises
    :class:`~improved_astar.errors.ParameterError` naming the parameter and its range.

    Examples
    --------
    >>> RK4Params(gamma=0.0).replace(beta=0.5).beta
    0.5
    """

    alpha: float = 0.1
    beta: float = 0.3
    gamma: float = 0.6
    radius: float = 0.5
    step: float = 1.0
    max_iterations: int = 100
    threshold: float = 0.01
    spacing: float = 1.0
    fix_endpoints: bool = True
    min_distance: float = 0.05
    repulsion: Repulsion = Repulsion.NEAREST
    min_clearance: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "repulsion", choice(Repulsion, self.repulsion, "repulsion"))
        for name, (low, high, low_in, high_in) in PARAMETER_RANGES.items():
            v = getattr(self, name)
            if name == "min_clearance" and v is None:
                continue
            inside = _is_number(v) and not math.isnan(v) and (
                (low <= v if low_in else low < v) and (v <= high if high_in else v < high))
            if not inside:
                interval = f"{'[' if low_in else '('}{low:g}, {high:g}{']' if high_in else ')'}"
                hint = " (inf: no resampling)" if name == "spacing" else ""
                raise ParameterError(f"{name} must be a number in {interval}{hint}, got {v!r}")
        if self.min_distance >= self.radius:
            raise ParameterError(f"min_distance ({self.min_distance}) must be < radius "
                                 f"({self.radius})")
        stiffest = _RK4_STABLE / _MIN_STEP_FRACTION
        if self.step * (self.alpha + 4.0 * self.beta) > stiffest:
            raise ParameterError(
                f"step * (alpha + 4 beta) = {self.step * (self.alpha + 4.0 * self.beta):g} must "
                f"be <= {stiffest:g}: the springs would be unstable even at the smallest step")
        mi = self.max_iterations
        if (isinstance(mi, bool) or not isinstance(mi, int | np.integer)
                or not 0 <= mi <= MAX_ITERATIONS):
            raise ParameterError(f"max_iterations must be an integer in [0, {MAX_ITERATIONS}], "
                                 f"got {mi!r}")
        if not isinstance(self.fix_endpoints, bool | np.bool_):
            raise ParameterError(f"fix_endpoints must be True or False, got "
                                 f"{self.fix_endpoints!r}")

    def replace(self, **changes) -> RK4Params:
        """A copy with ``changes`` (validated); an unknown name raises ``TypeError``, as an
        unknown keyword argument does."""
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise TypeError(f"unknown RK4 parameter(s) {sorted(unknown)}; valid: "
                                 f"{sorted(f.name for f in dataclasses.fields(self))}")
        return dataclasses.replace(self, **changes)

    @classmethod
    def preset(cls, name: str) -> RK4Params:
        """The preset called ``name`` (:data:`PRESETS`); an unknown name raises
        :class:`~improved_astar.errors.ParameterError` listing them."""
        try:
            return PRESETS[name]
        except (KeyError, TypeError):
            raise ParameterError(f"unknown RK4 preset {name!r}; presets: "
                                 f"{', '.join(PRESETS)}") from None


def as_params(params: RK4Params | str | None) -> RK4Params:
    """``params`` as :class:`RK4Params`: itself, a preset by name, or the defaults."""
    if params is None:
        return RK4Params()
    if isinstance(params, str):
        return RK4Params.preset(params)
    if not isinstance(params, RK4Params):
        raise ParameterError(f"params must be RK4Params or a preset name "
                             f"({', '.join(PRESETS)}), got {type(params).__name__}")
    return params


def _is_number(v) -> bool:
    return isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)


#: Named parameter sets. ``default``: :class:`RK4Params` as declared (the clearance-aware
#: smoother). ``paper``: eq. 6-9 literally as the reproduction runs them: the paper's gains,
#: iterations and threshold, the repulsion from the nearest obstacle with ``r = 0.5`` (a grid
#: path, half a cell from the walls it follows, starts outside it), no clearance constraint
#: (only the paper's correction of points inside obstacles, and our continuous repair).
PRESETS: dict[str, RK4Params] = {
    "default": RK4Params(),
    "paper": RK4Params(radius=0.5, repulsion=Repulsion.NEAREST, min_clearance=0.0),
}


class InvalidInput(Option):
    """What the smoother does with an input path that is not valid itself: ``raise``
    (:class:`~improved_astar.errors.PlanningError`), ``passthrough`` (return it unchanged) or
    ``smooth`` (smooth it without making it worse anywhere)."""

    RAISE = "raise"
    PASSTHROUGH = "passthrough"
    SMOOTH = "smooth"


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
    output point's final ``lam`` (1 = as smoothed, 0 = on the input); ``min_clearance``:
    the smallest clearance target of the constraint (0: none), in the checker's clearance
    units; ``clearance_repairs``: segments the integration left short of their target, which
    the repair pulled back toward the input.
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
    min_clearance: float = 0.0
    clearance_repairs: int = 0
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


def clearance_targets(p0: np.ndarray, world: PathChecker, params: RK4Params,
                      input_ok: np.ndarray | None = None) -> np.ndarray | None:
    """Each segment's clearance target ``(M - 1,)`` in the checker's clearance units,
    ``min(c, e_i)`` (see :func:`smooth_rk4`), or None when there is no constraint (``c = 0``,
    or a checker without ``segments_clearance``). Segments known invalid get 0."""
    c = params.min_clearance
    measure = getattr(world, "segments_clearance", None)
    if c == 0 or measure is None:
        return None
    m = len(p0)
    # Only distances up to the target matter (a search radius, not the whole map). For the
    # input's own clearance, its minimum: no segment is farther than its end points, so the
    # smallest point distance bounds it.
    limit = float(c) if c is not None else math.inf
    bound = getattr(world, "points_clearance_bound", None)
    if c is None and bound is not None:
        limit = float(bound(p0))
    clear = np.asarray(measure(p0, np.zeros(m), np.arange(m - 1), limit), float)
    if input_ok is not None:
        clear = np.where(input_ok == 0, 0.0, clear)
    if c is None:  # the input's own clearance: the smallest (exact, it is below the bound)
        limit = float(clear.min())
        if not math.isfinite(limit) or limit <= 0:
            return None
    targets = np.minimum(clear, limit)
    return targets if np.any(targets > 0) else None


def repulsion_floors(targets: np.ndarray | None, m: int, params: RK4Params) -> np.ndarray:
    """Each point's floor of ``d`` in eq. 9 ``(m,)``: ``min_distance``, and under the
    clearance constraint the smaller target of the point's two segments (path units). Below
    its target a point is the projection's business: eq. 9 there would only be a stiff wall
    inside the constraint that the RK4 stages run into, collapsing the step (to the 1/1000
    floor on grid paths) without moving the result. With ``r`` at or below the target
    (the default ``r = 0.5`` and a grid path's 0.5) the repulsion is then off there."""
    floors = np.full(m, float(params.min_distance))
    if targets is not None:
        vertex = np.minimum(np.concatenate([[targets[0]], targets]),
                            np.concatenate([targets, [targets[-1]]]))
        floors = np.maximum(floors, vertex)
    return floors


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
    return _repair(p, p0, input_ok, world, report, params.fix_endpoints, targets)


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
        bool(params.fix_endpoints), _RK4_STABLE, _RK4_LIMIT, step * _MIN_STEP_FRACTION,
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


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs ``[start, stop)`` of True in a 1-D bool array."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def _repair(p, p0, input_ok, world, report, fixed, targets=None) -> np.ndarray:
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
    # 2. Continuous check (validity, and the clearance targets); pull failing stretches back
    #    toward the input until they pass. The input passes by construction (its own
    #    clearance bounds each target), so this ends.
    smoothed = p.copy()
    lam = np.ones(m)
    taper = 3
    cone = -np.abs(np.arange(-taper, taper + 1)) / (taper + 1.0)
    check = np.arange(m - 1)
    seg_ok = np.ones(m - 1, bool)
    clear_ok = np.ones(m - 1, bool)
    constrained = (np.zeros(m - 1, bool) if targets is None else targets > 0)
    rounds = 0
    while True:
        current = p0 + lam[:, None] * (smoothed - p0)
        seg_ok[check] = world.segments_valid(current, lam, check)
        need = check[constrained[check] & seg_ok[check]]
        if len(need):
            got = world.segments_clearance(current, lam, need, float(targets[need].max()))
            ok = np.asarray(got) >= targets[need] - _CLEARANCE_EPS
            if rounds == 0:
                report.clearance_repairs = int(np.count_nonzero(~ok))
            clear_ok[need] = ok
        clear_ok[check[~seg_ok[check]]] = True  # invalid: repaired as such
        # Acceptable: valid, or exactly an (invalid) input segment - never worse than it.
        on_input = (lam[:-1] == 0) & (lam[1:] == 0)
        unknown = np.flatnonzero(~seg_ok & on_input & (input_ok < 0))
        if len(unknown):
            input_ok[unknown] = world.segments_valid(p0, np.zeros(m), unknown)
        bad_seg = np.flatnonzero((~seg_ok & ~(on_input & (input_ok == 0)))
                                 | (~clear_ok & ~on_input))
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


def _check_path(path) -> np.ndarray:
    p = np.array(path, dtype=float, copy=True)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ParameterError(f"path must have shape (N, 2), got {p.shape}")
    if len(p) < 1:
        raise ParameterError("path has no points")
    if not np.all(np.isfinite(p)):
        raise ParameterError("path contains NaN or infinite coordinates")
    return p


