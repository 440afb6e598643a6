"""Grid search: basic A*, the improved A* of the paper (paper and exact modes), Theta*, the
penalty on any-angle paths (improved Theta*, and solved exactly on the visibility graph), the
heading lattice the OMPL planner searches, and landmarks for repeated queries.

:func:`plan` (:mod:`.plan`) is the front end, :func:`plan_anytime` (:mod:`.anytime`) its
anytime exact mode; :mod:`.options` declares its options once;
:mod:`.costs` holds eq. 5 and the turn tables built from it; one module per search
(:mod:`.astar`, :mod:`.paper`, :mod:`.thetastar`, :mod:`.improved_thetastar`,
:mod:`.visibility`, :mod:`.lattice`) wraps its compiled kernel;
:mod:`.landmarks` builds the differential heuristic; :mod:`.moves` and :mod:`.padded` are the
geometry they share, :mod:`.scratch` the per-cell arrays kept between calls.
"""

from ..errors import InvalidGoal, InvalidStart, ParameterError, PlanningError
from .anytime import AnytimeSolution, plan_anytime
from .costs import angle_cost
from .landmarks import Landmarks, landmarks_for
from .lattice import LatticeResult, LatticeSearch
from .moves import heading_yaws, lattice_moves
from .options import DEFAULT_K, MAX_K, Diagonal, Heuristic, Method, Mode, SearchOptions
from .plan import PlanResult, plan

__all__ = [
    "AnytimeSolution",
    "DEFAULT_K",
    "Diagonal",
    "Heuristic",
    "InvalidGoal",
    "InvalidStart",
    "Landmarks",
    "LatticeResult",
    "LatticeSearch",
    "MAX_K",
    "Method",
    "Mode",
    "ParameterError",
    "PlanResult",
    "PlanningError",
    "SearchOptions",
    "angle_cost",
    "heading_yaws",
    "landmarks_for",
    "lattice_moves",
    "plan",
    "plan_anytime",
]
