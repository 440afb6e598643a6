"""improved_astar: improved A* (angle-change penalty) and RK4 path smoothing for OMPL.

Data flow: map -> search -> path -> smoothing -> metrics -> report. The core (``maps``,
``search``, ``smoothing``, ``metrics``, ``plotting``) never imports OMPL; ``improved_astar.ompl``
adapts it to OMPL (spaces, the FCL validity checker, the ``ImprovedAStar`` planner, the RK4
simplifier stage) and ``improved_astar.bench`` is the benchmark harness on top.

The grid core imports eagerly and cheaply; names that need OMPL, FCL or SciPy load on first
use, so ``import improved_astar`` stays fast for grid users.
"""

from importlib import import_module

from .errors import (
    ImprovedAStarError,
    InvalidGoal,
    InvalidStart,
    MapFormatError,
    ParameterError,
    PlanningError,
)
from .maps import GridMap, Scenario, load_map, load_scenarios
from .search import (
    DEFAULT_K,
    AnytimeSolution,
    Diagonal,
    Heuristic,
    Landmarks,
    LatticeResult,
    LatticeSearch,
    Method,
    Mode,
    PlanResult,
    angle_cost,
    landmarks_for,
    plan,
    plan_anytime,
)

__version__ = "0.1.0"

_LAZY = {
    # obstacle distances and exact continuous checks (SciPy)
    "DistanceField": "smoothing.distance",
    "distance_to_obstacles": "smoothing.distance",
    "path_is_free": "smoothing.distance",
    "segments_free": "smoothing.distance",
    # the RK4 smoother (SciPy)
    "RK4Params": "smoothing.rk4",
    "RK4Report": "smoothing.rk4",
    "smooth_rk4": "smoothing.rk4",
    # OMPL: spaces and conversions
    "array_to_path": "ompl.spaces",
    "make_space": "ompl.spaces",
    "make_space_information": "ompl.space_information",
    "path_to_array": "ompl.spaces",
    # OMPL: collision world and validity (FCL)
    "CollisionWorld": "ompl.collision",
    "Footprint": "ompl.collision",
    "FCLValidityChecker": "ompl.validity",
    "free_layers": "ompl.occupancy",
    # OMPL: the planner and the simplifier stages
    "ImprovedAStar": "ompl.planner",
    "LatticeAStar": "ompl.planner",
    "RK4Smoother": "ompl.rk4_stage",
    "simplify_path": "ompl.pipelines",
}


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'improved_astar' has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "AnytimeSolution",
    "DEFAULT_K",
    "Diagonal",
    "GridMap",
    "Heuristic",
    "ImprovedAStarError",
    "InvalidGoal",
    "InvalidStart",
    "Landmarks",
    "LatticeResult",
    "LatticeSearch",
    "MapFormatError",
    "Method",
    "Mode",
    "ParameterError",
    "PlanResult",
    "PlanningError",
    "Scenario",
    "angle_cost",
    "landmarks_for",
    "load_map",
    "load_scenarios",
    "plan",
    "plan_anytime",
    *_LAZY,
]
