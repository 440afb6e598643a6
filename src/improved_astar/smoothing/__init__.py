"""Path smoothing: the RK4 force field of the paper (eq. 6-9) and the exact obstacle
geometry it and the metrics rely on.

:mod:`.rk4` (:func:`smooth_rk4`, :class:`RK4Params` and its :data:`PRESETS`,
:class:`RK4Report`) integrates under the clearance constraint and repairs; :mod:`.checkers`
says what it asks of the world; :mod:`.distance` gives exact distances and continuous path
checks on a grid. The OMPL simplifier stage built on it is
:mod:`improved_astar.ompl.rk4_stage`.
"""

from .checkers import GridChecker, PathChecker
from .distance import DistanceField, distance_to_obstacles, path_is_free, segments_free
from .rk4 import (
    PRESETS,
    InvalidInput,
    Repulsion,
    RK4Params,
    RK4Report,
    force_terms,
    resample_path,
    smooth_rk4,
)

__all__ = [
    "DistanceField",
    "GridChecker",
    "InvalidInput",
    "PRESETS",
    "PathChecker",
    "RK4Params",
    "RK4Report",
    "Repulsion",
    "distance_to_obstacles",
    "force_terms",
    "path_is_free",
    "resample_path",
    "segments_free",
    "smooth_rk4",
]
