"""The improved A* with paper eq. 3-5 read literally (``mode="paper"``).

The state is a cell and ``k * angleCost`` (:func:`~improved_astar.search.costs.angle_cost`)
is added to the priority ``F = g + h + k * angleCost`` only, never to g. It reorders the
search toward straight continuations but does not make turning paths cost more, so it
optimises nothing exactly; ``cost`` is the plain path length.
"""

from __future__ import annotations

import numpy as np

from .._kernels.grid import PAD
from .._kernels.heap import PAYLOAD_SHIFT
from .._kernels.paper import astar_paper
from ..errors import ParameterError
from .costs import paper_turn_table
from .scratch import ScratchPool

__all__ = ["paper_astar"]


#: Paper mode searches grids of fewer cells (padded) than this: its heap packs an insertion
#: number (at most 8 per node, 8 n + 1 of them) above bit PAYLOAD_SHIFT of a signed 64-bit
#: payload (astar_paper): 2**28 cells.
MAX_PAPER_CELLS = 2 ** (63 - PAYLOAD_SHIFT) // 8


def _paper_arrays(n: int) -> tuple[np.ndarray, ...]:
    return (np.empty(n, np.uint8), np.empty(n, np.float64), np.empty(n, np.int32),
            np.empty(n + 16, np.float64), np.empty(n + 16, np.int64))


# Paper mode's node bytes, g, stamps and heap (13 bytes a cell; the heap's 16 bytes a cell
# are address space, touched only as far as the open list grows).
PAPER_SCRATCH = ScratchPool(_paper_arrays)


def paper_astar(free: np.ndarray, row_width: int, start: int, goal: int, *,
                corner_cutting: bool, heuristic: int, k: float, landmarks=None,
                landmark_goal=None):
    """Paper mode on the padded flat grid; arguments as
    :func:`~improved_astar.search.astar.basic_astar`, plus the penalty scale ``k``. Returns
    ``(path_flat_indices, g_of_goal, expansions)``."""
    if free.shape[0] >= MAX_PAPER_CELLS:
        raise ParameterError(f"paper mode searches grids of fewer than {MAX_PAPER_CELLS:,} "
                             f"cells (with a {PAD}-cell border); this one has "
                             f"{free.shape[0]:,}")
    scratch = PAPER_SCRATCH.take(free.shape[0])
    out = astar_paper(free, row_width, start, goal, corner_cutting, heuristic,
                      paper_turn_table(k), landmarks, landmark_goal, *scratch)
    PAPER_SCRATCH.give(scratch)
    return out
