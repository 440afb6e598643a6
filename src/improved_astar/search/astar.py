"""Basic A* (paper eq. 1-2): 8-connected, cardinal step 1, diagonal step sqrt(2); returns the
exact shortest path (the MovingAI optimum under the no-corner-cutting rule).

Without corner cutting it runs as jump point search (Harabor & Grastien 2014): the same
optimum, with only the cells where an optimal run must branch as nodes. ``expansions`` then
counts jump points. With corner cutting it is plain A* over every cell.

:func:`textbook_astar` (``method="textbook"``) is that plain A* under either diagonal rule:
every cell a state (open, closed), each expansion pushing its free neighbours, ties on f
broken toward the larger g. It returns an optimal path as well; which of the equally short
ones follows its expansion order, so its turns may differ from the jump point search's
canonical path (diagonal runs first), which is why both are baselines of the reproduction.
"""

from __future__ import annotations

import numpy as np

from .._kernels.astar import astar_cells, jps_kernel
from .scratch import ScratchPool

__all__ = ["basic_astar", "textbook_astar"]


def _jps_arrays(n: int) -> tuple[np.ndarray, ...]:
    index = np.int32 if n < 2**31 else np.int64
    return (np.empty(n, np.uint8), np.empty(n, np.float64), np.empty(n, index),
            np.empty(n, np.uint8), np.empty(1024, index), np.empty((1024, 2), np.float64))


# The jump point search's per-cell arrays (14 bytes a cell), its stack and its heap.
JPS_SCRATCH = ScratchPool(_jps_arrays)


def basic_astar(free: np.ndarray, row_width: int, start: int, goal: int, *,
                corner_cutting: bool, heuristic: int, landmarks=None, landmark_goal=None):
    """Basic A* on the padded flat ``free`` grid (:mod:`.padded`).

    ``heuristic``: 0 octile, 1 Euclidean, 2 octile or landmarks (``landmarks`` ``(L, n)``
    distances from each landmark, ``landmark_goal`` ``(L,)`` theirs to the goal). Returns
    ``(path_flat_indices, cost, expansions)``: every cell of an optimal path (empty and inf
    when unreachable).
    """
    if corner_cutting:
        return astar_cells(free, row_width, start, goal, True, heuristic, landmarks,
                           landmark_goal)
    scratch = JPS_SCRATCH.take(free.shape[0])
    path, cost, expansions, stack, heap = jps_kernel(free, row_width, start, goal, heuristic,
                                                     landmarks, landmark_goal, *scratch)
    JPS_SCRATCH.give(scratch[:4] + (stack, heap))  # the stack and heap as grown
    return path, cost, expansions


def textbook_astar(free: np.ndarray, row_width: int, start: int, goal: int, *,
                   corner_cutting: bool, heuristic: int, landmarks=None, landmark_goal=None):
    """Textbook A* over every cell of the padded flat ``free`` grid; arguments and result as
    :func:`basic_astar` (``expansions`` counts closed cells).

    Examples
    --------
    >>> import numpy as np
    >>> from improved_astar import GridMap, plan
    >>> r = plan(GridMap(np.zeros((3, 4), bool)), (0, 0), (3, 2), method="textbook")
    >>> round(r.length, 3), r.expansions
    (3.828, 4)
    """
    return astar_cells(free, row_width, start, goal, corner_cutting, heuristic, landmarks,
                       landmark_goal)
