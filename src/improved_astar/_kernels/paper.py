"""The improved A* with paper eq. 3-5 read literally: the state is a cell and the angle
penalty enters the open list's priority only."""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import DX8, DY8, INF, SQRT2, diag_ok, estimate
from .heap import NODE_MASK, PAYLOAD_SHIFT, compact_split, less, pop_split, push_split

_FREE = 1  # the node byte's bits: free cell (a copy of the grid), the move (<< 1), closed
_CLOSED = 32
_START = 9  # the move field of the start


@njit(cache=True)
def astar_paper(free, wp, start, goal, corner_cutting, heuristic, turn, lm, lmg, node, g, stamp,
                keys, payloads):
    """Improved A* with eq. 3-5 read literally: state = cell, F = g + h + k * angleCost.

    The penalty enters F only (the open-list priority), never g. The open list holds each
    node once, with the F of its latest improvement (the last push wins, older entries are
    stale); ties on F pop in insertion order. A node's angle cost uses the direction from
    its parent's parent to its parent (a) and from its parent to it (b); zero when the
    parent is the start: ``turn[a, b]`` is k * angleCost for the move a into a node and the
    move b out of it, ``(9, 8)`` with row 8 (a node without a previous move) all zero.
    ``node`` (uint8), ``g`` (float64) and ``stamp`` (int32) are scratch of at least
    ``free``'s length n, whatever they hold, ``keys`` (float64) and ``payloads`` (int64) of
    at least n + 16: the split heap (:mod:`.heap`), its payload an entry's insertion number
    << 32 | its node, so n < 2**28 (a node gets at most one push per neighbour's expansion:
    8 n + 1 < 2**31 insertion numbers).
    Returns ``(path_flat_indices, g_of_goal, expansions)``.
    """
    n = free.shape[0]
    # One byte per node, starting as a copy of the grid (_FREE or 0): once reached, 1 + the
    # move into it (its parent -> it; _START at the start) in bits 1-4, plus _CLOSED once
    # expanded. No parent array: the parent is one move back. A successor's tests read
    # this byte only. (The fewer arrays a push touches, the fewer cache misses: most of the
    # time here. For the same reason the stamps are int32 and a heap entry 16 bytes.)
    node[:n] = free
    g[start] = 0.0
    stamp[start] = 0  # insertion number of the node's live entry; -1 once closed
    node[start] = _FREE | (_START << 1)
    offs = DY8 * wp + DX8
    gx = goal % wp
    gy = goal // wp
    # Fixed capacity, never reassigned in the loop (a growing heap returned by every push
    # costs ~20 % here): n + 16 entries hold every live one - at most one per open node, the
    # one whose insertion number is the node's stamp - and compaction drops the stale ones
    # when it fills up.
    seq = np.int64(0)
    hn = push_split(keys, payloads, 0, estimate(heuristic, start % wp - gx, start // wp - gy,
                                                lm, lmg, start), np.int64(start))
    # _HELD: the best entry pushed by the last expansion waits outside the heap; it is the
    # next pop whenever it beats the heap's top (often: going straight on lowers F), which
    # saves its push and pop. (F, payload) is a strict total order, so the pops are unchanged.
    held = -1
    held_f = 0.0
    held_pay = np.int64(0)
    expansions = 0
    while hn > 0 or held >= 0:
        if held >= 0 and (hn == 0 or less(held_f, held_pay, keys[0], payloads[0])):
            pay = held_pay
            held = -1
        else:
            if held >= 0:
                hn = push_split(keys, payloads, hn, held_f, held_pay)
                held = -1
            _, pay, hn = pop_split(keys, payloads, hn)
        v = pay & NODE_MASK
        if (pay >> PAYLOAD_SHIFT) != stamp[v]:  # stale (a later push, or closed)
            continue
        node[v] |= _CLOSED
        stamp[v] = -1
        expansions += 1
        if v == goal:
            return _trace(node, offs, v), g[v], expansions
        if hn + 9 > keys.shape[0]:  # room for this expansion's pushes and the held entry
            hn = compact_split(keys, payloads, hn, stamp)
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
                seq += 1
                stamp[u] = seq
                upay = (seq << PAYLOAD_SHIFT) | u
                if held < 0:
                    held, held_f, held_pay = u, f, upay
                elif f < held_f:  # a later push only wins on a strictly smaller F
                    hn = push_split(keys, payloads, hn, held_f, held_pay)
                    held, held_f, held_pay = u, f, upay
                else:
                    hn = push_split(keys, payloads, hn, f, upay)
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
