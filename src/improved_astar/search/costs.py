"""The angle-change penalty: paper eq. 4-5, defined once, and the turn tables built from it.

``angle_cost`` is eq. 5. A turn from move a to move b has ``cos(theta) = a.b / (|a| |b|)``
(eq. 4, :func:`turn_cosines`). Paper mode adds ``k * angle_cost`` to the priority as written
(:func:`paper_turn_table`); the heading lattice adds the *shifted* penalty
``k * (angle_cost(cos) - angle_cost(1))`` to the path cost (:func:`lattice_turn_costs`), so
that going straight costs 0 instead of the reward 2/e - 1 and every edge cost stays positive.
The any-angle search (:mod:`.improved_thetastar`) adds the same shifted penalty at each vertex
of its polyline, for the cosine of the real heading change there
(:func:`shifted_angle_cost`). Eq. 5 itself is written once, compiled, in
:mod:`improved_astar._kernels.costs` (the kernels call it; this module maps it over arrays).
"""

from __future__ import annotations

import functools

import numpy as np

from .._kernels.costs import angle_cost_scalar, shifted_angle_cost
from .moves import lattice_moves

__all__ = ["angle_cost", "lattice_turn_costs", "paper_turn_table", "shifted_angle_cost",
           "turn_cosines"]


_angle_cost_array = np.vectorize(angle_cost_scalar, otypes=[float])


def angle_cost(cos_theta: np.ndarray | float) -> np.ndarray | float:
    """Paper eq. 5: ``2 e^(-cos t) - 1`` for ``0 < cos t <= 1``, ``1 - cos t`` for
    ``-1 <= cos t <= 0``. Continuous at 0 (value 1); -0.264 straight on, 2 for a reversal.

    Examples
    --------
    >>> round(angle_cost(1.0), 3), angle_cost(0.0), angle_cost(-1.0)
    (-0.264, 1.0, 2.0)
    """
    c = np.asarray(cos_theta, dtype=float)
    out = _angle_cost_array(c)
    return float(out) if out.ndim == 0 else np.asarray(out, dtype=float)


def turn_cosines(moves: np.ndarray) -> np.ndarray:
    """``(M, M)``: eq. 4's ``cos(theta)`` between move a (row) and move b (column), computed as
    written, ``a.b / (|a| |b|)``, for integer moves ``(M, 2)``."""
    m = np.asarray(moves, dtype=np.int64)
    norm = np.sqrt((m * m).sum(axis=1).astype(float))
    return (m @ m.T) / (norm[:, None] * norm[None, :])


@functools.lru_cache(maxsize=64)
def paper_turn_table(k: float) -> np.ndarray:
    """``(9, 8)``: ``k * angle_cost`` for the 8 grid moves (into a node, out of it), exactly as
    eq. 3-5 are written; row 8 (a node without a previous move, the start) is 0. Cached per
    ``k``; never mutate it."""
    out = np.zeros((9, 8))
    out[:8] = k * np.asarray(angle_cost(turn_cosines(lattice_moves(8))))
    out.setflags(write=False)
    return out


def lattice_turn_costs(moves: np.ndarray, k: float) -> np.ndarray:
    """``(M + 1, M)``: the shifted penalty ``k * (angle_cost(cos) - angle_cost(1))`` for
    heading a -> move j (exactly 0 straight on); row M (no heading) is 0."""
    # Cosines of unit vectors rather than turn_cosines: at a few 16-heading angles they differ
    # from eq. 4 as written by an ulp, and equal-cost ties of the lattice would break otherwise.
    unit = moves / np.linalg.norm(moves, axis=1)[:, None]
    cos = np.clip(unit @ unit.T, -1.0, 1.0)
    pen = np.asarray(angle_cost(cos)) - angle_cost(1.0)
    pen[np.isclose(cos, 1.0)] = 0.0
    out = np.zeros((len(moves) + 1, len(moves)))
    out[:-1] = k * pen
    return out
