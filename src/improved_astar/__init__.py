"""improved_astar: improved A* (angle-change penalty) and RK4 path smoothing for OMPL.

Data flow: map -> collision world -> search -> path -> smoothing -> metrics -> report.
"""

from .collision import CollisionWorld, FCLValidityChecker, Footprint, free_layers
from .distance import DistanceField, distance_to_obstacles, path_is_free, segments_free
from .maps import GridMap, MapFormatError, load_map
from .ompl_support import array_to_path, make_space, make_space_information, path_to_array
from .planner import ImprovedAStar, LatticeAStar
from .scenarios import Scenario, load_scenarios
from .search import LatticeResult, LatticeSearch, PlanningError, PlanResult, angle_cost, plan
from .smoothing import RK4Report, RK4Smoother, simplify_path, smooth_rk4

__version__ = "0.1.0"

__all__ = [
    "DistanceField",
    "distance_to_obstacles",
    "path_is_free",
    "segments_free",
    "RK4Report",
    "RK4Smoother",
    "simplify_path",
    "smooth_rk4",
    "GridMap",
    "LatticeResult",
    "LatticeSearch",
    "MapFormatError",
    "PlanResult",
    "PlanningError",
    "Scenario",
    "angle_cost",
    "load_map",
    "load_scenarios",
    "plan",
    "array_to_path",
    "make_space",
    "make_space_information",
    "path_to_array",
    "CollisionWorld",
    "FCLValidityChecker",
    "Footprint",
    "free_layers",
    "ImprovedAStar",
    "LatticeAStar",
]
