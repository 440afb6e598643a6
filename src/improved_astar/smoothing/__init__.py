"""Path smoothing: the RK4 force field of the paper (eq. 6-9) and the exact obstacle
geometry it and the metrics rely on.

:mod:`.rk4` (:func:`smooth_rk4`) integrates eq. 6-9 under the clearance constraint and
repairs; :mod:`.rk4_params` declares its parameters (:class:`RK4Params` and its
:data:`PRESETS`), :mod:`.rk4_report` what it reports (:class:`RK4Report`), :mod:`.clearance`
the constraint (the targets, eq. 9 held at them), :mod:`.repair` the guarantee after the
iterations; :mod:`.checkers` says what it asks of the world; :mod:`.distance` gives exact
distances and continuous path checks on a grid. The OMPL simplifier stage built on it is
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
