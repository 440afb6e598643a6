"""The compiled core: every hot loop of the library, in one numba module.

Nothing here is public. ``search.py`` wraps these kernels in a plain Python API and owns
validation; the kernels trust their inputs.

Grids arrive *padded* and *flattened*: a blocked border of ``PAD`` cells surrounds the map so
neighbour lookups need no bounds checks, and cell ``(x, y)`` of the map is flat index
``(y + PAD) * Wp + (x + PAD)`` with ``Wp = W + 2 * PAD``. ``free`` arrays are ``uint8``
(1 = free).

Priority queues are binary heaps of ``(key, tie, value)`` rows ordered by ``(key, tie)``
lexicographically. Most grow by doubling, so every push returns the (possibly new) array;
paper mode's has a fixed capacity instead (a reassigned array costs ~20 % there) and drops
its stale entries when full. Duplicates are pushed instead of decreasing keys; stale entries
are skipped when popped.

Speed notes (measured with ``benchmarks/bench_search.py``): basic A* without corner cutting
runs as jump point search; the heap deletes bottom-up with branch-free comparisons; A* with a
consistent heuristic sends successors whose f equals the current one to a LIFO stack instead
of the heap; paper mode keeps its best new entry out of the heap while it is the next pop
(exact order kept); the lattice prunes dominated (cell, heading) states and keeps a cell's
costs in one cache line. Tried and dropped because they did not pay here: JPS+ jump tables
per map (the lookups cost what the scans cost on random maps, plus ~70 ms per 1000 x 1000 map
to build), records instead of parallel arrays, transparent huge pages and int32 parents for
the lattice arrays, a 4-ary heap, the paper-mode held entry in JPS, a bucket queue (exact
order; 15-200 % slower than the heap for paper mode, whose open list stays small), a
fixed-capacity heap for JPS (8 %) and the lattice (none), pruning lattice reversals (no
fewer expansions), and a lattice heuristic adding 0.25 k per direction change still needed
(a min-link BFS: 25 % fewer states, but the BFS costs what they saved). Bidirectional search
does not pay either: on the random 1000 x 1000 map MM must expand 373k cells where A* must
expand 291k (scipy distances).
"""

from __future__ import annotations

import numpy as np
from numba import njit

PAD = 2  # wide enough for the knight moves of the 16-heading lattice
SQRT2 = np.sqrt(2.0)
INF = np.inf

# node states
UNSEEN, OPEN, CLOSED = 0, 1, 2
# lattice run status
RUNNING, FOUND, FAILED = 0, 1, 2


# -- binary heap ---------------------------------------------------------------------------
# One (capacity, 3) float64 array of rows (key, tie, value): an entry is one cache line, and
# node ids are exact as floats below 2**53.
@njit(cache=True)
def _grow(h):
    out = np.empty((2 * h.shape[0] + 16, 3), np.float64)
    out[: h.shape[0]] = h
    return out


@njit(cache=True, inline="always")
def _less(k1, t1, k2, t2):
    # (key, tie) lexicographic, written with & and | so it compiles to selects, not branches
    return (k1 < k2) | ((k1 == k2) & (t1 < t2))


@njit(cache=True, inline="always")
def _sift_up(h, i, key, tie, val):
    """Place entry (key, tie, val) at hole i or above it, moving larger parents down."""
    while i > 0:
        p = (i - 1) >> 1
        if _less(key, tie, h[p, 0], h[p, 1]):
            h[i, 0] = h[p, 0]
            h[i, 1] = h[p, 1]
            h[i, 2] = h[p, 2]
            i = p
        else:
            break
    h[i, 0] = key
    h[i, 1] = tie
    h[i, 2] = val


@njit(cache=True, inline="always")
def _push_in(h, n, key, tie, val):
    """Push into a heap with room for it (no growth, so the array is never reassigned)."""
    _sift_up(h, n, key, tie, val)
    return n + 1


@njit(cache=True, inline="always")
def _push(h, n, key, tie, val):
    """Push, growing the heap when full; returns ``(heap, new size)``."""
    if n == h.shape[0]:
        h = _grow(h)
    return h, _push_in(h, n, key, tie, val)


@njit(cache=True, inline="always")
def _pop(h, n):
    """Remove the top entry; returns (value, key, tie, new size). Requires n > 0.

    Bottom-up deletion (Wegener): the hole goes down to a leaf along the smaller children
    (one comparison per level), then the last entry sifts up from there - it belongs near
    the bottom, so that is short. About a third faster than the textbook sift-down here.
    """
    key = h[0, 0]
    tie = h[0, 1]
    val = np.int64(h[0, 2])
    n -= 1
    if n > 0:
        lk = h[n, 0]
        lt = h[n, 1]
        lv = h[n, 2]
        i = 0
        while True:
            c = 2 * i + 1
            if c + 1 < n:
                c += _less(h[c + 1, 0], h[c + 1, 1], h[c, 0], h[c, 1])
            elif c >= n:
                break
            h[i, 0] = h[c, 0]
            h[i, 1] = h[c, 1]
            h[i, 2] = h[c, 2]
            i = c
        _sift_up(h, i, lk, lt, lv)
    return val, key, tie, n


@njit(cache=True)
def heap_push(h, n, key, tie, val):
    """Python-callable push (setup code only; kernels use the inlined one)."""
    return _push(h, n, key, tie, val)


@njit(cache=True)
def _compact(h, n, state, stamp):
    """Drop the stale entries of a paper-mode heap (closed nodes, or a seq that is not the
    node's stamp) and restore the heap order; returns the new size. (key, seq) is a strict
    total order, so the pops that follow are the same as without compaction."""
    m = 0
    for i in range(n):
        v = np.int64(h[i, 2])
        if state[v] != CLOSED and h[i, 1] == stamp[v]:
            h[m, 0] = h[i, 0]
            h[m, 1] = h[i, 1]
            h[m, 2] = h[i, 2]
            m += 1
    k = 0
    for i in range(m):  # re-insert in place: entry i sifts up within the first i + 1 rows
        k = _push_in(h, k, h[i, 0], h[i, 1], h[i, 2])
    return m


def new_heap(capacity: int = 1024) -> np.ndarray:
    return np.empty((capacity, 3), np.float64)


# -- helpers ---------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _octile(dx, dy):
    ax = abs(dx)
    ay = abs(dy)
    if ax < ay:
        return (SQRT2 - 1.0) * ax + ay
    return (SQRT2 - 1.0) * ay + ax


@njit(cache=True, inline="always")
def _heuristic(kind, dx, dy):
    if kind == 0:
        return _octile(dx, dy)
    return np.sqrt(float(dx * dx + dy * dy))


@njit(cache=True, inline="always")
def _landmark_bound(lm, lmg, u):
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
def _h(kind, dx, dy, lm, lmg, u):
    """Heuristic kind 0 octile, 1 Euclidean, 2 octile or landmarks, whichever is larger.
    Without landmarks ``lm`` is None: numba then compiles the kernel without the branch."""
    if kind == 1:
        return np.sqrt(float(dx * dx + dy * dy))
    h = _octile(dx, dy)
    if lm is not None:
        b = _landmark_bound(lm, lmg, u)
        if b > h:
            h = b
    return h


@njit(cache=True, inline="always")
def _diag_ok(free, idx, ox, oy, corner_cutting):
    # a diagonal move needs both cardinal cells beside it free, unless corner cutting is on
    if corner_cutting:
        return True
    return free[idx + ox] != 0 and free[idx + oy] != 0


@njit(cache=True)
def _angle_cost(cos_t):
    """Paper eq. 5."""
    if cos_t > 0.0:
        return 2.0 * np.exp(-cos_t) - 1.0
    return 1.0 - cos_t


@njit(cache=True)
def _trace(parent, node):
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


# -- basic A* over cells -------------------------------------------------------------------
# _FAST_STACK: with a consistent heuristic A* closes nodes in non-decreasing f, so a
# successor whose f equals the f being expanded (moving straight at the goal, the common
# case on octile grids) is a valid next pop with its final g. It goes on a LIFO stack that is
# drained before the heap: no heap traffic for it. F_EPS only absorbs float rounding.
F_EPS = 1e-9
# The 8 moves, counter-clockwise from +x; odd indices are the diagonals.
_DX8 = np.array([1, 1, 0, -1, -1, -1, 0, 1], np.int64)
_DY8 = np.array([0, 1, 1, 1, 0, -1, -1, -1], np.int64)


def astar_cells(free, wp, start, goal, corner_cutting, heuristic, lm=None, lmg=None):
    """Basic A* (paper eq. 1-2) over the 8-connected padded grid; ``heuristic`` as in
    :func:`astar_jps`.

    Ties on f are broken toward the larger g (deeper nodes first), which does not change
    the returned cost. Returns ``(path_flat_indices, cost, expansions)``; an empty path
    when the goal is unreachable.
    """
    return _astar_cells(free, wp, start, goal, corner_cutting, heuristic, lm, lmg)


@njit(cache=True)
def _astar_cells(free, wp, start, goal, corner_cutting, heuristic, lm, lmg):
    n = free.shape[0]
    state = np.zeros(n, np.uint8)
    g = np.empty(n, np.float64)
    parent = np.empty(n, np.int64)
    offs = _DY8 * wp + _DX8
    gx = goal % wp
    gy = goal // wp
    heap = np.empty((1024, 3), np.float64)
    hn = 0
    g[start] = 0.0
    parent[start] = -1
    state[start] = OPEN
    heap, hn = _push(heap, hn, _h(heuristic, start % wp - gx, start // wp - gy, lm, lmg, start),
                     0.0, start)
    stack = np.empty(n, np.int64)  # see _FAST_STACK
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
            v, f_min, tie, hn = _pop(heap, hn)
            if state[v] == CLOSED or -tie != g[v]:
                continue  # stale duplicate
        state[v] = CLOSED
        expansions += 1
        if v == goal:
            return _trace(parent, v), g[v], expansions
        gv = g[v]
        vx = v % wp
        vy = v // wp
        for m in range(8):
            u = v + offs[m]
            if free[u] == 0 or state[u] == CLOSED:
                continue
            if m & 1:
                if not _diag_ok(free, v, offs[(m + 7) & 7], offs[(m + 1) & 7], corner_cutting):
                    continue
                ng = gv + SQRT2
            else:
                ng = gv + 1.0
            if state[u] == UNSEEN or ng < g[u]:
                g[u] = ng
                parent[u] = v
                state[u] = OPEN
                f = ng + _h(heuristic, vx + _DX8[m] - gx, vy + _DY8[m] - gy, lm, lmg, u)
                if f - f_min <= F_EPS:
                    stack[sn] = u
                    sn += 1
                else:
                    heap, hn = _push(heap, hn, f, -ng, u)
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
    pts = _trace(parent, node)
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


# Measured on random 20 % 1000 x 1000 maps (bench_search.py; ~140k jump points, ~100k heap
# pushes, ~7 cells scanned per jump point) and dropped because they did not pay: bit-packed
# rows and columns with trailing/leading-zero scans (JPS-B; a scan got ~3x cheaper, the
# search ~2% faster: scans are short on random maps and not where the time goes); pruning
# intermediate diagonal jump points (the straight successors of every diagonal cell are
# generated at once: 15-40% slower, because the deferred ones of diagonal points that are
# never expanded now reach the heap); a queue of equal-f groups behind a hash (slower); a
# 4-ary heap (~1% of the search); one record per cell instead of parallel arrays (no change).
#
# Open list of the jump point search: a binary heap of (f, node) rows, 16 bytes an entry and
# one comparison per level. No tie-break on g: nodes whose f equals the current one go to the
# fast stack (LIFO, so deeper first) and never reach the heap; among heap entries the order of
# equal keys changed neither the expansions nor the time measurably.
@njit(cache=True)
def _grow_keyed(h):
    out = np.empty((2 * h.shape[0] + 16, 2), np.float64)
    out[: h.shape[0]] = h
    return out


@njit(cache=True, inline="always")
def _sift_up_keyed(h, i, key, val):
    while i > 0:
        p = (i - 1) >> 1
        if key < h[p, 0]:
            h[i, 0] = h[p, 0]
            h[i, 1] = h[p, 1]
            i = p
        else:
            break
    h[i, 0] = key
    h[i, 1] = val


@njit(cache=True, inline="always")
def _push_keyed(h, n, key, val):
    if n == h.shape[0]:
        h = _grow_keyed(h)
    _sift_up_keyed(h, n, key, val)
    return h, n + 1


@njit(cache=True, inline="always")
def _pop_keyed(h, n):
    """Remove the top entry; returns (value, key, new size). Bottom-up deletion as _pop."""
    key = h[0, 0]
    val = np.int64(h[0, 1])
    n -= 1
    if n > 0:
        lk = h[n, 0]
        lv = h[n, 1]
        i = 0
        while True:
            c = 2 * i + 1
            if c + 1 < n:
                c += h[c + 1, 0] < h[c, 0]
            elif c >= n:
                break
            h[i, 0] = h[c, 0]
            h[i, 1] = h[c, 1]
            i = c
        _sift_up_keyed(h, i, lk, lv)
    return val, key, n


@njit(cache=True)
def jps_kernel(free, wp, start, goal, heuristic, lm, lmg, state, g, parent, arrive, stack,
               heap):
    """Basic A* over jump points, no corner cutting: the same optimal cost as
    :func:`astar_cells`. The per-cell arrays (length >= ``free.shape[0]``; ``state`` is
    cleared here, the others need no initialisation), the stack and the heap are scratch
    space from :func:`astar_jps`. Returns ``(path_flat_indices, cost, expansions, stack,
    heap)`` with every cell of the path; the stack and heap may have grown."""
    n = free.shape[0]
    state[:n] = UNSEEN
    offs = _DY8 * wp + _DX8
    gx = goal % wp
    gy = goal // wp
    g[start] = 0.0
    parent[start] = -1
    arrive[start] = 8  # direction of the last move into the node, 8 = start
    state[start] = OPEN
    stack[0] = start  # see _FAST_STACK; the start goes first
    sn = 1
    hn = 0
    f_min = _h(heuristic, start % wp - gx, start // wp - gy, lm, lmg, start)
    expansions = 0
    while hn > 0 or sn > 0:
        if sn > 0:
            sn -= 1
            v = stack[sn]
            if state[v] == CLOSED:
                continue
        else:
            v, f_min, hn = _pop_keyed(heap, hn)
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
        for m in range(8):
            if not (dirs >> m) & 1:
                continue
            if m & 1:
                u, d = _jump_diagonal(free, v, _DX8[m], _DY8[m] * wp, goal)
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
                f = ng + _h(heuristic, vx + d * _DX8[m] - gx, vy + d * _DY8[m] - gy, lm, lmg, u)
                if f - f_min <= F_EPS:
                    if sn == stack.shape[0]:
                        stack = np.concatenate((stack, np.empty_like(stack)))
                    stack[sn] = u
                    sn += 1
                else:
                    heap, hn = _push_keyed(heap, hn, f, u)
    return np.empty(0, np.int64), INF, expansions, stack, heap


# Scratch space of astar_jps, kept between calls: allocating the per-cell arrays afresh costs
# the page faults of first touching them on every query (about 8 ms of a 1000 x 1000 search
# here). A call takes the arrays out of the pool and puts them back, so concurrent calls
# never share them. The pool keeps the arrays of the largest grid searched so far
# (14 bytes per cell); release_jps_scratch() frees them.
_JPS_SCRATCH: list = []


def release_jps_scratch() -> None:
    """Free the scratch arrays kept by :func:`astar_jps`."""
    _JPS_SCRATCH.clear()


def astar_jps(free, wp, start, goal, heuristic, lm=None, lmg=None):
    """Jump point search on the padded flat ``free`` grid (row width ``wp``), no corner
    cutting; ``heuristic`` 0 = octile, 1 = Euclidean, 2 = landmarks ``lm`` (distances from
    each landmark, ``(L, n)``) with ``lmg`` their distances to the goal. Returns
    ``(path_flat_indices, cost, expansions)``: every cell of an optimal path (empty when
    unreachable, cost inf), and the number of jump points closed."""
    n = free.shape[0]
    try:
        scratch = _JPS_SCRATCH.pop()  # atomic: a concurrent call gets none, allocates its own
    except IndexError:
        scratch = None
    if scratch is None or scratch[0].shape[0] < n:
        index = np.int32 if n < 2**31 else np.int64
        scratch = (np.empty(n, np.uint8), np.empty(n, np.float64), np.empty(n, index),
                   np.empty(n, np.uint8), np.empty(1024, index), np.empty((1024, 2), np.float64))
    path, cost, expansions, stack, heap = jps_kernel(free, wp, start, goal, heuristic, lm, lmg,
                                                     *scratch)
    if not _JPS_SCRATCH:  # keep one set
        _JPS_SCRATCH.append(scratch[:4] + (stack, heap))
    return path, cost, expansions


# -- landmark distances -------------------------------------------------------------------------
@njit(cache=True)
def distance_field(free, wp, source, corner_cutting):
    """Dijkstra from ``source`` over the 8-connected padded grid: the exact path length to
    every cell (inf where unreachable), float64 ``(n,)``."""
    n = free.shape[0]
    dist = np.full(n, INF)
    done = np.zeros(n, np.uint8)
    offs = _DY8 * wp + _DX8
    heap = np.empty((1024, 3), np.float64)
    dist[source] = 0.0
    heap, hn = _push(heap, 0, 0.0, 0.0, source)
    while hn > 0:
        v, d, _, hn = _pop(heap, hn)
        if done[v] or d != dist[v]:
            continue
        done[v] = 1
        for m in range(8):
            u = v + offs[m]
            if free[u] == 0 or done[u]:
                continue
            if m & 1:
                if not _diag_ok(free, v, offs[(m + 7) & 7], offs[(m + 1) & 7], corner_cutting):
                    continue
                nd = d + SQRT2
            else:
                nd = d + 1.0
            if nd < dist[u]:
                dist[u] = nd
                heap, hn = _push(heap, hn, nd, 0.0, u)
    return dist


# -- improved A*, paper mode ---------------------------------------------------------------
@njit(cache=True)
def astar_paper(free, wp, start, goal, corner_cutting, heuristic, k, lm, lmg):
    """Improved A* with eq. 3-5 read literally: state = cell, F = g + h + k * angleCost.

    The penalty enters F only (the open-list priority), never g. The open list holds each
    node once, with the F of its latest improvement (the last push wins, older entries are
    stale); ties on F pop in insertion order. A node's angle cost uses the direction from
    its parent's parent to its parent (a) and from its parent to it (b); zero when the
    parent is the start. Returns ``(path_flat_indices, g_of_goal, expansions)``.
    """
    n = free.shape[0]
    state = np.zeros(n, np.uint8)
    g = np.empty(n, np.float64)
    parent = np.empty(n, np.int64)
    stamp = np.empty(n, np.float64)  # insertion number of the live open-list entry
    offs = _DY8 * wp + _DX8
    gx = goal % wp
    gy = goal // wp
    # Fixed capacity, never reassigned in the loop (a growing heap returned by every push
    # costs ~20 % here): n + 16 rows hold every live entry - at most one per open node, the
    # one whose seq is the node's stamp - and _compact drops the stale ones when it fills up.
    heap = np.empty((n + 16, 3), np.float64)
    hn = 0
    seq = 0.0
    g[start] = 0.0
    parent[start] = -1
    state[start] = OPEN
    stamp[start] = seq
    hn = _push_in(heap, hn, _h(heuristic, start % wp - gx, start // wp - gy, lm, lmg, start),
                  seq, start)
    # k * angleCost for (move into v, move out of v), evaluated exactly as eq. 5 is written so
    # F is bit-for-bit the textbook value; row 8: v is the start (no previous move, cost 0)
    kpen = np.zeros((9, 8), np.float64)
    for a in range(8):
        ax = _DX8[a]
        ay = _DY8[a]
        anorm = np.sqrt(float(ax * ax + ay * ay))
        for m in range(8):
            bx = _DX8[m]
            by = _DY8[m]
            cos_t = (ax * bx + ay * by) / (anorm * np.sqrt(float(bx * bx + by * by)))
            kpen[a, m] = k * _angle_cost(cos_t)
    arrive = np.empty(n, np.uint8)  # move index into each node (its parent -> it), 8 = start
    arrive[start] = 8
    # _HELD: the best entry pushed by the last expansion waits outside the heap; it is the
    # next pop whenever it beats the heap's top (often: going straight on lowers F), which
    # saves its push and pop. (F, seq) is a strict total order, so the pops are unchanged.
    held = -1
    held_f = 0.0
    held_seq = 0.0
    expansions = 0
    while hn > 0 or held >= 0:
        if held >= 0 and (hn == 0 or _less(held_f, held_seq, heap[0, 0], heap[0, 1])):
            v = held
            tie = held_seq
            held = -1
        else:
            if held >= 0:
                hn = _push_in(heap, hn, held_f, held_seq, held)
                held = -1
            v, key, tie, hn = _pop(heap, hn)
        if state[v] == CLOSED or tie != stamp[v]:
            continue
        state[v] = CLOSED
        expansions += 1
        if v == goal:
            return _trace(parent, v), g[v], expansions
        if hn + 9 > heap.shape[0]:  # room for this expansion's pushes and the held entry
            hn = _compact(heap, hn, state, stamp)
        gv = g[v]
        a = arrive[v]
        vx = v % wp
        vy = v // wp
        for m in range(8):
            u = v + offs[m]
            if free[u] == 0 or state[u] == CLOSED:
                continue
            if m & 1:
                if not _diag_ok(free, v, offs[(m + 7) & 7], offs[(m + 1) & 7], corner_cutting):
                    continue
                ng = gv + SQRT2
            else:
                ng = gv + 1.0
            if state[u] == UNSEEN or ng < g[u]:
                g[u] = ng
                parent[u] = v
                arrive[u] = m
                state[u] = OPEN
                hu = _h(heuristic, vx + _DX8[m] - gx, vy + _DY8[m] - gy, lm, lmg, u)
                f = ng + hu + kpen[a, m]
                seq += 1.0
                stamp[u] = seq
                if held < 0:
                    held, held_f, held_seq = u, f, seq
                elif f < held_f:  # a later push only wins on a strictly smaller F
                    hn = _push_in(heap, hn, held_f, held_seq, held)
                    held, held_f, held_seq = u, f, seq
                else:
                    hn = _push_in(heap, hn, f, seq, u)
    return np.empty(0, np.int64), INF, expansions


# -- Theta* (any-angle) ------------------------------------------------------------------------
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
    state = np.zeros(n, np.uint8)
    g = np.empty(n, np.float64)
    parent = np.empty(n, np.int64)
    offs = _DY8 * wp + _DX8
    gx = goal % wp
    gy = goal // wp
    heap = np.empty((1024, 3), np.float64)
    hn = 0
    g[start] = 0.0
    parent[start] = -1
    state[start] = OPEN
    heap, hn = _push(heap, hn, _heuristic(1, start % wp - gx, start // wp - gy), 0.0, start)
    expansions = 0
    while hn > 0:
        v, key, tie, hn = _pop(heap, hn)
        if state[v] == CLOSED or -tie != g[v]:
            continue
        state[v] = CLOSED
        expansions += 1
        if v == goal:
            return _trace(parent, v), g[v], expansions
        pv = parent[v]
        vx = v % wp
        vy = v // wp
        for m in range(8):
            u = v + offs[m]
            if free[u] == 0 or state[u] == CLOSED:
                continue
            if m & 1 and not _diag_ok(free, v, offs[(m + 7) & 7], offs[(m + 1) & 7],
                                      corner_cutting):
                continue
            ux = vx + _DX8[m]
            uy = vy + _DY8[m]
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
                heap, hn = _push(heap, hn, ng + _heuristic(1, ux - gx, uy - gy), -ng, u)
    return np.empty(0, np.int64), INF, expansions


# -- heading lattice (improved A*, exact mode; the OMPL planner) -----------------------------
@njit(cache=True)
def backward_distance(cell, bstate, bg, bheap, counters, free_any, wp, offs, mdx, mdy, lens,
                      sweep, sweep_n, tx, ty, limit):
    """Exact 2-D distance from ``cell`` to the nearest goal over ``free_any``.

    A resumable backward A* from the goals toward (tx, ty) (Silver's RRA*): it expands only
    until ``cell`` is closed, so the lattice search pays for the distances it asks for, and at
    most ``limit`` states (no limit if negative). ``counters[1]`` is the backward heap size,
    ``counters[3]`` its expansions. Returns the distance (inf when ``cell`` cannot reach a
    goal), the heap array and whether the distance is known (False: ``limit`` was reached).
    """
    if bstate[cell] == CLOSED:
        return bg[cell], bheap, True
    m_count = offs.shape[0]
    bn = counters[1]
    spent = 0
    while bn > 0:
        if spent == limit:
            counters[1] = bn
            return INF, bheap, False
        spent += 1
        v, key, tie, bn = _pop(bheap, bn)
        if bstate[v] == CLOSED or -tie != bg[v]:
            continue
        bstate[v] = CLOSED
        counters[3] += 1
        gv = bg[v]
        vx = v % wp
        vy = v // wp
        for m in range(m_count):
            # predecessor u reaches v by move m; edges are symmetric, so step back along m
            u = v - offs[m]
            if free_any[u] == 0 or bstate[u] == CLOSED:
                continue
            ok = True
            for q in range(sweep_n[m]):
                if free_any[u + sweep[m, q]] == 0:
                    ok = False
                    break
            if not ok:
                continue
            ng = gv + lens[m]
            if bstate[u] == UNSEEN or ng < bg[u]:
                bg[u] = ng
                bstate[u] = OPEN
                h = _octile(vx - mdx[m] - tx, vy - mdy[m] - ty)
                bheap, bn = _push(bheap, bn, ng + h, -ng, u)
        if v == cell:
            counters[1] = bn
            return gv, bheap, True
    counters[1] = bn
    return INF, bheap, True


@njit(cache=True)
def turn_lower_bound(lb, a, dx, dy, mdx, mdy):
    """Admissible turn cost to go: table lookup by the sector of displacement (dx, dy)."""
    return _turn_lb(lb, a, dx, dy, mdx, mdy)


@njit(cache=True, inline="always")
def _turn_lb(lb, a, dx, dy, mdx, mdy):
    if dx == 0 and dy == 0:
        return 0.0
    m_count = mdx.shape[0]
    if m_count == 8:  # the sector straight from signs and |dx| vs |dy| (same as the loop)
        ax = abs(dx)
        ay = abs(dy)
        if dy == 0:
            s = 0 if dx > 0 else 8
        elif dx == 0:
            s = 4 if dy > 0 else 12
        elif ax == ay:
            s = (2 if dx > 0 else 6) if dy > 0 else (14 if dx > 0 else 10)
        elif dy > 0:
            s = (1 if ax > ay else 3) if dx > 0 else (5 if ay > ax else 7)
        else:
            s = (9 if ax > ay else 11) if dx < 0 else (13 if ay > ax else 15)
        return lb[a, s]
    for j in range(m_count):
        c = mdx[j] * dy - mdy[j] * dx
        if c == 0 and mdx[j] * dx + mdy[j] * dy > 0:
            return lb[a, 2 * j]
        jn = (j + 1) % m_count
        if c > 0 and mdx[jn] * dy - mdy[jn] * dx < 0:
            return lb[a, 2 * j + 1]
    return 0.0


# Lattice states: s = cell * M + heading (M = 8 or 16, a power of two, so s >> shift and
# s & (M - 1) decode it). g is cell-major: the M costs of a cell share one or two cache lines.
# One byte per state packs the status (bits 0-1) and the parent code (bits 2-7): the previous
# heading p (the parent is state (cell - move[heading]) * M + p), FROM_START (the previous cell
# is a start without heading) or IS_START (the state is a start with a heading). A start
# without heading is no state of the array: it enters the open list as the id
# ``n_states + cell`` and is expanded with the turn row M (no turn cost).
FROM_START = 62
IS_START = 63


@njit(cache=True)
def lattice_run(max_expansions,
                layers, free_any, wp, goal_mask, goal_x, goal_y, use_turn_lb,
                offs, mdx, mdy, lens, sweep, sweep_n, turn, lb, per_heading, shift,
                st, g, vdone, heap, stack, f_last, bstate, bg, bheap, counters, best_dist, tx,
                ty):
    """Run (or resume) A* over the lattice states (see above); ``vdone[c]`` is set when the
    start without heading at cell c is expanded.

    Cost of move j after heading a: ``lens[j] + turn[a, j]`` (row M: no heading). Heuristic:
    exact 2-D distance to the goal (backward search) plus the turn lower bound ``lb`` (zero
    unless ``use_turn_lb``). Ties on f go to larger g. Successors with f equal to the one
    expanded skip the heap (_FAST_STACK). Without per-heading layers, a state is dropped (at
    its push and at its expansion) when a closed state of the same cell dominates it:
    ``g[b] + dom[b, a] <= g[a]`` (:func:`_dominance`), i.e. heading b reaches every
    continuation at no greater cost. Dropped states still count as expansions when closed.

    ``counters``: [heap size, backward heap size, expansions, backward expansions,
    goal state, best state, fast-stack size]; ``f_last[0]``: the f last popped (the stack
    and it persist between calls, so a run in chunks pops exactly what one run pops);
    ``best_dist[0]``: octile distance from the best state's cell to the goal (the approximate
    solution when none is found). A bounded run (``max_expansions >= 0``, counting backward
    expansions too) computes the goal distances of a state's neighbours before expanding it
    and stops, the state unexpanded, when the budget runs out. Returns ``(status, heap,
    bheap, stack)``.
    """
    m_count = offs.shape[0]
    hmask = m_count - 1
    n_states = st.shape[0]
    dom = _dominance(turn)
    hn = counters[0]
    sn = counters[6]
    f_min = f_last[0]
    done = 0
    while hn > 0 or sn > 0:
        if max_expansions >= 0 and done >= max_expansions:
            counters[0] = hn
            counters[6] = sn
            f_last[0] = f_min
            return RUNNING, heap, bheap, stack
        if sn > 0:
            sn -= 1
            s = stack[sn]
            if s < n_states and st[s] & 3 == CLOSED:
                continue
        else:
            s, f_min, tie, hn = _pop(heap, hn)
            if s < n_states and (st[s] & 3 == CLOSED or -tie != g[s]):
                continue
        virtual = s >= n_states  # a start without heading
        c = s - n_states if virtual else s >> shift
        if virtual and vdone[c]:
            continue
        if max_expansions >= 0:
            # a bounded run: the successors' distances to the goal are computed first, within
            # the budget (backward expansions count), so that run() returns on time
            known = True
            for j in range(m_count):
                u = c + offs[j]
                if free_any[u] != 0 and bstate[u] != CLOSED:
                    before = counters[3]
                    _, bheap, known = backward_distance(
                        u, bstate, bg, bheap, counters, free_any, wp, offs, mdx, mdy, lens,
                        sweep, sweep_n, tx, ty, max(max_expansions - done, 0))
                    done += counters[3] - before
                    if not known:
                        break
            if not known:  # out of budget: s goes back, unexpanded, as the next pop
                stack[sn] = s  # (there is room: it was just popped, or the stack was empty)
                counters[0] = hn
                counters[6] = sn + 1
                f_last[0] = f_min
                return RUNNING, heap, bheap, stack
        if virtual:
            vdone[c] = 1
            a = m_count
            gs = 0.0
            code = FROM_START
        else:
            st[s] = (st[s] & 0xFC) | CLOSED
            a = s & hmask
            gs = g[s]
            code = a
        done += 1
        counters[2] += 1
        cx = c % wp
        cy = c // wp
        dist_goal = _octile(cx - goal_x, cy - goal_y)
        if dist_goal < best_dist[0]:
            best_dist[0] = dist_goal
            counters[5] = s
        if goal_mask[c] != 0:
            counters[0] = hn
            counters[6] = sn
            f_last[0] = f_min
            counters[4] = s
            return FOUND, heap, bheap, stack
        if not per_heading and a < m_count:
            # dominance: a closed state at this cell whose cost plus the worst extra turning
            # it can need versus heading a is still <= g(s) does everything s does, as well
            base = c << shift
            dominated = False
            for b in range(m_count):
                if b != a and st[base + b] & 3 == CLOSED and g[base + b] + dom[b, a] <= gs:
                    dominated = True
                    break
            if dominated:
                continue
        for j in range(m_count):
            u = c + offs[j]
            layer = j if per_heading else 0
            if layers[layer, u] == 0:
                continue
            ok = True
            for q in range(sweep_n[j]):
                if layers[layer, c + sweep[j, q]] == 0:
                    ok = False
                    break
            if not ok:
                continue
            if per_heading:
                if a == m_count:
                    ok = layers[j, c] != 0
                else:
                    # rotate in place at c from heading a to j along the shorter arc
                    steps = (j - a) % m_count
                    step = 1
                    if 2 * steps > m_count:
                        steps = m_count - steps
                        step = -1
                    h_i = a
                    for _ in range(steps):
                        h_i = (h_i + step) % m_count
                        if layers[h_i, c] == 0:
                            ok = False
                            break
                if not ok:
                    continue
            base = u << shift
            t = base + j
            status = st[t] & 3
            if status == CLOSED:
                continue
            ng = gs + lens[j] + turn[a, j]
            if status == UNSEEN or ng < g[t]:
                if not per_heading:  # the dominance test of expansion, before the push
                    dominated = False
                    for b in range(m_count):
                        if b != j and st[base + b] & 3 == CLOSED and g[base + b] + dom[b, j] <= ng:
                            dominated = True
                            break
                    if dominated:
                        continue
                if bstate[u] == CLOSED:
                    d2 = bg[u]
                else:
                    d2, bheap, _ = backward_distance(u, bstate, bg, bheap, counters, free_any,
                                                     wp, offs, mdx, mdy, lens, sweep, sweep_n,
                                                     tx, ty, -1)
                # d2 == inf: no goal is reachable from u. Such states sort after every other
                # one (key inf), so they are only expanded once no path exists, to find
                # the closest approach for the approximate solution.
                h = d2
                if use_turn_lb and d2 != INF:
                    h += _turn_lb(lb, j, goal_x - cx - mdx[j], goal_y - cy - mdy[j], mdx, mdy)
                g[t] = ng
                st[t] = (code << 2) | OPEN
                f = ng + h
                if f - f_min <= F_EPS:
                    if sn == stack.shape[0]:
                        stack = _grow_stack(stack)
                    stack[sn] = t
                    sn += 1
                else:
                    heap, hn = _push(heap, hn, f, -ng, t)
    counters[0] = hn
    counters[6] = 0
    return FAILED, heap, bheap, stack


@njit(cache=True)
def _dominance(turn):
    """``(M + 1, M + 1)``: ``dom[b, a]`` = max over moves j of ``turn[b, j] - turn[a, j]``,
    the most that heading b can pay over heading a for any next move (turn costs have no
    triangle inequality - two 45-degree turns are cheaper than one 90 - so the direct
    ``turn[b, a]`` is not enough)."""
    rows = turn.shape[0]
    out = np.empty((rows, rows), np.float64)
    for b in range(rows):
        for a in range(rows):
            worst = -INF
            for j in range(turn.shape[1]):
                worst = max(worst, turn[b, j] - turn[a, j])
            out[b, a] = worst
    return out


@njit(cache=True)
def _grow_stack(stack):
    out = np.empty(2 * stack.shape[0], np.int64)
    out[: stack.shape[0]] = stack
    return out


@njit(cache=True)
def lattice_parent(st, s, offs, shift):
    """Parent id of lattice state ``s`` (see FROM_START), -1 for a start."""
    n_states = st.shape[0]
    if s >= n_states:
        return -1
    code = st[s] >> 2
    if code == IS_START:
        return -1
    c = s >> shift
    prev = c - offs[s & (offs.shape[0] - 1)]
    if code == FROM_START:
        return n_states + prev
    return (prev << shift) + code


@njit(cache=True)
def lattice_trace(st, s, offs, shift):
    """Ids from a start to state ``s``."""
    n = 0
    v = s
    while v >= 0:
        n += 1
        v = lattice_parent(st, v, offs, shift)
    out = np.empty(n, np.int64)
    v = s
    for i in range(n - 1, -1, -1):
        out[i] = v
        v = lattice_parent(st, v, offs, shift)
    return out


@njit(cache=True)
def lattice_closed(st):
    """Ids of the closed lattice states."""
    return np.nonzero(st & 3 == CLOSED)[0]


# -- RK4 force-field smoother (smoothing.py) ---------------------------------------------------
# The whole integration loop of ``smoothing._integrate_reference`` (the numpy reference, which
# the tests compare against to ~1e-9) with the grid repulsion of ``smoothing.GridChecker``
# inline, for detection radii below one cell. It mirrors the reference operation by operation
# (same tie-breaks, same evaluation order) so both follow the same trajectory.
# ``padded``: occupancy [y, x] with ONE ring of border cells (blocked when ``border``); map
# point p is padded point p + 1. Map size W x H = padded.shape[::-1] - 2.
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
