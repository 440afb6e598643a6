"""What every grid kernel shares: the padded, flattened grid layout, node states, the 8 moves,
the heuristics and the path trace.

Grids arrive *padded* and *flattened*: a blocked border of ``PAD`` cells surrounds the map so
neighbour lookups need no bounds checks, and cell ``(x, y)`` of the map is flat index
``(y + PAD) * Wp + (x + PAD)`` with ``Wp = W + 2 * PAD``. ``free`` arrays are ``uint8``
(1 = free). Kernels trust their inputs: the Python layer above them validates.
"""

from __future__ import annotations

import numpy as np
from numba import njit

PAD = 2  # wide enough for the knight moves of the 16-heading lattice
SQRT2 = np.sqrt(2.0)
INF = np.inf

# node states
UNSEEN, OPEN, CLOSED = 0, 1, 2

# The fast stack: with a consistent heuristic A* closes nodes in non-decreasing f, so a
# successor whose f equals the f being expanded (moving straight at the goal, the common
# case on octile grids) is a valid next pop with its final g. It goes on a LIFO stack that is
# drained before the heap: no heap traffic for it. F_EPS only absorbs float rounding.
F_EPS = 1e-9
# The 8 moves, counter-clockwise from +x; odd indices are the diagonals.
DX8 = np.array([1, 1, 0, -1, -1, -1, 0, 1], np.int64)
DY8 = np.array([0, 1, 1, 1, 0, -1, -1, -1], np.int64)


@njit(cache=True, inline="always")
def octile(dx, dy):
    ax = abs(dx)
    ay = abs(dy)
    if ax < ay:
        return (SQRT2 - 1.0) * ax + ay
    return (SQRT2 - 1.0) * ay + ax


@njit(cache=True, inline="always")
def euclidean(dx, dy):
    return np.sqrt(float(dx * dx + dy * dy))


@njit(cache=True, inline="always")
def landmark_bound(lm, lmg, u):
    """Differential heuristic: max over landmarks l of |d(l, u) - d(l, goal)|, a consistent
    lower bound on d(u, goal) by the triangle inequality (inf: u cannot reach the goal). Shrunk
    by a relative 1e-12 so float rounding cannot make it overestimate."""
    best = 0.0
    for i in range(lm.shape[0]):
        d = abs(lm[i, u] - lmg[i])  # inf - inf (both unreachable from l) is nan: no information
        if d > best:
            best = d
    return best * (1.0 - 1e-12)


@njit(cache=True, inline="always")
def estimate(kind, dx, dy, lm, lmg, u):
    """Heuristic kind 0 octile, 1 Euclidean, 2 octile or landmarks, whichever is larger.
    Without landmarks ``lm`` is None: numba then compiles the kernel without the branch."""
    if kind == 1:
        return euclidean(dx, dy)
    h = octile(dx, dy)
    if lm is not None:
        b = landmark_bound(lm, lmg, u)
        if b > h:
            h = b
    return h


# The grid's step rule - a move's target must be free, a diagonal needs both cells beside it
# free unless corners may be cut, and costs sqrt(2) - is written out in the inner loop of
# each cell search (astar, paper, thetastar, dijkstra) on purpose: one helper for it, inlined,
# made them 19-31 % slower (docs/PERFORMANCE.md). diag_ok is the part they share.
@njit(cache=True, inline="always")
def diag_ok(free, idx, ox, oy, corner_cutting):
    # a diagonal move needs both cardinal cells beside it free, unless corner cutting is on
    if corner_cutting:
        return True
    return free[idx + ox] != 0 and free[idx + oy] != 0


@njit(cache=True, inline="always")
def new_search(n, start):
    """The per-cell arrays of an A* from ``start`` over n cells: state (all unseen but the
    start, open), g and parent (set at the start only)."""
    state = np.zeros(n, np.uint8)
    g = np.empty(n, np.float64)
    parent = np.empty(n, np.int64)
    g[start] = 0.0
    parent[start] = -1
    state[start] = OPEN
    return state, g, parent


@njit(cache=True)
def trace(parent, node):
    n = 0
    v = node
    while v >= 0:
        n += 1
        v = parent[v]
    out = np.empty(n, np.int64)
    v = node
    for i in range(n - 1, -1, -1):
        out[i] = v
        v = parent[v]
    return out
