"""The angle-change penalty made exact over any-angle paths: optimal J on the visibility graph
of cell centres (``method="improved-visibility"``; beyond the paper).

The paths are polylines through free cell centres whose segments are in line of sight (the
rule of Theta*: free cells only, a grid corner only between free cells unless corners may be
cut), and the objective is improved Theta*'s (:mod:`.improved_thetastar`) and exact mode's::

    J = length + k * sum over the vertices of (angleCost(cos theta) - angleCost(1))

**Exact**: A* over directed visibility edges (previous vertex, vertex), so the penalty of a
turn is known when it is paid, with the Euclidean distance to the goal as a consistent
heuristic; the path returned has the least J among all such polylines (checked against a plain
Dijkstra over the same graph in the tests). With ``k = 0`` it is the shortest any-angle path
through cell centres, which Theta* only approximates. It is not optimal among *all* polylines
(vertices are cell centres, not obstacle corners).

**Cost**: every pair of free cells is tested for line of sight and a state is a pair of cells,
``(V + 1) * V`` states of 17 bytes for V free cells, so it is for small maps:
:data:`MAX_VISIBILITY_CELLS` free cells at most (a 20 x 20 map has at most 400).
"""

from __future__ import annotations

import numpy as np

from .._kernels.visibility import visibility_astar
from ..errors import ParameterError

__all__ = ["MAX_VISIBILITY_CELLS", "visibility_search"]

#: The most free cells the visibility search takes: (V + 1) V states of 17 bytes are then
#: 71 MB, and the line-of-sight tests V^2 / 2 = 2.1 million.
MAX_VISIBILITY_CELLS = 2048


def visibility_search(free: np.ndarray, row_width: int, start: int, goal: int, *,
                      corner_cutting: bool, k: float):
    """The optimal J path on the visibility graph of the free cell centres.

    Parameters
    ----------
    free : ndarray, shape (P,), uint8
        The padded, flattened free mask (:func:`~improved_astar.search.padded.padded_free`).
    row_width : int
        Columns of the padded grid.
    start, goal : int
        Flat indices of free cells.
    corner_cutting : bool
        Whether a segment may pass through a grid corner between two blocked cells.
    k : float
        The penalty scale (checked by the caller, in ``[0, MAX_K]``).

    Returns
    -------
    tuple
        ``(waypoint_flat_indices (N,), J, expansions)``; ``(empty, inf, expansions)`` without
        a path.

    Raises
    ------
    ParameterError
        When the map has more than :data:`MAX_VISIBILITY_CELLS` free cells.
    """
    cells = int(np.count_nonzero(free))
    if cells > MAX_VISIBILITY_CELLS:
        raise ParameterError(f"method='improved-visibility' takes maps of at most "
                             f"{MAX_VISIBILITY_CELLS} free cells (this one has {cells}); use "
                             f"'improved-theta*' on larger maps")
    idx, cost, expansions = visibility_astar(free, row_width, start, goal, corner_cutting,
                                             float(k))
    return _without_collinear(idx, row_width), cost, expansions


def _without_collinear(idx: np.ndarray, row_width: int) -> np.ndarray:
    """The waypoints without those where the path goes exactly straight on: such a vertex
    costs no penalty, so a path through it ties with the one past it (up to rounding) and
    either may come out of the search; the same polyline, fewer points."""
    if len(idx) < 3:
        return idx
    x, y = idx % row_width, idx // row_width
    ax, ay = x[1:-1] - x[:-2], y[1:-1] - y[:-2]
    bx, by = x[2:] - x[1:-1], y[2:] - y[1:-1]
    straight = (ax * by - ay * bx == 0) & (ax * bx + ay * by > 0)
    return idx[np.concatenate([[True], ~straight, [True]])]
