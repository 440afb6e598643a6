"""The OMPL layer: the core of :mod:`improved_astar` adapted to OMPL (PyPI ``ompl`` 2.x).

* :mod:`.spaces`: SE2 / RealVector(2) spaces for a grid, state and path conversions;
  :mod:`.space_information`: a set-up space information with a validity checker;
* :mod:`.collision`: robot footprints and FCL obstacle worlds; :mod:`.validity`: the OMPL
  validity checkers (grid cells, FCL with a real ``clearance()``); :mod:`.occupancy`: the
  lattice occupancy from an FCL world;
* :mod:`.planner`: ``ImprovedAStar``, the improved A* as an ``ob.Planner``;
  :mod:`.grid_planner`: ``plan()``'s grid searches as an ``ob.Planner`` (for the harness);
* :mod:`.rk4_stage`: the RK4 smoother as a path-simplifier stage; :mod:`.pipelines`: any
  sequence of simplifier stages.

This is the only part of the package, besides the ``bench`` harness, that imports OMPL.
"""

from .collision import CollisionWorld, Footprint
from .grid_planner import GridSearchPlanner
from .occupancy import free_layers
from .pipelines import STAGES, SimplifyReport, Stage, StageResult, simplify_path
from .planner import ImprovedAStar, LatticeAStar
from .rk4_stage import RK4Smoother, SpaceInformationChecker
from .space_information import make_space_information
from .spaces import (
    array_to_path,
    make_space,
    make_state,
    path_to_array,
    space_kind,
    state_to_array,
)
from .validity import FCLValidityChecker, GridValidityChecker

__all__ = [
    "STAGES",
    "CollisionWorld",
    "FCLValidityChecker",
    "Footprint",
    "GridSearchPlanner",
    "GridValidityChecker",
    "ImprovedAStar",
    "LatticeAStar",
    "RK4Smoother",
    "SimplifyReport",
    "SpaceInformationChecker",
    "Stage",
    "StageResult",
    "array_to_path",
    "free_layers",
    "make_space",
    "make_space_information",
    "make_state",
    "path_to_array",
    "simplify_path",
    "space_kind",
    "state_to_array",
]
