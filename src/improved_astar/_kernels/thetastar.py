"""Theta* (any-angle A*, Nash et al. 2007) and its exact line-of-sight test."""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import CLOSED, DX8, DY8, INF, OPEN, UNSEEN, diag_ok, euclidean, new_search, trace
from .heap import pop, push


@njit(cache=True)
def line_of_sight(free, wp, a, b, corner_cutting):
    """True when the segment between the centres of cells a and b crosses only free cells.

    Exact integer traversal of every cell whose interior the segment enters. Where it passes
    exactly through a grid corner, the two cells that only touch it there must be free too,
    unless corner cutting is allowed - the same rule as a diagonal step.
    """
    x, y = a % wp, a // wp
    dx, dy = b % wp - x, b // wp - y
    sx = 1 if dx > 0 else -1
    sy = 1 if dy > 0 else -1
    nx, ny = abs(dx), abs(dy)
    ix = 0
    iy = 0
    idx = a
    while ix < nx or iy < ny:
        # compare where the segment next crosses a vertical vs a horizontal grid line
        lhs = (1 + 2 * ix) * ny
        rhs = (1 + 2 * iy) * nx
        if lhs == rhs:
            if not corner_cutting and (free[idx + sx] == 0 or free[idx + sy * wp] == 0):
                return False
            idx += sx + sy * wp
            ix += 1
            iy += 1
        elif lhs < rhs:
            idx += sx
            ix += 1
        else:
            idx += sy * wp
            iy += 1
        if free[idx] == 0:
            return False
    return True


@njit(cache=True)
def theta_star(free, wp, start, goal, corner_cutting):
    """Theta* (Nash, Daniel, Koenig and Felner 2007) over cell centres, Euclidean distances.

    Returns ``(waypoint_flat_indices, length, expansions)``; consecutive waypoints are in
    line of sight, not necessarily adjacent.
    """
    n = free.shape[0]
    state, g, parent = new_search(n, start)
    offs = DY8 * wp + DX8
    gx = goal % wp
    gy = goal // wp
    heap = np.empty((1024, 3), np.float64)
    hn = 0
    heap, hn = push(heap, hn, euclidean(start % wp - gx, start // wp - gy), 0.0, start)
    expansions = 0
    while hn > 0:
        v, key, tie, hn = pop(heap, hn)
        if state[v] == CLOSED or -tie != g[v]:
            continue
        state[v] = CLOSED
        expansions += 1
        if v == goal:
            return trace(parent, v), g[v], expansions
        pv = parent[v]
        vx = v % wp
        vy = v // wp
        for m in range(8):
            u = v + offs[m]
            if free[u] == 0 or state[u] == CLOSED:
                continue
            if m & 1 and not diag_ok(free, v, offs[(m + 7) & 7], offs[(m + 1) & 7],
                                      corner_cutting):
                continue
            ux = vx + DX8[m]
            uy = vy + DY8[m]
            if pv >= 0 and line_of_sight(free, wp, pv, u, corner_cutting):
                src = pv
            else:
                src = v
            ddx = ux - src % wp
            ddy = uy - src // wp
            ng = g[src] + np.sqrt(float(ddx * ddx + ddy * ddy))
            if state[u] == UNSEEN or ng < g[u]:
                g[u] = ng
                parent[u] = src
                state[u] = OPEN
                heap, hn = push(heap, hn, ng + euclidean(ux - gx, uy - gy), -ng, u)
    return np.empty(0, np.int64), INF, expansions
