"""The RK4 force-field smoother's integration loop on a grid (paper eq. 6-9), compiled.

The whole loop of :func:`improved_astar.smoothing.rk4.integrate_reference` (the numpy
reference, which the tests hold this to ~1e-9) with the exact grid repulsion of
:class:`improved_astar.smoothing.checkers.GridChecker` inline, for detection radii below one
cell. It mirrors the reference operation by operation (same tie-breaks, same evaluation order)
so both follow the same trajectory. ``padded``: occupancy ``[y, x]`` with ONE ring of border
cells (blocked when ``border``); map point p is padded point p + 1; the map is
``padded.shape[::-1] - 2`` cells.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import INF


@njit(cache=True, inline="always")
def _rk4_escape(padded, lx, ly):
    # Unit direction from a point inside the obstacles (padded coords) to the nearest point of
    # the union of the free closed squares (zero when on it or when no cell is free): rings of
    # cells around the point's cell until the next ring cannot be closer (ring k >= k - 1).
    h, w = padded.shape
    cx = int(min(max(np.floor(lx), -1.0), float(w)))
    cy = int(min(max(np.floor(ly), -1.0), float(h)))
    best = INF
    ex = 0.0
    ey = 0.0
    k0 = max(max(-cx, cx - (w - 1)), max(-cy, cy - (h - 1)), 0)
    for k in range(k0, k0 + max(h, w) + 2):
        if k >= 1 and float(k - 1) * float(k - 1) >= best:
            break
        for y in range(max(cy - k, 0), min(cy + k, h - 1) + 1):
            edge_row = y == cy - k or y == cy + k
            x = cx - k
            while x <= cx + k:
                if 0 <= x < w and not padded[y, x]:
                    nx = min(max(lx, float(x)), float(x) + 1.0)
                    ny = min(max(ly, float(y)), float(y) + 1.0)
                    d2 = (nx - lx) * (nx - lx) + (ny - ly) * (ny - ly)
                    if d2 < best:
                        best = d2
                        ex = nx
                        ey = ny
                # interior rows of the ring: only its two end columns
                x = x + 1 if (edge_row or k == 0) else x + 2 * k
    depth = np.sqrt(best)
    if depth > 0.0 and depth < INF:
        return (ex - lx) / depth, (ey - ly) / depth
    return 0.0, 0.0


@njit(cache=True, inline="always")
def _rk4_near(padded, border, px, py, radius):
    # (distance, direction x, direction y) from map point (px, py) to the nearest obstacle
    # square, exact when below ``radius`` (< 1), distance inf beyond it; inside (distance 0):
    # the direction out of the obstacles (GridChecker.repulsion).
    h, w = padded.shape
    lx = px + 1.0
    ly = py + 1.0
    d = INF
    dx = 0.0
    dy = 0.0
    if border and (px < 0.0 or px > w - 2.0 or py < 0.0 or py > h - 2.0):
        d = 0.0  # outside the map: the border is an obstacle
    else:
        fx = np.floor(lx)
        fy = np.floor(ly)
        cx = int(fx)
        cy = int(fy)
        interior = 1 <= cx < w - 1 and 1 <= cy < h - 1
        if border and not interior:
            d = 0.0  # on the (blocked) ring
        elif interior or (-1 <= cx <= w and -1 <= cy <= h):
            # Only the 3 x 3 squares around the cell can be closer than one cell; the first
            # minimum in row-major (dy, dx) order, as DistanceField._query_near.
            fracx = lx - fx
            fracy = ly - fy
            best = INF
            sx = 0
            sy = 0
            for oy in range(-1, 2):
                yy = cy + oy
                if oy == -1:
                    gy = fracy * fracy
                elif oy == 0:
                    gy = 0.0
                else:
                    gy = (1.0 - fracy) * (1.0 - fracy)
                for ox in range(-1, 2):
                    xx = cx + ox
                    if xx < 0 or xx >= w or yy < 0 or yy >= h or not padded[yy, xx]:
                        continue
                    if ox == -1:
                        gx = fracx * fracx
                    elif ox == 0:
                        gx = 0.0
                    else:
                        gx = (1.0 - fracx) * (1.0 - fracx)
                    d2 = gy + gx
                    if d2 < best:
                        best = d2
                        sx = xx
                        sy = yy
            if best <= radius * radius:
                d = np.sqrt(best)
                if d > 0.0:
                    nx = min(max(lx, float(sx)), float(sx) + 1.0) - 1.0
                    ny = min(max(ly, float(sy)), float(sy) + 1.0) - 1.0
                    dx = (px - nx) / d
                    dy = (py - ny) / d
    if d == 0.0:
        dx, dy = _rk4_escape(padded, lx, ly)
    return d, dx, dy


@njit(cache=True)
def _rk4_force(p, p0, out, padded, border, alpha, beta, gamma, radius, dmin, fixed):
    # Eq. 7-9 at p into ``out``; returns the largest stiffness bound over the points
    # (alpha + 4 beta, plus gamma |d/dd eq. 9| where the repulsion acts; end points included).
    m = p.shape[0]
    spring = alpha + 4.0 * beta
    worst = spring
    for i in range(m):
        fx = alpha * (p0[i, 0] - p[i, 0])
        fy = alpha * (p0[i, 1] - p[i, 1])
        if 0 < i < m - 1:
            fx += beta * (p[i - 1, 0] + p[i + 1, 0] - 2.0 * p[i, 0])
            fy += beta * (p[i - 1, 1] + p[i + 1, 1] - 2.0 * p[i, 1])
        if gamma != 0.0:
            d, ux, uy = _rk4_near(padded, border, p[i, 0], p[i, 1], radius)
            if d < radius:
                de = max(d, dmin)
                mag = gamma * ((1.0 / de - 1.0 / radius) / (de * de))
                fx += mag * ux
                fy += mag * uy
                s = spring + gamma * abs(-3.0 / de**4.0 + 2.0 / (radius * de**3.0))
                if s > worst:
                    worst = s
        out[i, 0] = fx
        out[i, 1] = fy
    if fixed:
        out[0, 0] = 0.0
        out[0, 1] = 0.0
        out[m - 1, 0] = 0.0
        out[m - 1, 1] = 0.0
    return worst


@njit(cache=True)
def _rk4_stage(p, k, c, q):
    for i in range(p.shape[0]):
        q[i, 0] = p[i, 0] + c * k[i, 0]
        q[i, 1] = p[i, 1] + c * k[i, 1]


@njit(cache=True)
def rk4_integrate_grid(p0, padded, border, alpha, beta, gamma, radius, min_distance, step,
                       max_iterations, threshold, fixed, stable, limit, floor):
    """RK4 iterations of the smoother on a grid (radius < 1). Returns ``(p, iterations,
    final_change, min_step, changes, steps, diverged)``; ``changes``/``steps`` hold the
    per-iteration values (first ``iterations`` entries). ``stable``/``limit``: target and
    accepted ``h * stiffness``; ``floor``: the smallest step."""
    m = p0.shape[0]
    p = p0.copy()
    q = np.empty_like(p0)
    k1 = np.empty_like(p0)
    k2 = np.empty_like(p0)
    k3 = np.empty_like(p0)
    k4 = np.empty_like(p0)
    changes = np.empty(max_iterations)
    steps = np.empty(max_iterations)
    min_step = INF
    change = 0.0
    iterations = 0
    for it in range(max_iterations):
        s1 = _rk4_force(p, p0, k1, padded, border, alpha, beta, gamma, radius, min_distance,
                        fixed)
        h = min(max(stable / s1, floor), step) if s1 > 0.0 else step
        for _attempt in range(8):
            _rk4_stage(p, k1, 0.5 * h, q)
            s2 = _rk4_force(q, p0, k2, padded, border, alpha, beta, gamma, radius,
                            min_distance, fixed)
            _rk4_stage(p, k2, 0.5 * h, q)
            s3 = _rk4_force(q, p0, k3, padded, border, alpha, beta, gamma, radius,
                            min_distance, fixed)
            _rk4_stage(p, k3, h, q)
            s4 = _rk4_force(q, p0, k4, padded, border, alpha, beta, gamma, radius,
                            min_distance, fixed)
            worst = max(s2, s3, s4)
            if h * worst <= limit or h <= floor:
                break
            h = max(stable / worst, floor)
        c = h / 6.0
        biggest = 0.0
        finite = True
        for i in range(m):
            ddx = c * (k1[i, 0] + 2.0 * k2[i, 0] + 2.0 * k3[i, 0] + k4[i, 0])
            ddy = c * (k1[i, 1] + 2.0 * k2[i, 1] + 2.0 * k3[i, 1] + k4[i, 1])
            p[i, 0] = p[i, 0] + ddx
            p[i, 1] = p[i, 1] + ddy
            if not (np.isfinite(p[i, 0]) and np.isfinite(p[i, 1])):
                finite = False
            biggest = max(biggest, ddx * ddx + ddy * ddy)
        if not finite:
            return p, iterations, change, min_step, changes, steps, True
        change = np.sqrt(biggest) * (step / h)
        changes[it] = change
        steps[it] = h
        iterations = it + 1
        min_step = min(min_step, h)
        if change < threshold:
            break
    return p, iterations, change, min_step, changes, steps, False
