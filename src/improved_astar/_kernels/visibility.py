"""The angle-change penalty on the visibility graph of cell centres, solved exactly (the search
of :mod:`improved_astar.search.visibility`).

Vertices are the free cell centres; an edge joins two vertices in line of sight
(:func:`~improved_astar._kernels.thetastar.line_of_sight`). A state is a directed edge
(previous vertex, vertex), the start has no previous vertex; moving on to w costs
``|v w| + k * shifted_angle_cost(cos)`` of the heading change at v (eq. 5 shifted, from its
one home :mod:`.costs`; numba's cache does not see edits of it). A* with
the Euclidean distance to the goal (consistent: every edge costs at least its length), so the
first goal state popped is optimal.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .costs import shifted_angle_cost
from .grid import trace
from .heap import pop, push
from .thetastar import line_of_sight


@njit(cache=True)
def visibility_graph(free, wp, verts, corner_cutting):
    """CSR adjacency ``(offsets (V + 1,), targets)`` of the vertices ``verts`` (flat indices)
    in line of sight of each other."""
    nv = verts.shape[0]
    vis = np.zeros((nv, nv), np.uint8)
    deg = np.zeros(nv + 1, np.int64)
    for i in range(nv):
        for j in range(i + 1, nv):
            if line_of_sight(free, wp, verts[i], verts[j], corner_cutting):
                vis[i, j] = 1
                vis[j, i] = 1
                deg[i + 1] += 1
                deg[j + 1] += 1
    offsets = np.cumsum(deg)
    targets = np.empty(offsets[-1], np.int64)
    fill = offsets[:-1].copy()
    for i in range(nv):
        for j in range(nv):
            if vis[i, j]:
                targets[fill[i]] = j
                fill[i] += 1
    return offsets, targets


@njit(cache=True)
def visibility_astar(free, wp, start, goal, corner_cutting, k):
    """Optimal J over polylines through free cell centres in line of sight.

    Returns ``(waypoint_flat_indices, J, expansions)`` (empty, inf when unreachable).
    """
    verts = np.nonzero(free)[0]
    nv = verts.shape[0]
    vid = np.full(free.shape[0], -1, np.int64)
    for i in range(nv):
        vid[verts[i]] = i
    offsets, targets = visibility_graph(free, wp, verts, corner_cutting)
    xs = verts % wp
    ys = verts // wp
    n_states = (nv + 1) * nv  # state p * nv + v; p = nv: no previous vertex (the start)
    g = np.full(n_states, np.inf)
    parent = np.full(n_states, -1, np.int64)
    closed = np.zeros(n_states, np.uint8)
    s = vid[start]
    t = vid[goal]
    gx = xs[t]
    gy = ys[t]
    s0 = nv * nv + s
    g[s0] = 0.0
    heap = np.empty((1024, 3), np.float64)
    hn = 0
    heap, hn = push(heap, hn, np.hypot(float(xs[s] - gx), float(ys[s] - gy)), 0.0, s0)
    expansions = 0
    while hn > 0:
        st, key, tie, hn = pop(heap, hn)
        if closed[st] or -tie != g[st]:
            continue
        closed[st] = 1
        expansions += 1
        p = st // nv
        v = st % nv
        if v == t:
            return verts[trace(parent, st) % nv], g[st], expansions
        for e in range(offsets[v], offsets[v + 1]):
            w = targets[e]
            nxt = v * nv + w
            if closed[nxt] or w == p:
                continue
            bx = xs[w] - xs[v]
            by = ys[w] - ys[v]
            ng = g[st] + np.sqrt(float(bx * bx + by * by))
            if p < nv and k != 0.0:
                ax = xs[v] - xs[p]
                ay = ys[v] - ys[p]
                dot = ax * bx + ay * by
                if not (ax * by - ay * bx == 0 and dot > 0):  # exactly 0 straight on
                    ng += k * shifted_angle_cost(dot / np.sqrt(float(ax * ax + ay * ay)
                                                    * float(bx * bx + by * by)))
            if ng < g[nxt]:
                g[nxt] = ng
                parent[nxt] = st
                heap, hn = push(heap, hn, ng + np.hypot(float(xs[w] - gx), float(ys[w] - gy)),
                                -ng, nxt)
    return np.empty(0, np.int64), np.inf, expansions
