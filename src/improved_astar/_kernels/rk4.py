"""The RK4 force-field smoother's integration loop on a grid (paper eq. 6-9), compiled.

The whole loop of :func:`improved_astar.smoothing.rk4.integrate_reference` (the numpy
reference, which the tests hold this to ~1e-9) with the exact grid repulsion of
:class:`improved_astar.smoothing.checkers.GridChecker` inline (nearest obstacle or summed over
the squares), for detection radii up to one cell, and the clearance constraint: exact
segment-to-square distances (:func:`segment_obstacle`) and the projection after each step
(:func:`project_clearance`, which the reference calls too). It mirrors the reference
operation by operation (same tie-breaks, same evaluation order) so both follow the same
trajectory. ``padded``: occupancy ``[y, x]`` with ONE ring of border cells (blocked when
``border``); map point p is padded point p + 1; the map is ``padded.shape[::-1] - 2`` cells.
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


@njit(cache=True, inline="always")
def _rk4_sum(padded, px, py, radius, dmin):
    # Eq. 9 summed over the obstacle squares closer than ``radius`` (<= 1: only the 3 x 3
    # squares around the point's cell can be), for a point outside the obstacles: the sum of
    # (1/d - 1/r) / d**2 times the unit vector away from each square, and the sum of the
    # magnitudes' slopes |d/dd| (each d floored at ``dmin``). Row-major (dy, dx) order, as
    # GridChecker.repulsion_terms.
    h, w = padded.shape
    lx = px + 1.0
    ly = py + 1.0
    cx = int(np.floor(lx))
    cy = int(np.floor(ly))
    vx = 0.0
    vy = 0.0
    slope = 0.0
    for oy in range(-1, 2):
        yy = cy + oy
        for ox in range(-1, 2):
            xx = cx + ox
            if xx < 0 or xx >= w or yy < 0 or yy >= h or not padded[yy, xx]:
                continue
            nx = min(max(lx, float(xx)), float(xx) + 1.0)
            ny = min(max(ly, float(yy)), float(yy) + 1.0)
            d2 = (lx - nx) * (lx - nx) + (ly - ny) * (ly - ny)
            if d2 >= radius * radius or d2 == 0.0:
                continue
            d = np.sqrt(d2)
            de = max(d, dmin)
            mag = (1.0 / de - 1.0 / radius) / (de * de)
            vx += mag * (lx - nx) / d
            vy += mag * (ly - ny) / d
            slope += abs(-3.0 / de**4.0 + 2.0 / (radius * de**3.0))
    return vx, vy, slope


@njit(cache=True)
def _rk4_force(p, p0, out, padded, border, alpha, beta, gamma, radius, floors, fixed, summed):
    # Eq. 7-9 at p into ``out``; returns the largest stiffness bound over the points
    # (alpha + 4 beta, plus gamma |d/dd eq. 9| where the repulsion acts; end points included).
    # ``summed``: eq. 9 summed over the obstacle squares within r, else from the nearest
    # obstacle point; inside an obstacle both push out along the way out. ``floors`` (M,):
    # each point's floor of d (none of eq. 9 where it reaches r).
    m = p.shape[0]
    spring = alpha + 4.0 * beta
    worst = spring
    for i in range(m):
        fx = alpha * (p0[i, 0] - p[i, 0])
        fy = alpha * (p0[i, 1] - p[i, 1])
        if 0 < i < m - 1:
            fx += beta * (p[i - 1, 0] + p[i + 1, 0] - 2.0 * p[i, 0])
            fy += beta * (p[i - 1, 1] + p[i + 1, 1] - 2.0 * p[i, 1])
        if gamma != 0.0 and floors[i] < radius:
            dmin = floors[i]
            d, ux, uy = _rk4_near(padded, border, p[i, 0], p[i, 1], radius)
            if summed and d > 0.0 and d < radius:
                vx, vy, slope = _rk4_sum(padded, p[i, 0], p[i, 1], radius, dmin)
                fx += gamma * vx
                fy += gamma * vy
                s = spring + gamma * slope
                if s > worst:
                    worst = s
            elif d < radius:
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


# -- the clearance constraint ------------------------------------------------------------------
@njit(cache=True, inline="always")
def _clamp(v, lo, hi):
    return min(max(v, lo), hi)


@njit(cache=True)
def _segment_square(ax, ay, bx, by, x0, y0):
    # Closest points of segment a -> b and the closed unit square [x0, x0+1] x [y0, y0+1]:
    # (distance, point on the segment, point on the square); 0 and the entry point when the
    # segment meets the square. Disjoint convex sets in 2-D: the closest pair involves an end
    # point of the segment or a corner of the square.
    x1 = x0 + 1.0
    y1 = y0 + 1.0
    dx = bx - ax
    dy = by - ay
    t0 = 0.0
    t1 = 1.0
    hit = True
    for k in range(4):
        if k == 0:
            pk, qk = -dx, ax - x0
        elif k == 1:
            pk, qk = dx, x1 - ax
        elif k == 2:
            pk, qk = -dy, ay - y0
        else:
            pk, qk = dy, y1 - ay
        if pk == 0.0:
            if qk < 0.0:
                hit = False
        else:
            r = qk / pk
            if pk < 0.0:
                t0 = max(t0, r)
            else:
                t1 = min(t1, r)
    if hit and t0 <= t1:
        mx = ax + t0 * dx
        my = ay + t0 * dy
        return 0.0, mx, my, mx, my
    best = INF
    mx = ax
    my = ay
    qx = ax
    qy = ay
    for k in range(2):  # the segment's end points against the square
        ex = ax if k == 0 else bx
        ey = ay if k == 0 else by
        cx = _clamp(ex, x0, x1)
        cy = _clamp(ey, y0, y1)
        d2 = (ex - cx) * (ex - cx) + (ey - cy) * (ey - cy)
        if d2 < best:
            best, mx, my, qx, qy = d2, ex, ey, cx, cy
    dd = dx * dx + dy * dy
    for k in range(4):  # the square's corners against the segment
        cx = x0 if k % 2 == 0 else x1
        cy = y0 if k < 2 else y1
        s = _clamp(((cx - ax) * dx + (cy - ay) * dy) / dd, 0.0, 1.0) if dd > 0.0 else 0.0
        ex = ax + s * dx
        ey = ay + s * dy
        d2 = (ex - cx) * (ex - cx) + (ey - cy) * (ey - cy)
        if d2 < best:
            best, mx, my, qx, qy = d2, ex, ey, cx, cy
    return np.sqrt(best), mx, my, qx, qy


@njit(cache=True)
def segment_obstacle(padded, border, ax, ay, bx, by, limit):
    """Exact distance from segment a -> b (map coordinates) to the obstacle squares of
    ``padded`` (one ring of border cells, blocked when ``border``; outside it, with
    ``border``, everything is blocked), with the closest point on the segment and on the
    obstacles: ``(d, mx, my, qx, qy)``. Exact when ``d <= limit``; ``(inf, ...)`` beyond."""
    h, w = padded.shape
    if border and (min(ax, bx) < 0.0 or max(ax, bx) > w - 2.0 or min(ay, by) < 0.0
                   or max(ay, by) > h - 2.0):
        ex, ey = (ax, ay) if (ax < 0.0 or ax > w - 2.0 or ay < 0.0 or ay > h - 2.0) else (bx, by)
        return 0.0, ex, ey, ex, ey
    # A square closer than ``limit`` lies within floor(limit) + 1 cells of the segment's box.
    reach = int(np.floor(limit)) + 1
    lx0 = int(np.floor(min(ax, bx) + 1.0)) - reach
    lx1 = int(np.floor(max(ax, bx) + 1.0)) + reach
    ly0 = int(np.floor(min(ay, by) + 1.0)) - reach
    ly1 = int(np.floor(max(ay, by) + 1.0)) + reach
    best = INF
    mx = my = qx = qy = 0.0
    for yy in range(max(ly0, 0), min(ly1, h - 1) + 1):
        for xx in range(max(lx0, 0), min(lx1, w - 1) + 1):
            if not padded[yy, xx]:
                continue
            d, ex, ey, cx, cy = _segment_square(ax, ay, bx, by, float(xx) - 1.0,
                                                float(yy) - 1.0)
            if d < best:
                best, mx, my, qx, qy = d, ex, ey, cx, cy
    if best > limit:
        return INF, ax, ay, ax, ay
    return best, mx, my, qx, qy


@njit(cache=True)
def segment_clearances(p, padded, border, limit):
    """``(M - 1,)``: the exact obstacle distance of each segment of ``p`` ``(M, 2)``, inf
    where it exceeds ``limit``."""
    m = p.shape[0]
    out = np.empty(max(m - 1, 0))
    for i in range(m - 1):
        out[i] = segment_obstacle(padded, border, p[i, 0], p[i, 1], p[i + 1, 0], p[i + 1, 1],
                                  limit)[0]
    return out


# A segment meets its target within _SLACK of it (the repair's exact check accepts 1e-9);
# pushes go _OVERSHOOT beyond, so round-off does not leave a segment just short. After
# _HALVINGS pulls a point is put on its anchor.
_SLACK = 1e-10
_HALVINGS = 40
# Pushes go this far beyond the target, so round-off does not leave a segment just short.
_OVERSHOOT = 1e-11


@njit(cache=True)
def _short(p, padded, border, targets, i):
    # Whether segment i of p is closer than its target.
    t = targets[i]
    if t <= 0.0:
        return False
    return segment_obstacle(padded, border, p[i, 0], p[i, 1], p[i + 1, 0], p[i + 1, 1],
                            t)[0] < t - _SLACK


@njit(cache=True)
def project_clearance(p, anchor, padded, border, targets, fixed, sweeps):
    """The clearance constraint as a projection, in place: afterwards every segment ``i`` of
    ``p`` ``(M, 2)`` is at least ``targets[i]`` (within 1e-10) from the obstacles, provided
    the same holds for ``anchor`` ``(M, 2)``: the points before the step (the input, whose
    clearance the targets are taken from, at the first step; a projected step after it).

    First up to ``sweeps`` passes of pushes: a segment closer than its target is translated
    along the normal from its nearest obstacle point, its two end points in proportion to
    where along it that point lies (fixed end points stay); each pass looks only at the
    segments beside a moved point. That resolves almost everything; what it cannot (where
    two constraints meet exactly, e.g. a gap exactly as wide as the target: a push away from
    one side is a push into the other) is then pulled back: each end point of a segment still
    short moves halfway back to its ``anchor`` until the segment passes (after 40 halvings it
    is on ``anchor``, where it passes by induction). That is a shorter step there, not a
    return to the input. Returns the number of end points pulled back."""
    m = p.shape[0]
    # Only segments next to a moved point can have become short: a worklist per pass.
    dirty = np.empty(m - 1, np.bool_)
    for i in range(m - 1):
        dirty[i] = targets[i] > 0.0
    for _sweep in range(sweeps):
        short = False
        for i in range(m - 1):
            if not dirty[i]:
                continue
            dirty[i] = False
            t = targets[i]
            d, mx, my, qx, qy = segment_obstacle(padded, border, p[i, 0], p[i, 1],
                                                 p[i + 1, 0], p[i + 1, 1], t)
            if d >= t - _SLACK:
                continue
            short = True
            dirty[i] = True  # checked again next pass
            if d == 0.0:
                continue  # no normal inside an obstacle: pulled back below
            nx = (mx - qx) / d
            ny = (my - qy) / d
            sx = p[i + 1, 0] - p[i, 0]
            sy = p[i + 1, 1] - p[i, 1]
            ss = sx * sx + sy * sy
            s = _clamp(((mx - p[i, 0]) * sx + (my - p[i, 1]) * sy) / ss, 0.0, 1.0) \
                if ss > 0.0 else 0.5
            wa = 0.0 if (fixed and i == 0) else 1.0 - s
            wb = 0.0 if (fixed and i + 1 == m - 1) else s
            norm = wa * (1.0 - s) + wb * s  # how far the closest point moves per unit push
            if norm <= 1e-3:
                continue
            push = min((t - d + _OVERSHOOT) / norm, 1.0)
            p[i, 0] += wa * push * nx
            p[i, 1] += wa * push * ny
            p[i + 1, 0] += wb * push * nx
            p[i + 1, 1] += wb * push * ny
            if i > 0 and wa > 0.0:
                dirty[i - 1] = targets[i - 1] > 0.0
            if i + 1 < m - 1 and wb > 0.0:
                dirty[i + 1] = targets[i + 1] > 0.0
        if not short:
            return 0
    halvings = np.zeros(m, np.int64)
    pulled = 0
    for i in range(m - 1):
        dirty[i] = targets[i] > 0.0
    changed = True
    while changed:
        changed = False
        for i in range(m - 1):
            if not dirty[i]:
                continue
            dirty[i] = False
            if not _short(p, padded, border, targets, i):
                continue
            for j in (i, i + 1):
                if halvings[j] >= _HALVINGS or (fixed and (j == 0 or j == m - 1)):
                    continue
                if halvings[j] == 0:
                    pulled += 1
                halvings[j] += 1
                if halvings[j] >= _HALVINGS:
                    p[j, 0] = anchor[j, 0]
                    p[j, 1] = anchor[j, 1]
                else:
                    p[j, 0] = anchor[j, 0] + 0.5 * (p[j, 0] - anchor[j, 0])
                    p[j, 1] = anchor[j, 1] + 0.5 * (p[j, 1] - anchor[j, 1])
                changed = True
                for k in (j - 1, j):  # the segments beside the moved point
                    if 0 <= k < m - 1:
                        dirty[k] = targets[k] > 0.0
    return pulled


@njit(cache=True)
def _rk4_stage(p, k, c, q):
    for i in range(p.shape[0]):
        q[i, 0] = p[i, 0] + c * k[i, 0]
        q[i, 1] = p[i, 1] + c * k[i, 1]


@njit(cache=True)
def rk4_integrate_grid(p0, padded, border, alpha, beta, gamma, radius, floors, step,
                       max_iterations, threshold, fixed, stable, limit, floor, summed,
                       targets, sweeps):
    """RK4 iterations of the smoother on a grid (radius <= 1). Returns ``(p, iterations,
    final_change, min_step, changes, steps, diverged)``; ``changes``/``steps`` hold the
    per-iteration values (first ``iterations`` entries). ``stable``/``limit``: target and
    accepted ``h * stiffness``; ``floor``: the smallest step; ``summed``: eq. 9 summed over
    the squares within r; ``targets`` ``(M - 1,)``: each segment's clearance, enforced by
    :func:`project_clearance` after every step (``sweeps`` passes; none when all are 0)."""
    m = p0.shape[0]
    p = p0.copy()
    q = np.empty_like(p0)
    k1 = np.empty_like(p0)
    k2 = np.empty_like(p0)
    k3 = np.empty_like(p0)
    k4 = np.empty_like(p0)
    before = np.empty_like(p0)
    changes = np.empty(max_iterations)
    steps = np.empty(max_iterations)
    min_step = INF
    change = 0.0
    iterations = 0
    constrained = False
    for i in range(targets.shape[0]):
        if targets[i] > 0.0:
            constrained = True
    for it in range(max_iterations):
        s1 = _rk4_force(p, p0, k1, padded, border, alpha, beta, gamma, radius, floors,
                        fixed, summed)
        h = min(max(stable / s1, floor), step) if s1 > 0.0 else step
        for _attempt in range(8):
            _rk4_stage(p, k1, 0.5 * h, q)
            s2 = _rk4_force(q, p0, k2, padded, border, alpha, beta, gamma, radius,
                            floors, fixed, summed)
            _rk4_stage(p, k2, 0.5 * h, q)
            s3 = _rk4_force(q, p0, k3, padded, border, alpha, beta, gamma, radius,
                            floors, fixed, summed)
            _rk4_stage(p, k3, h, q)
            s4 = _rk4_force(q, p0, k4, padded, border, alpha, beta, gamma, radius,
                            floors, fixed, summed)
            worst = max(s2, s3, s4)
            if h * worst <= limit or h <= floor:
                break
            h = max(stable / worst, floor)
        c = h / 6.0
        finite = True
        for i in range(m):
            before[i, 0] = p[i, 0]
            before[i, 1] = p[i, 1]
            p[i, 0] = p[i, 0] + c * (k1[i, 0] + 2.0 * k2[i, 0] + 2.0 * k3[i, 0] + k4[i, 0])
            p[i, 1] = p[i, 1] + c * (k1[i, 1] + 2.0 * k2[i, 1] + 2.0 * k3[i, 1] + k4[i, 1])
            if not (np.isfinite(p[i, 0]) and np.isfinite(p[i, 1])):
                finite = False
        if not finite:
            return p, iterations, change, min_step, changes, steps, True
        if constrained:
            project_clearance(p, before, padded, border, targets, fixed, sweeps)
        biggest = 0.0
        for i in range(m):  # the net displacement: a step the constraint undoes is no change
            ddx = p[i, 0] - before[i, 0]
            ddy = p[i, 1] - before[i, 1]
            biggest = max(biggest, ddx * ddx + ddy * ddy)
        change = np.sqrt(biggest) * (step / h)
        changes[it] = change
        steps[it] = h
        iterations = it + 1
        min_step = min(min_step, h)
        if change < threshold:
            break
    return p, iterations, change, min_step, changes, steps, False
