"""Kernel-level checks of the speed-ups in ``_kernels.py``: each fast path against a plain one.

* jump point search (basic A*, no corner cutting) against plain A* over every cell;
* the heap (bottom-up deletion) against sorting;
* the fast stack of the heading lattice, kept between resumed runs (chunked runs = one run);
* the dominance table and the 8-heading sector shortcut of the turn lower bound.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from numba import njit

from improved_astar import _kernels as K
from improved_astar.maps import GridMap
from improved_astar.search import LatticeSearch, _turn_costs, lattice_moves

from .test_search import lattice_dijkstra_multi


def padded(occ):
    free = np.pad((~occ).astype(np.uint8), K.PAD, constant_values=0)
    return free.ravel(), free.shape[1]


def flat_index(x, y, wp):
    return (y + K.PAD) * wp + x + K.PAD


def _with_endpoints(rng, occ):
    """``(occ, start, goal)`` with two random free cells (possibly equal), or None."""
    free = np.argwhere(~occ)
    if len(free) == 0:
        return None
    (sy, sx), (gy, gx) = free[rng.integers(len(free))], free[rng.integers(len(free))]
    return occ, (int(sx), int(sy)), (int(gx), int(gy))


def random_problems(n, seed, max_side=28):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        h, w = rng.integers(1, max_side, 2)
        occ = rng.random((h, w)) < rng.choice([0.0, 0.1, 0.25, 0.4, 0.55])
        problem = _with_endpoints(rng, occ)
        if problem is not None:
            out.append(problem)
    return out


def plain_dijkstra(occ, start, goal, corner_cutting):
    """Textbook Dijkstra over the 8-connected grid (independent of the kernels)."""
    h, w = occ.shape
    dist = {start: 0.0}
    pq = [(0.0, start)]
    done = set()
    while pq:
        d, (x, y) = heapq.heappop(pq)
        if (x, y) in done:
            continue
        done.add((x, y))
        if (x, y) == goal:
            return d
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                nx, ny = x + dx, y + dy
                if (dx, dy) == (0, 0) or not (0 <= nx < w and 0 <= ny < h) or occ[ny, nx]:
                    continue
                if dx and dy and not corner_cutting and (occ[y, nx] or occ[ny, x]):
                    continue
                nd = d + math.hypot(dx, dy)
                if nd < dist.get((nx, ny), math.inf):
                    dist[(nx, ny)] = nd
                    heapq.heappush(pq, (nd, (nx, ny)))
    return math.inf


def check_path(flat, wp, idx, start, goal, corner_cutting):
    assert idx[0] == start and idx[-1] == goal
    length = 0.0
    for u, v in zip(idx[:-1], idx[1:]):
        dx, dy = v % wp - u % wp, v // wp - u // wp
        assert max(abs(dx), abs(dy)) == 1 and flat[v]
        if dx and dy and not corner_cutting:
            assert flat[u + dx] and flat[u + dy * wp]
        length += math.hypot(dx, dy)
    return length


@pytest.mark.parametrize("heuristic", [0, 1])  # octile, euclidean
def test_jump_point_search_equals_plain_astar(heuristic):
    unreachable = 0
    for occ, (sx, sy), (gx, gy) in random_problems(600, seed=heuristic):
        flat, wp = padded(occ)
        s, t = flat_index(sx, sy, wp), flat_index(gx, gy, wp)
        p_a, c_a, _ = K.astar_cells(flat, wp, s, t, False, heuristic)
        p_j, c_j, _ = K.astar_jps(flat, wp, s, t, heuristic)
        assert (len(p_a) == 0) == (len(p_j) == 0)
        if len(p_a) == 0:
            unreachable += 1
            assert c_j == math.inf
            continue
        assert c_j == pytest.approx(c_a, abs=1e-9)
        assert check_path(flat, wp, p_j, s, t, False) == pytest.approx(c_j, abs=1e-9)
    assert 0 < unreachable < 300  # both kinds of problem were exercised


@pytest.mark.parametrize("corner_cutting", [False, True])
def test_plain_astar_with_fast_stack_equals_dijkstra(corner_cutting):
    for occ, start, goal in random_problems(150, seed=10 + corner_cutting, max_side=16):
        flat, wp = padded(occ)
        s, t = flat_index(*start, wp), flat_index(*goal, wp)
        idx, cost, _ = K.astar_cells(flat, wp, s, t, corner_cutting, 0)
        ref = plain_dijkstra(occ, start, goal, corner_cutting)
        if ref == math.inf:
            assert len(idx) == 0
        else:
            assert cost == pytest.approx(ref, abs=1e-9)
            assert check_path(flat, wp, idx, s, t, corner_cutting) == pytest.approx(ref,
                                                                                     abs=1e-9)


def test_jps_on_open_and_walled_grids():
    # an empty grid: one diagonal run then one straight run
    occ = np.zeros((40, 60), bool)
    flat, wp = padded(occ)
    idx, cost, exp = K.astar_jps(flat, wp, flat_index(0, 0, wp), flat_index(59, 10, wp), 0)
    assert cost == pytest.approx(49 + 10 * math.sqrt(2))
    assert len(idx) == 60 and exp <= 5
    # a wall with one gap forces the path through it
    occ[:, 30] = True
    occ[35, 30] = False
    flat, wp = padded(occ)
    idx, cost, _ = K.astar_jps(flat, wp, flat_index(0, 0, wp), flat_index(59, 0, wp), 0)
    assert cost == pytest.approx(plain_dijkstra(occ, (0, 0), (59, 0), False))
    assert flat_index(30, 35, wp) in idx


def structured_problems(n, seed):
    """Random maps of several kinds (noise, rooms with doors, long walls, corridors), up to
    96 cells a side, with free start and goal cells: JPS's corner cases are at walls."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        h, w = (int(v) for v in rng.integers(1, 97, 2))
        kind = rng.integers(4)
        occ = rng.random((h, w)) < rng.choice([0.0, 0.05, 0.2, 0.35])
        if kind == 1:  # grid of rooms, one door per wall segment
            step = int(rng.integers(3, 12))
            occ[::step, :] = True
            occ[:, ::step] = True
            for y in range(0, h, step):
                for x0 in range(0, w, step):
                    occ[y, min(w - 1, x0 + int(rng.integers(1, step)))] = False
            for x in range(0, w, step):
                for y0 in range(0, h, step):
                    occ[min(h - 1, y0 + int(rng.integers(1, step))), x] = False
        elif kind == 2:  # long walls with gaps
            for _ in range(int(rng.integers(1, 6))):
                if rng.random() < 0.5:
                    occ[int(rng.integers(h)), :] = True
                else:
                    occ[:, int(rng.integers(w))] = True
            occ &= rng.random((h, w)) > 0.05
        elif kind == 3:  # one-cell corridors: every other row blocked but for a few cells
            occ[1::2, :] = rng.random((len(range(1, h, 2)), w)) > 0.15
        problem = _with_endpoints(rng, occ)
        if problem is not None:
            out.append(problem)
    return out


def test_jump_point_search_equals_plain_astar_on_thousands_of_maps():
    found = unreachable = 0
    for i, (occ, (sx, sy), (gx, gy)) in enumerate(structured_problems(3000, seed=7)):
        flat, wp = padded(occ)
        s, t = flat_index(sx, sy, wp), flat_index(gx, gy, wp)
        heuristic = i % 2  # octile, Euclidean
        _, c_a, _ = K.astar_cells(flat, wp, s, t, False, heuristic)
        p_j, c_j, _ = K.astar_jps(flat, wp, s, t, heuristic)
        if c_a == math.inf:
            unreachable += 1
            assert c_j == math.inf and len(p_j) == 0
            continue
        found += 1
        assert c_j == pytest.approx(c_a, abs=1e-9)
        assert check_path(flat, wp, p_j, s, t, False) == pytest.approx(c_a, abs=1e-9)
    assert found > 1500 and unreachable > 300


def test_jps_scratch_reuse_across_grid_sizes():
    """astar_jps keeps its scratch arrays between calls: a search after one on a larger or a
    smaller grid, with scratch full of garbage, with a stack and heap that must grow from one
    entry, and after releasing the scratch, returns exactly what it returned the first time."""
    big = np.random.default_rng(3).random((300, 300)) < 0.2
    big[0, 0] = big[-1, -1] = False
    small = np.random.default_rng(4).random((30, 40)) < 0.3
    small[0, 0] = small[-1, -1] = False
    problems = []
    for occ in (small, big):
        flat, wp = padded(occ)
        h, w = occ.shape
        problems.append((flat, wp, flat_index(0, 0, wp), flat_index(w - 1, h - 1, wp)))
    K.release_jps_scratch()
    first = [K.astar_jps(flat, wp, s, t, 0) for flat, wp, s, t in problems]
    for (flat, wp, s, t), (_, cost, _) in zip(problems, first):
        assert cost == pytest.approx(K.astar_cells(flat, wp, s, t, False, 0)[1], abs=1e-9)

    def same_as_first():
        for (flat, wp, s, t), (path, cost, exp) in zip(problems, first):
            p2, c2, e2 = K.astar_jps(flat, wp, s, t, 0)
            assert c2 == cost and e2 == exp and np.array_equal(p2, path)

    same_as_first()  # scratch of the big grid reused for the small one, then for itself
    n = problems[1][0].shape[0] + 100
    rng = np.random.default_rng(5)
    K._JPS_SCRATCH[:] = [(np.full(n, K.CLOSED, np.uint8), rng.random(n) - 5.0,
                          rng.integers(-9, 9, n).astype(np.int32), np.full(n, 7, np.uint8),
                          np.empty(1, np.int32), np.empty((1, 2), np.float64))]
    same_as_first()
    stack, heap = K._JPS_SCRATCH[0][4:]
    assert stack.shape[0] > 1 and heap.shape[0] > 100  # both grew and were kept
    K.release_jps_scratch()
    assert not K._JPS_SCRATCH
    same_as_first()


@njit
def _heap_sort(keys, ties):
    h = np.empty((4, 3), np.float64)  # tiny: the growth path runs too
    n = 0
    for i in range(keys.shape[0]):
        h, n = K._push(h, n, keys[i], ties[i], i)
    out = np.empty(keys.shape[0], np.int64)
    for i in range(keys.shape[0]):
        v, _, _, n = K._pop(h, n)
        out[i] = v
    return out


def test_heap_pops_in_key_then_tie_order():
    rng = np.random.default_rng(4)
    for size in (1, 2, 3, 17, 2000):
        keys = rng.integers(0, 30, size).astype(float)  # many equal keys: the tie decides
        ties = rng.permutation(size).astype(float)
        order = _heap_sort(keys, ties)
        assert list(order) == sorted(range(size), key=lambda i: (keys[i], ties[i]))


@njit
def _compact_then_pop(keys, nodes, state):
    """Paper-mode bookkeeping: each push stamps its node with its seq; compact, pop all."""
    h = np.empty((keys.shape[0] + 16, 3), np.float64)
    stamp = np.full(state.shape[0], -1.0)
    n = 0
    for i in range(keys.shape[0]):
        stamp[nodes[i]] = float(i)
        n = K._push_in(h, n, keys[i], float(i), nodes[i])
    n = K._compact(h, n, state, stamp)
    out = np.empty(n, np.int64)
    for i in range(n):
        _, _, tie, n = K._pop(h, n)
        out[i] = np.int64(tie)
    return out


def test_paper_heap_compaction_keeps_the_live_entries_in_pop_order():
    rng = np.random.default_rng(8)
    for size in (1, 5, 300, 3000):
        keys = rng.integers(0, 25, size).astype(float)
        nodes = rng.integers(0, max(size // 3, 1), size)
        state = np.where(rng.random(size) < 0.2, K.CLOSED, K.OPEN).astype(np.uint8)
        last = {int(v): i for i, v in enumerate(nodes)}  # a node's live entry: its last push
        live = [i for v, i in last.items() if state[v] != K.CLOSED]
        assert list(_compact_then_pop(keys, nodes, state)) == sorted(live, key=lambda i: (
            keys[i], i))


@pytest.mark.parametrize("k", [0.0, 2.0, 10.0])
def test_lattice_in_chunks_equals_one_run(k):
    """Chunked runs stop mid-way with states on the fast stack (kept between runs) and in the
    middle of the backward distances; the chunked search pops exactly what one run pops."""
    rng = np.random.default_rng(int(k))
    for _ in range(20):
        occ = rng.random((24, 24)) < 0.25
        occ[0, 0] = occ[23, 23] = False
        grid = GridMap(occ)
        whole = LatticeSearch(grid.free[None], [(23, 23)], k=k)
        whole.add_start(0, 0)
        status = whole.run()
        chunked = LatticeSearch(grid.free[None], [(23, 23)], k=k)
        chunked.add_start(0, 0)
        calls = 0
        while chunked.run(max_expansions=7) == "running":
            calls += 1
        assert chunked.run() == status
        a, b = whole.result(), chunked.result()
        assert a.found == b.found
        assert a.expansions == b.expansions
        if a.found:
            assert calls > 3
            assert b.cost == a.cost and np.array_equal(a.cells, b.cells)


def test_bounded_run_counts_backward_expansions():
    """The distances to the goal of a far start take a long backward search: a bounded run
    spends at most its budget (+1) on it, forward and backward expansions together."""
    occ = np.random.default_rng(3).random((400, 400)) < 0.2
    occ[0, 0] = occ[-1, -1] = False
    search = LatticeSearch(GridMap(occ).free[None], [(399, 399)], k=2.0)
    search.add_start(0, 0)
    total = 0
    for _ in range(5):
        assert search.run(max_expansions=50) == "running"
        spent = search.expansions + search.backward_expansions - total
        assert 0 < spent <= 51
        total += spent
    assert search.backward_expansions > 200  # the budget went to the backward search
    assert search.run() == "found"


def test_dominance_table():
    for headings in (8, 16):
        turn = _turn_costs(lattice_moves(headings), 2.0)
        dom = K._dominance(turn)
        m = headings
        assert np.allclose(np.diag(dom), 0.0)
        # at least the direct turn b -> a, and more where two small turns beat one big one
        assert np.all(dom[:m, :m] >= turn[:m, :m] - 1e-12)
        assert dom[1, 0] > turn[1, 0] + 1.0
        # the no-heading row turns for free, so it dominates every heading at no cost
        assert np.all(dom[m, :m] <= 0.0)


def test_turn_lower_bound_sector_shortcut_equals_generic_rule():
    moves = lattice_moves(8)
    mdx, mdy = np.ascontiguousarray(moves[:, 0]), np.ascontiguousarray(moves[:, 1])
    lb = np.arange(9 * 16, dtype=float).reshape(9, 16)

    def generic(a, dx, dy):
        if dx == 0 and dy == 0:
            return 0.0
        for j in range(8):
            c = mdx[j] * dy - mdy[j] * dx
            if c == 0 and mdx[j] * dx + mdy[j] * dy > 0:
                return lb[a, 2 * j]
            jn = (j + 1) % 8
            if c > 0 and mdx[jn] * dy - mdy[jn] * dx < 0:
                return lb[a, 2 * j + 1]
        raise AssertionError

    for a in range(9):
        for dx in range(-6, 7):
            for dy in range(-6, 7):
                assert K.turn_lower_bound(lb, a, dx, dy, mdx, mdy) == generic(a, dx, dy)


@pytest.mark.parametrize("headings", [8, 16])
def test_dominance_pruning_keeps_lattice_optimal_with_many_starts_and_goals(headings):
    """Starts with and without an incoming heading and several goals (no turn lower bound):
    the pruned lattice search still finds the Dijkstra optimum."""
    rng = np.random.default_rng(headings)
    moves = lattice_moves(headings)
    checked = 0
    for trial in range(60):
        size = int(rng.integers(5, 13))
        occ = rng.random((size, size)) < 0.25
        free = np.argwhere(~occ)
        if len(free) < 4:
            continue
        picks = free[rng.choice(len(free), 4, replace=False)]
        starts = [(int(picks[0, 1]), int(picks[0, 0]), -1),
                  (int(picks[1, 1]), int(picks[1, 0]), int(rng.integers(headings)))]
        goals = [(int(p[1]), int(p[0])) for p in picks[2:]]
        k = float(rng.choice([0.0, 0.1, 1.0, 2.0, 5.0, 10.0]))
        cut = bool(trial % 2)
        search = LatticeSearch(~occ[None], goals, headings=headings, k=k,
                               diagonal="corner-cutting" if cut else "no-corner-cutting")
        for x, y, a in starts:
            search.add_start(x, y, a)
        search.run()
        res = search.result()
        ref = lattice_dijkstra_multi(~occ[None], moves, starts, goals, k, cut)
        if ref == math.inf:
            assert not res.found
        else:
            assert res.found and res.cost == pytest.approx(ref, abs=1e-9)
            checked += 1
    assert checked > 30
