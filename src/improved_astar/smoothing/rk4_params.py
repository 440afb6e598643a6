"""The RK4 smoother's parameters, declared once: :class:`RK4Params` (each default and why,
below), the valid range of each (:data:`PARAMETER_RANGES`, :data:`MAX_ITERATIONS`,
:data:`MAX_PATH_POINTS`), the named sets (:data:`PRESETS`), how eq. 9 meets the obstacles
(:class:`Repulsion`) and the bounds of the step control that the ranges derive from
(:data:`RK4_STABLE`, :data:`RK4_LIMIT`, :data:`MIN_STEP_FRACTION`).

Contract: an :class:`RK4Params` exists only validated; a value outside its range raises
:class:`~improved_astar.errors.ParameterError` naming the parameter and its range.
:func:`as_params` turns what a caller may pass (an :class:`RK4Params`, a preset name or None)
into one. The integration that uses them is :mod:`improved_astar.smoothing.rk4`, where the
maps quoted below are described.

Presets (:data:`PRESETS`): ``default`` is :class:`RK4Params` as declared (the constraint on,
``min_clearance=None``); ``paper`` is eq. 6-9 as the paper writes them and the reproduction
runs them (``min_clearance=0``). Both share the paper's gains and the choices below.

The choices the paper leaves open, each a parameter of
:func:`~improved_astar.smoothing.rk4.smooth_rk4`:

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
    3.1 % on 20 of the maps of :mod:`.rk4`, mean clearance +0.01 cells). Grid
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
    ``r = 0.5`` the two gave nearly the same paths on the 100 maps of :mod:`.rk4` (no point
    more than 0.007 cells apart). In a polygon world
    (:class:`~improved_astar.ompl.rk4_stage.SpaceInformationChecker` with ``world=``) it is
    the nearest polygon, from exact 2-D distances (shapely; python-fcl's GJK distances are
    unreliable, see :mod:`improved_astar.ompl.collision`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .._enum import Option, choice
from ..errors import ParameterError

__all__ = [
    "MAX_ITERATIONS",
    "MAX_PATH_POINTS",
    "MIN_STEP_FRACTION",
    "PARAMETER_RANGES",
    "PRESETS",
    "RK4_LIMIT",
    "RK4_STABLE",
    "RK4Params",
    "Repulsion",
    "as_params",
]

#: RK4's stability interval on the negative real axis ends near -2.785; aim at 2.5, accept
#: up to 2.75 when the stages turn out stiffer than the start.
RK4_STABLE = 2.5
RK4_LIMIT = 2.75
#: The step is never reduced below this fraction of ``step`` (bounded work per iteration).
MIN_STEP_FRACTION = 1e-3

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
        The clearance constraint (in [0, 1e3], path units; see :func:`~.rk4.smooth_rk4`): no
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
        stiffest = RK4_STABLE / MIN_STEP_FRACTION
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
