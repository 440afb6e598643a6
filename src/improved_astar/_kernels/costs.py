"""Paper eq. 5, the angle cost, compiled: the one place it is written.

:mod:`improved_astar.search.costs` builds the turn tables of the searches from it (and maps it
over arrays); the any-angle kernels (:mod:`.improved_thetastar`, :mod:`.visibility`) call
:func:`shifted_angle_cost` for the real heading change at each vertex. (numba's cache does not
see an edit here from the kernels that call it: delete their ``__pycache__`` entries after
changing it.)
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def angle_cost_scalar(c: float) -> float:
    """Eq. 5 for one ``cos(theta)`` in [-1, 1]: ``2 e^(-c) - 1`` for c > 0, ``1 - c``
    otherwise."""
    if c > 0:
        return 2.0 * math.exp(-c) - 1.0
    return 1.0 - c


@njit(cache=True)
def shifted_angle_cost(cos_theta: float) -> float:
    """Eq. 5 shifted so that going straight on costs 0: ``angle_cost(cos) - angle_cost(1)``
    (0 at ``cos = 1``, 1.264 at 90 degrees, 2.264 for a reversal); ``cos`` is clipped to
    [-1, 1]. A compiled scalar function: the any-angle kernels call it.

    Examples
    --------
    >>> shifted_angle_cost(1.0), round(shifted_angle_cost(0.0), 3)
    (0.0, 1.264)
    """
    c = min(1.0, max(-1.0, cos_theta))
    return angle_cost_scalar(c) - angle_cost_scalar(1.0)
