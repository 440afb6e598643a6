"""Exact path-length fields: one Dijkstra from a source over the whole padded grid (the
landmarks' distances)."""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import DX8, DY8, INF, SQRT2, diag_ok
from .heap import pop, push


@njit(cache=True)
def distance_field(free, wp, source, corner_cutting):
    """Dijkstra from ``source`` over the 8-connected padded grid: the exact path length to
    every cell (inf where unreachable), float64 ``(n,)``."""
    n = free.shape[0]
    dist = np.full(n, INF)
    done = np.zeros(n, np.uint8)
    offs = DY8 * wp + DX8
    heap = np.empty((1024, 3), np.float64)
    dist[source] = 0.0
    heap, hn = push(heap, 0, 0.0, 0.0, source)
    while hn > 0:
        v, d, _, hn = pop(heap, hn)
        if done[v] or d != dist[v]:
            continue
        done[v] = 1
        for m in range(8):
            u = v + offs[m]
            if free[u] == 0 or done[u]:
                continue
            if m & 1:
                if not diag_ok(free, v, offs[(m + 7) & 7], offs[(m + 1) & 7], corner_cutting):
                    continue
                nd = d + SQRT2
            else:
                nd = d + 1.0
            if nd < dist[u]:
                dist[u] = nd
                heap, hn = push(heap, hn, nd, 0.0, u)
    return dist
