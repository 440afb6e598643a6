"""improved_astar: improved A* (angle-change penalty) and RK4 path smoothing for OMPL.

Data flow: map -> collision world -> search -> path -> smoothing -> metrics -> report.

The grid core (maps, search, metrics) imports eagerly and cheaply; names that need OMPL,
FCL or SciPy load on first use, so ``import improved_astar`` stays fast for grid users.
"""

from importlib import import_module

from .landmarks import Landmarks, landmarks_for
from .maps import GridMap, MapFormatError, load_map
from .scenarios import Scenario, load_scenarios
from .search import LatticeResult, LatticeSearch, PlanningError, PlanResult, angle_cost, plan

__version__ = "0.1.0"

_LAZY = {
    # obstacle distances and exact continuous checks (SciPy)
    "DistanceField": "distance",
    "distance_to_obstacles": "distance",
    "path_is_free": "distance",
    "segments_free": "distance",
    # collision world and OMPL validity (FCL, OMPL)
    "CollisionWorld": "collision",
    "FCLValidityChecker": "collision",
    "Footprint": "collision",
    "free_layers": "collision",
    # OMPL glue
    "array_to_path": "ompl_support",
    "make_space": "ompl_support",
    "make_space_information": "ompl_support",
    "path_to_array": "ompl_support",
    # the OMPL planner
    "ImprovedAStar": "planner",
    "LatticeAStar": "planner",
    # smoothing
    "RK4Report": "smoothing",
    "RK4Smoother": "smoothing",
    "simplify_path": "smoothing",
    "smooth_rk4": "smoothing",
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
    "GridMap",
    "Landmarks",
    "LatticeResult",
    "LatticeSearch",
    "MapFormatError",
    "PlanResult",
    "PlanningError",
    "Scenario",
    "angle_cost",
    "load_map",
    "landmarks_for",
    "load_scenarios",
    "plan",
    *_LAZY,
]
