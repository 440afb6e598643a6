"""Basic A* (paper eq. 1-2) over the padded grid: over every cell, and as jump point search
when corners may not be cut (the same optimum, far fewer nodes)."""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import (
    CLOSED,
    DX8,
    DY8,
    F_EPS,
    INF,
    OPEN,
    SQRT2,
    UNSEEN,
    diag_ok,
    estimate,
    new_search,
    trace,
)
from .heap import grow, grow_keyed, pop, pop_keyed, push, push_in, push_keyed_in


def astar_cells(free, wp, start, goal, corner_cutting, heuristic, lm=None, lmg=None):
    """Basic A* (paper eq. 1-2) over every cell of the 8-connected padded grid; ``heuristic``
    as in :func:`.grid.estimate` (landmark arrays ``lm``, ``lmg`` or None).

    Ties on f are broken toward the larger g (deeper nodes first), which does not change
    the returned cost. Returns ``(path_flat_indices, cost, expansions)``; an empty path
    when the goal is unreachable.
    """
    return _astar_cells(free, wp, start, goal, corner_cutting, heuristic, lm, lmg)


@njit(cache=True)
def _astar_cells(free, wp, start, goal, corner_cutting, heuristic, lm, lmg):
    n = free.shape[0]
    state, g, parent = new_search(n, start)
    offs = DY8 * wp + DX8
    gx = goal % wp
    gy = goal // wp
    heap = np.empty((1024, 3), np.float64)
    hn = 0
    f0 = estimate(heuristic, start % wp - gx, start // wp - gy, lm, lmg, start)
    heap, hn = push(heap, hn, f0, 0.0, start)
    stack = np.empty(n, np.int64)  # the fast stack, see .grid
    sn = 0
    f_min = 0.0
    expansions = 0
    while hn > 0 or sn > 0:
        if sn > 0:
            sn -= 1
            v = stack[sn]
            if state[v] == CLOSED:
                continue
        else:
            v, f_min, tie, hn = pop(heap, hn)
            if state[v] == CLOSED or -tie != g[v]:
                continue  # stale duplicate
        state[v] = CLOSED
        expansions += 1
        if v == goal:
            return trace(parent, v), g[v], expansions
        gv = g[v]
        vx = v % wp
        vy = v // wp
        if hn + 8 > heap.shape[0]:  # room for the pushes below: they reassign nothing
            heap = grow(heap)
        for m in range(8):
            u = v + offs[m]
            if free[u] == 0 or state[u] == CLOSED:
                continue
            if m & 1:
                if not diag_ok(free, v, offs[(m + 7) & 7], offs[(m + 1) & 7], corner_cutting):
                    continue
                ng = gv + SQRT2
            else:
                ng = gv + 1.0
            if state[u] == UNSEEN or ng < g[u]:
                g[u] = ng
                parent[u] = v
                state[u] = OPEN
                f = ng + estimate(heuristic, vx + DX8[m] - gx, vy + DY8[m] - gy, lm, lmg, u)
                if f - f_min <= F_EPS:
                    stack[sn] = u
                    sn += 1
                else:
                    hn = push_in(heap, hn, f, -ng, u)
    return np.empty(0, np.int64), INF, expansions


# -- basic A* by jump point search (no corner cutting) -----------------------------------------
# Harabor & Grastien's rules for grids where a diagonal step needs both cells beside it free
# (ICAPS 2014): optimal 8-connected paths are unique up to symmetry, so A* only needs the
# canonical ones - diagonal runs first, straight runs after - and keeps as nodes just the
# cells where such a run must branch (jump points). Cells in between are scanned, never
# pushed.
@njit(cache=True, inline="always")
def _jump_straight(free, c, step, side, goal):
    """Scan from c by ``step``: the first cell with a forced neighbour (a side cell that is
    free while the one behind it is blocked) or the goal, else -1 at a wall. Returns
    ``(cell, steps)``."""
    d = 0
    while True:
        n = c + step
        if free[n] == 0:
            return -1, d
        d += 1
        if n == goal:
            return n, d
        if (free[n + side] != 0 and free[c + side] == 0) or (
                free[n - side] != 0 and free[c - side] == 0):
            return n, d
        c = n


@njit(cache=True, inline="always")
def _jump_diagonal(free, c, sx, sy, goal):
    """Scan from c diagonally by ``sx + sy``: the first cell from which a straight scan along
    sx or sy finds a jump point, or the goal, else -1."""
    d = 0
    while True:
        if free[c + sx] == 0 or free[c + sy] == 0 or free[c + sx + sy] == 0:
            return -1, d
        n = c + sx + sy
        d += 1
        if n == goal:
            return n, d
        j, _ = _jump_straight(free, n, sx, sy, goal)
        if j >= 0:
            return n, d
        j, _ = _jump_straight(free, n, sy, sx, goal)
        if j >= 0:
            return n, d
        c = n


@njit(cache=True)
def _trace_segments(parent, node, wp):
    """Jump-point parents -> every cell of the path (segments are straight or diagonal)."""
    pts = trace(parent, node)
    total = 1
    for i in range(1, pts.shape[0]):
        dx = abs(pts[i] % wp - pts[i - 1] % wp)
        dy = abs(pts[i] // wp - pts[i - 1] // wp)
        total += max(dx, dy)
    out = np.empty(total, np.int64)
    out[0] = pts[0]
    j = 1
    for i in range(1, pts.shape[0]):
        a = pts[i - 1]
        b = pts[i]
        dx = b % wp - a % wp
        dy = b // wp - a // wp
        step = (dx > 0) - (dx < 0) + ((dy > 0) - (dy < 0)) * wp
        for _ in range(max(abs(dx), abs(dy))):
            a += step
            out[j] = a
            j += 1
    return out


@njit(cache=True)
def jps_kernel(free, wp, start, goal, heuristic, lm, lmg, state, g, parent, arrive, stack,
               heap):
    """Basic A* over jump points, no corner cutting: the same optimal cost as
    :func:`astar_cells`. The per-cell arrays (length >= ``free.shape[0]``; ``state`` is
    cleared here, the others need no initialisation), the stack and the heap are scratch
    space (kept between calls by :mod:`improved_astar.search.astar`). Returns
    ``(path_flat_indices, cost, expansions, stack, heap)`` with every cell of the path; the
    stack and heap may have grown."""
    n = free.shape[0]
    state[:n] = UNSEEN
    offs = DY8 * wp + DX8
    gx = goal % wp
    gy = goal // wp
    g[start] = 0.0
    parent[start] = -1
    arrive[start] = 8  # direction of the last move into the node, 8 = start
    state[start] = OPEN
    stack[0] = start  # the fast stack, see .grid; the start goes first
    sn = 1
    hn = 0
    f_min = estimate(heuristic, start % wp - gx, start // wp - gy, lm, lmg, start)
    expansions = 0
    while hn > 0 or sn > 0:
        if sn > 0:
            sn -= 1
            v = stack[sn]
            if state[v] == CLOSED:
                continue
        else:
            v, f_min, hn = pop_keyed(heap, hn)
            if state[v] == CLOSED:
                continue  # stale: a node's best entry has its smallest f (same h), pops first
        state[v] = CLOSED
        expansions += 1
        if v == goal:
            return _trace_segments(parent, v, wp), g[v], expansions, stack, heap
        gv = g[v]
        vx = v % wp
        vy = v // wp
        a = arrive[v]
        # directions to scan, as a bit mask over the 8 moves
        if a == 8:
            dirs = 255
        elif a & 1:  # diagonal: the two straight parts and the diagonal itself
            dirs = (1 << a) | (1 << ((a + 1) & 7)) | (1 << ((a + 7) & 7))
        else:  # straight: on, plus each side that opens up (forced neighbours)
            dirs = 1 << a
            back = v - offs[a]
            left = offs[(a + 2) & 7]
            if free[v + left] != 0 and free[back + left] == 0:
                dirs |= (1 << ((a + 2) & 7)) | (1 << ((a + 1) & 7))
            if free[v - left] != 0 and free[back - left] == 0:
                dirs |= (1 << ((a + 6) & 7)) | (1 << ((a + 7) & 7))
        if hn + 8 > heap.shape[0]:  # room for the pushes below: they reassign nothing
            heap = grow_keyed(heap)
        for m in range(8):
            if not (dirs >> m) & 1:
                continue
            if m & 1:
                u, d = _jump_diagonal(free, v, DX8[m], DY8[m] * wp, goal)
                step_len = SQRT2
            else:
                u, d = _jump_straight(free, v, offs[m], offs[(m + 2) & 7], goal)
                step_len = 1.0
            if u < 0 or state[u] == CLOSED:
                continue
            ng = gv + d * step_len
            if state[u] == UNSEEN or ng < g[u]:
                g[u] = ng
                parent[u] = v
                arrive[u] = m
                state[u] = OPEN
                f = ng + estimate(heuristic, vx + d * DX8[m] - gx, vy + d * DY8[m] - gy, lm, lmg, u)
                if f - f_min <= F_EPS:
                    if sn == stack.shape[0]:
                        stack = np.concatenate((stack, np.empty_like(stack)))
                    stack[sn] = u
                    sn += 1
                else:
                    hn = push_keyed_in(heap, hn, f, u)
    return np.empty(0, np.int64), INF, expansions, stack, heap
