"""The moves of the grid and of the heading lattice: their vectors, headings' yaws, and the
cells a move sweeps.

Headings: index j of H headings is the direction of move j. For H = 8 the moves are
(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1) (counter-clockwise from
+x with y up); for H = 16 the knight moves (2, 1), (1, 2), ... sit between them.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = ["HEADINGS", "heading_yaws", "lattice_moves", "swept_cells"]

#: The heading counts the lattice supports.
HEADINGS = (8, 16)
_MOVES8 = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]


def lattice_moves(headings: int = 8) -> np.ndarray:
    """Move vectors ``(headings, 2)`` int64 of ``(dx, dy)``, counter-clockwise from +x.

    8 headings: the 8-connected moves. 16 headings: those plus the knight moves (2, 1),
    (1, 2), ... in between. Heading j's yaw is ``atan2(dy, dx)`` of move j.

    Examples
    --------
    >>> lattice_moves(8)[:3].tolist()
    [[1, 0], [1, 1], [0, 1]]
    """
    if isinstance(headings, bool) or headings not in HEADINGS:
        raise ParameterError(f"headings must be 8 or 16, got {headings!r}")
    if headings == 8:
        return np.array(_MOVES8, dtype=np.int64)
    out = []
    for i, (dx, dy) in enumerate(_MOVES8):
        nx, ny = _MOVES8[(i + 1) % 8]
        out.append((dx, dy))
        out.append((dx + nx, dy + ny))
    return np.array(out, dtype=np.int64)


def heading_yaws(headings: int = 8) -> np.ndarray:
    """Yaw (radians) of each lattice heading, ``atan2(dy, dx)`` of its move, ``(headings,)``."""
    moves = lattice_moves(headings)
    return np.arctan2(moves[:, 1], moves[:, 0]).astype(float)


def swept_cells(moves: np.ndarray, corner_cutting: bool) -> tuple[np.ndarray, np.ndarray]:
    """Cells a move passes through besides its end cells: offsets ``(M, 2, 2)`` of ``(dx, dy)``
    from the source cell, and how many of the two are used ``(M,)``.

    A diagonal step sweeps both cells beside it unless corners may be cut (the MovingAI
    rule); a knight move always crosses the interiors of two cells.
    """
    sweep = np.zeros((len(moves), 2, 2), dtype=np.int64)
    count = np.zeros(len(moves), dtype=np.int64)
    for j, (dx, dy) in enumerate(moves):
        if abs(dx) == 1 and abs(dy) == 1:
            if not corner_cutting:
                sweep[j] = [(dx, 0), (0, dy)]
                count[j] = 2
        elif abs(dx) + abs(dy) == 3:
            if abs(dx) == 2:
                sweep[j] = [(dx // 2, 0), (dx // 2, dy)]
            else:
                sweep[j] = [(0, dy // 2), (dx, dy // 2)]
            count[j] = 2
    return sweep, count
