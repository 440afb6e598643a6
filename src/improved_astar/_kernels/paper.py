"""The improved A* with paper eq. 3-5 read literally: the state is a cell and the angle
penalty enters the open list's priority only."""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import DX8, DY8, INF, SQRT2, diag_ok, estimate
from .heap import compact, less, pop, push_in

_FREE = 1  # the node byte's bits: free cell (a copy of the grid), the move (<< 1), closed
_CLOSED = 32
_START = 9  # the move field of the start


@njit(cache=True)
def astar_paper(free, wp, start, goal, corner_cutting, heuristic, turn, lm, lmg, node, g, stamp,
                heap):
    """Improved A* with eq. 3-5 read literally: state = cell, F = g + h + k * angleCost.

    The penalty enters F only (the open-list priority), never g. The open list holds each
    node once, with the F of its latest improvement (the last push wins, older entries are
    stale); ties on F pop in insertion order. A node's angle cost uses the direction from
    its parent's parent to its parent (a) and from its parent to it (b); zero when the
    parent is the start: ``turn[a, b]`` is k * angleCost for the move a into a node and the
    move b out of it, ``(9, 8)`` with row 8 (a node without a previous move) all zero.
    ``node`` (uint8), ``g`` (float64) and ``stamp`` are scratch of at least ``free``'s
    length n, whatever they hold; ``stamp`` int32 when that holds every insertion number (at
    most 8 per node, one per neighbour's expansion: 8 n + 1 < 2**31), else int64. ``heap`` is
    float64 scratch of at least (n + 16, 3) rows.
    Returns ``(path_flat_indices, g_of_goal, expansions)``.
    """
    n = free.shape[0]
    # One byte per node, starting as a copy of the grid (_FREE or 0): once reached, 1 + the
    # move into it (its parent -> it; _START at the start) in bits 1-4, plus _CLOSED once
    # expanded. No parent array: the parent is one move back. A successor's tests read
    # this byte only. (The fewer arrays a push touches, the fewer cache misses: most of the
    # time here. For the same reason the stamps are int32 where they fit.)
    node[:n] = free
    g[start] = 0.0
    stamp[start] = 0  # insertion number of the node's live entry; -1 once closed
    node[start] = _FREE | (_START << 1)
    offs = DY8 * wp + DX8
    gx = goal % wp
    gy = goal // wp
    # Fixed capacity, never reassigned in the loop (a growing heap returned by every push
    # costs ~20 % here): n + 16 rows hold every live entry - at most one per open node, the
    # one whose seq is the node's stamp - and compact drops the stale ones when it fills up.
    hn = 0
    seq = 0.0
    hn = push_in(heap, hn, estimate(heuristic, start % wp - gx, start // wp - gy, lm, lmg, start),
                  seq, start)
    # _HELD: the best entry pushed by the last expansion waits outside the heap; it is the
    # next pop whenever it beats the heap's top (often: going straight on lowers F), which
    # saves its push and pop. (F, seq) is a strict total order, so the pops are unchanged.
    held = -1
    held_f = 0.0
    held_seq = 0.0
    expansions = 0
    while hn > 0 or held >= 0:
        if held >= 0 and (hn == 0 or less(held_f, held_seq, heap[0, 0], heap[0, 1])):
            v = held
            tie = held_seq
            held = -1
        else:
            if held >= 0:
                hn = push_in(heap, hn, held_f, held_seq, held)
                held = -1
            v, key, tie, hn = pop(heap, hn)
        if tie != stamp[v]:  # stale (a later push, or closed)
            continue
        node[v] |= _CLOSED
        stamp[v] = -1
        expansions += 1
        if v == goal:
            return _trace(node, offs, v), g[v], expansions
        if hn + 9 > heap.shape[0]:  # room for this expansion's pushes and the held entry
            hn = compact(heap, hn, stamp)
        gv = g[v]
        a = ((node[v] >> 1) & 15) - 1
        vx = v % wp
        vy = v // wp
        for m in range(8):
            u = v + offs[m]
            nu = node[u]
            if nu & (_CLOSED | _FREE) != _FREE:
                continue
            if m & 1:
                if not diag_ok(node, v, offs[(m + 7) & 7], offs[(m + 1) & 7], corner_cutting):
                    continue
                ng = gv + SQRT2
            else:
                ng = gv + 1.0
            if nu == _FREE or ng < g[u]:
                g[u] = ng
                node[u] = _FREE | ((m + 1) << 1)
                hu = estimate(heuristic, vx + DX8[m] - gx, vy + DY8[m] - gy, lm, lmg, u)
                f = ng + hu + turn[a, m]
                seq += 1.0
                stamp[u] = seq
                if held < 0:
                    held, held_f, held_seq = u, f, seq
                elif f < held_f:  # a later push only wins on a strictly smaller F
                    hn = push_in(heap, hn, held_f, held_seq, held)
                    held, held_f, held_seq = u, f, seq
                else:
                    hn = push_in(heap, hn, f, seq, u)
    return np.empty(0, np.int64), INF, expansions


@njit(cache=True)
def _trace(node, offs, end):
    """The path to ``end``, back along the move into each node (_START: the start)."""
    n = 1
    v = end
    while (node[v] >> 1) & 15 != _START:
        v -= offs[((node[v] >> 1) & 15) - 1]
        n += 1
    out = np.empty(n, np.int64)
    v = end
    for i in range(n - 1, -1, -1):
        out[i] = v
        if (node[v] >> 1) & 15 != _START:
            v -= offs[((node[v] >> 1) & 15) - 1]
    return out
