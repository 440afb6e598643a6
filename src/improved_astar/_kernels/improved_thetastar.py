"""Theta* with the angle-change penalty at every vertex of its any-angle path (the search of
:mod:`improved_astar.search.improved_thetastar`).

A state is a cell and a bin of the heading the path enters it with (``headings`` bins of
equal angle; one bin: the cell alone). Its parent is an earlier state whose cell is in line
of sight (:func:`~improved_astar._kernels.thetastar.line_of_sight`): with ``k > 0`` the
cheapest of the expanded state and its ancestors up the chain while in sight, with ``k = 0``
Theta*'s rule (the expanded state's parent when in sight, else the state). Its g is the
path's length plus ``k * shifted_angle_cost(cos)`` (eq. 5 shifted, from its one home
:mod:`.costs`) for the real heading change at each vertex before it
(the bins only decide which alternatives a cell keeps; the penalty sees the real segments).
numba's cache does not see edits of that function: after changing it, delete this module's
``__pycache__`` entries.
With ``k = 0`` and one bin every step is Theta*'s.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .costs import shifted_angle_cost
from .grid import CLOSED, DX8, DY8, INF, OPEN, UNSEEN, diag_ok, euclidean, trace
from .heap import pop, push
from .thetastar import line_of_sight


@njit(cache=True, inline="always")
def heading_bin(dx, dy, headings):
    """The bin (of ``headings`` equal ones, bin 0 centred on +x) of direction (dx, dy)."""
    if headings == 1:
        return 0
    a = np.arctan2(float(dy), float(dx)) * headings / (2.0 * np.pi)
    return int(np.floor(a + 0.5)) % headings


@njit(cache=True, inline="always")
def turn_cost(parent, wp, headings, k, src, ux, uy):
    """``k * shifted_angle_cost(cos)`` of the heading change at state ``src``'s cell for a
    segment from there to cell (ux, uy); 0 at the start (no heading yet) and exactly 0
    straight on."""
    pp = parent[src]
    if pp < 0 or k == 0.0:
        return 0.0
    c = src // headings
    p = pp // headings
    cx = c % wp
    cy = c // wp
    ax = cx - p % wp
    ay = cy - p // wp
    bx = ux - cx
    by = uy - cy
    dot = ax * bx + ay * by
    if ax * by - ay * bx == 0 and dot > 0:
        return 0.0
    cos = dot / np.sqrt(float(ax * ax + ay * ay) * float(bx * bx + by * by))
    return k * shifted_angle_cost(cos)


@njit(cache=True)
def improved_theta_star(free, wp, start, goal, corner_cutting, k, headings):
    """Theta* over (cell, heading bin) states with the shifted eq. 5 times ``k`` added at each
    vertex. Returns ``(waypoint_flat_indices, cost, expansions)``: consecutive waypoints are
    in line of sight; ``cost`` is length + the penalties of the returned path.
    """
    n = free.shape[0]
    hd = headings
    state = np.zeros(n * hd, np.uint8)
    g = np.empty(n * hd, np.float64)
    parent = np.empty(n * hd, np.int64)
    s0 = start * hd
    g[s0] = 0.0
    parent[s0] = -1
    state[s0] = OPEN
    offs = DY8 * wp + DX8
    gx = goal % wp
    gy = goal // wp
    heap = np.empty((1024, 3), np.float64)
    hn = 0
    heap, hn = push(heap, hn, euclidean(start % wp - gx, start // wp - gy), 0.0, s0)
    expansions = 0
    while hn > 0:
        s, key, tie, hn = pop(heap, hn)
        if state[s] == CLOSED or -tie != g[s]:
            continue
        state[s] = CLOSED
        expansions += 1
        v = s // hd
        if v == goal:
            cells = trace(parent, s)
            for i in range(cells.shape[0]):
                cells[i] //= hd
            return cells, g[s], expansions
        ps = parent[s]
        vx = v % wp
        vy = v // wp
        for m in range(8):
            u = v + offs[m]
            if free[u] == 0 or (ps >= 0 and u == ps // hd):
                continue  # (back to the parent's cell: a zero-length segment, no heading)
            if m & 1 and not diag_ok(free, v, offs[(m + 7) & 7], offs[(m + 1) & 7],
                                      corner_cutting):
                continue
            ux = vx + DX8[m]
            uy = vy + DY8[m]
            # Theta*'s path 1 (from v) and path 2 (from v's parent, in line of sight). With
            # k = 0 path 2 is never longer (triangle inequality) and is taken outright, as in
            # Theta*. With k > 0 a vertex's turn depends on its own parent, so cutting it out
            # can pay at any depth, and path 2's one turn can cost more than the two it
            # replaces: the cheapest of v and its ancestors up the chain while they are in
            # line of sight (the deepest on a tie, as Theta* prefers path 2).
            src = s
            ddx = DX8[m]
            ddy = DY8[m]
            ng = g[s] + np.sqrt(float(ddx * ddx + ddy * ddy)) + turn_cost(
                parent, wp, hd, k, s, ux, uy)
            c = ps
            while c >= 0:
                p = c // hd
                if p == u or not line_of_sight(free, wp, p, u, corner_cutting):
                    break
                ex = ux - p % wp
                ey = uy - p // wp
                cand = g[c] + np.sqrt(float(ex * ex + ey * ey)) + turn_cost(
                    parent, wp, hd, k, c, ux, uy)
                if cand <= ng or k == 0.0:
                    ng = cand
                    src = c
                    ddx = ex
                    ddy = ey
                if k == 0.0:
                    break  # Theta*: the parent only
                c = parent[c]
            t = u * hd + heading_bin(ddx, ddy, hd)
            if state[t] == CLOSED:
                continue
            if state[t] == UNSEEN or ng < g[t]:
                g[t] = ng
                parent[t] = src
                state[t] = OPEN
                heap, hn = push(heap, hn, ng + euclidean(ux - gx, uy - gy), -ng, t)
    return np.empty(0, np.int64), INF, expansions
