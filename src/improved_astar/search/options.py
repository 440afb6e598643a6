"""The search options, declared once: their names, values, defaults and checks.

Every other place (``plan``'s signature, :class:`~improved_astar.search.lattice.LatticeSearch`,
the OMPL planner, the CLI's ``choices``, the harness's configuration checks) derives from
here. An option accepts its enum member or the member's string value; anything else raises
:class:`~improved_astar.errors.ParameterError` naming the option and its values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._enum import Option, choice
from ..errors import ParameterError

__all__ = [
    "DEFAULT_ANYTIME_EPSILON",
    "DEFAULT_EPSILON",
    "DEFAULT_K",
    "Diagonal",
    "MAX_EPSILON",
    "MAX_K",
    "Heuristic",
    "Method",
    "Mode",
    "SearchOptions",
    "penalty_scale",
    "suboptimality_bound",
]

#: The angle-penalty scale the paper recommends (section 3.1, Table 1).
DEFAULT_K = 2.0
#: The largest penalty scale accepted. A 45-degree turn then already costs 250,000 cells of
#: length, so larger values change nothing but the rounding: the objective (length plus k
#: times the turn penalties, in float64) keeps the length to a few hundredths of a cell on the
#: largest map (``maps.MAX_CELLS``) and would, near k = 1e300, overflow to inf.
MAX_K = 1e6
#: Exact mode's suboptimality bound by default: optimal.
DEFAULT_EPSILON = 1.0
#: The first round's bound of an anytime search by default.
DEFAULT_ANYTIME_EPSILON = 3.0
#: The largest bound accepted (weighting the heuristic more is a greedy search already).
MAX_EPSILON = 1000.0


class Method(Option):
    """``astar``: basic A* (eq. 1-2, run as jump point search without corner cutting);
    ``textbook``: basic A* over every cell (eq. 1-2 as textbooks write it, open and closed
    cell states); ``improved``: the angle-change penalty (eq. 3-5); ``theta*``: any-angle
    Theta*; ``improved-theta*``: Theta* with the angle-change penalty at each vertex of its
    any-angle path; ``improved-visibility``: the same objective solved exactly on the
    visibility graph of cell centres, for small maps (both beyond the paper)."""

    ASTAR = "astar"
    TEXTBOOK = "textbook"
    IMPROVED = "improved"
    THETA_STAR = "theta*"
    IMPROVED_THETA_STAR = "improved-theta*"
    IMPROVED_VISIBILITY = "improved-visibility"


class Mode(Option):
    """How ``improved`` reads the penalty: ``exact`` (heading lattice, optimal for the
    penalised cost) or ``paper`` (eq. 3-5 literally: in the priority only)."""

    EXACT = "exact"
    PAPER = "paper"


class Diagonal(Option):
    """``no-corner-cutting``: a diagonal step needs both cells beside it free (the MovingAI
    rule); ``corner-cutting``: it needs only its target."""

    NO_CORNER_CUTTING = "no-corner-cutting"
    CORNER_CUTTING = "corner-cutting"


class Heuristic(Option):
    """``octile`` (the exact empty-grid distance), ``euclidean`` (the paper's eq. 2), or
    ``landmarks`` (the larger of octile and the map's differential heuristic)."""

    OCTILE = "octile"
    EUCLIDEAN = "euclidean"
    LANDMARKS = "landmarks"


def penalty_scale(k: object, name: str = "k") -> float:
    """The angle-penalty scale as a float in ``[0, MAX_K]``, else :class:`ParameterError`
    naming ``name`` and the range."""
    if isinstance(k, bool):
        raise ParameterError(f"{name} must be a number, got {k!r}")
    try:
        kf = float(k)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"{name} must be a number in [0, {MAX_K:g}], got {k!r}") from None
    if not (math.isfinite(kf) and 0 <= kf <= MAX_K):
        raise ParameterError(f"{name} must be a finite number in [0, {MAX_K:g}], got {k!r}")
    return kf


def suboptimality_bound(epsilon: object, name: str = "epsilon") -> float:
    """The suboptimality bound as a float in ``[1, MAX_EPSILON]``, else
    :class:`ParameterError`."""
    if isinstance(epsilon, bool):
        raise ParameterError(f"{name} must be a number, got {epsilon!r}")
    try:
        value = float(epsilon)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {epsilon!r}") from None
    if not 1.0 <= value <= MAX_EPSILON:  # (NaN fails too)
        raise ParameterError(f"{name} must be in [1, {MAX_EPSILON:g}], got {epsilon!r}")
    return value


@dataclass(frozen=True)
class SearchOptions:
    """The options of :func:`~improved_astar.search.plan`, validated on construction.

    Attributes
    ----------
    method : Method
        Which search (default ``improved``).
    k : float
        Penalty scale for ``improved``, ``improved-theta*`` and ``improved-visibility`` (in
        ``[0, MAX_K]``; default :data:`DEFAULT_K`); ignored otherwise.
    mode : Mode
        For ``improved``: ``exact`` (default) or ``paper``; ignored otherwise.
    diagonal : Diagonal
        The diagonal rule (default ``no-corner-cutting``).
    heuristic : Heuristic
        For ``astar``, ``textbook`` and paper mode (default ``octile``); the other searches
        use their own, and ``landmarks`` is refused for them.
    epsilon : float
        Exact mode's suboptimality bound in ``[1, MAX_EPSILON]`` (default 1: optimal): a
        weighted A* (the heuristic times epsilon, no state expanded twice) returns a path
        whose J is at most epsilon times the optimum, expanding fewer states. The other
        methods are optimal, so within any bound: they ignore it.
    """

    method: Method = Method.IMPROVED
    k: float = DEFAULT_K
    mode: Mode = Mode.EXACT
    diagonal: Diagonal = Diagonal.NO_CORNER_CUTTING
    heuristic: Heuristic = Heuristic.OCTILE
    epsilon: float = DEFAULT_EPSILON

    def __post_init__(self) -> None:
        for name in ("method", "diagonal", "heuristic", "k", "epsilon"):
            object.__setattr__(self, name, self.check(name, getattr(self, name)))
        if self.method is Method.IMPROVED:
            object.__setattr__(self, "mode", self.check("mode", self.mode))
        if self.heuristic is Heuristic.LANDMARKS and not (
                self.method in (Method.ASTAR, Method.TEXTBOOK) or (
                    self.method is Method.IMPROVED and self.mode is Mode.PAPER)):
            raise ParameterError("heuristic='landmarks' is for method='astar', 'textbook' and "
                                 "paper mode only")

    @staticmethod
    def check(name: str, value: object):
        """One option alone, checked and converted as construction does (a configuration
        file's value can so be pinned to its key); ``KeyError`` for an unknown name."""
        if name == "k":
            return penalty_scale(value)
        if name == "epsilon":
            return suboptimality_bound(value)
        kind = {"method": Method, "mode": Mode, "diagonal": Diagonal, "heuristic": Heuristic}
        return choice(kind[name], value, name)

    @property
    def corner_cutting(self) -> bool:
        return self.diagonal is Diagonal.CORNER_CUTTING
