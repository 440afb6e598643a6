"""What one call of the RK4 smoother did: :class:`RK4Report`, filled by the integration
(:mod:`improved_astar.smoothing.rk4`: iterations, change, steps) and by the repair
(:mod:`improved_astar.smoothing.repair`: corrections, blend, validity), returned by
:func:`~improved_astar.smoothing.rk4.smooth_rk4` and kept by the OMPL stage as
``RK4Smoother.last_report``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["RK4Report"]


@dataclass
class RK4Report:
    """What :func:`~improved_astar.smoothing.rk4.smooth_rk4` did.

    ``iterations``: RK4 iterations run; ``final_change``: the last iteration's change (see
    :mod:`improved_astar.smoothing.rk4_params`); ``converged``: ``final_change < threshold``;
    ``input_points`` / ``points``: before and after resampling; ``interpolated``: points inside
    obstacles replaced by linear interpolation (the paper's correction); ``pulled_back``: points
    moved part of the way back toward the input to repair a stretch; ``reverted``: points put
    back on the input; ``repair_rounds``: validity rounds needed; ``valid``: the output passed
    the continuous check; ``input_valid``: the input passed it (``None``: not fully checked,
    which ``invalid_input="smooth"`` does only where needed); ``min_step``: the smallest RK4
    step used; ``passthrough``: why the input was returned unchanged, or ``None``; ``blend``:
    each output point's final ``lam`` (1 = as smoothed, 0 = on the input); ``min_clearance``:
    the smallest clearance target of the constraint (0: none), in the checker's clearance units;
    ``clearance_repairs``: segments the integration left short of their target, which the repair
    pulled back toward the input.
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
