"""Basic A*: jump point search and the fast stack against plain A* and Dijkstra; scratch reuse."""

from __future__ import annotations

import math

import numpy as np
import pytest

from improved_astar._kernels.astar import astar_cells
from improved_astar._kernels.grid import CLOSED
from improved_astar.search import astar
from improved_astar.search.scratch import release_scratch
from tests.reference import flat_index, padded, plain_dijkstra


def jps(free, wp, start, goal, heuristic):
    """Basic A* without corner cutting: the jump point search."""
    return astar.basic_astar(free, wp, start, goal, corner_cutting=False, heuristic=heuristic)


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


@pytest.mark.slow
@pytest.mark.parametrize("heuristic", [0, 1])  # octile, euclidean
def test_jump_point_search_equals_plain_astar(heuristic):
    unreachable = 0
    for occ, (sx, sy), (gx, gy) in random_problems(600, seed=heuristic):
        flat, wp = padded(occ)
        s, t = flat_index(sx, sy, wp), flat_index(gx, gy, wp)
        p_a, c_a, _ = astar_cells(flat, wp, s, t, False, heuristic)
        p_j, c_j, _ = jps(flat, wp, s, t, heuristic)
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
        idx, cost, _ = astar_cells(flat, wp, s, t, corner_cutting, 0)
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
    idx, cost, exp = jps(flat, wp, flat_index(0, 0, wp), flat_index(59, 10, wp), 0)
    assert cost == pytest.approx(49 + 10 * math.sqrt(2))
    assert len(idx) == 60 and exp <= 5
    # a wall with one gap forces the path through it
    occ[:, 30] = True
    occ[35, 30] = False
    flat, wp = padded(occ)
    idx, cost, _ = jps(flat, wp, flat_index(0, 0, wp), flat_index(59, 0, wp), 0)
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


@pytest.mark.slow
def test_jump_point_search_equals_plain_astar_on_thousands_of_maps():
    found = unreachable = 0
    for i, (occ, (sx, sy), (gx, gy)) in enumerate(structured_problems(3000, seed=7)):
        flat, wp = padded(occ)
        s, t = flat_index(sx, sy, wp), flat_index(gx, gy, wp)
        heuristic = i % 2  # octile, Euclidean
        _, c_a, _ = astar_cells(flat, wp, s, t, False, heuristic)
        p_j, c_j, _ = jps(flat, wp, s, t, heuristic)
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
    release_scratch()
    first = [jps(flat, wp, s, t, 0) for flat, wp, s, t in problems]
    for (flat, wp, s, t), (_, cost, _) in zip(problems, first):
        assert cost == pytest.approx(astar_cells(flat, wp, s, t, False, 0)[1], abs=1e-9)

    def same_as_first():
        for (flat, wp, s, t), (path, cost, exp) in zip(problems, first):
            p2, c2, e2 = jps(flat, wp, s, t, 0)
            assert c2 == cost and e2 == exp and np.array_equal(p2, path)

    same_as_first()  # scratch of the big grid reused for the small one, then for itself
    n = problems[1][0].shape[0] + 100
    rng = np.random.default_rng(5)
    astar.JPS_SCRATCH.kept[:] = [(np.full(n, CLOSED, np.uint8), rng.random(n) - 5.0,
                          rng.integers(-9, 9, n).astype(np.int32), np.full(n, 7, np.uint8),
                          np.empty(1, np.int32), np.empty((1, 2), np.float64))]
    same_as_first()
    stack, heap = astar.JPS_SCRATCH.kept[0][4:]
    assert stack.shape[0] > 1 and heap.shape[0] > 100  # both grew and were kept
    release_scratch()
    assert not astar.JPS_SCRATCH.kept
    same_as_first()


@pytest.mark.parametrize("diagonal", ["no-corner-cutting", "corner-cutting"])
def test_textbook_astar_is_optimal_against_dijkstra(diagonal):
    from improved_astar import GridMap, plan
    from tests.reference import assert_valid_grid_path

    cut = diagonal == "corner-cutting"
    solved = 0
    for occ, start, goal in random_problems(120, seed=40 + cut, max_side=18):
        grid = GridMap(occ)
        ref = plain_dijkstra(occ, start, goal, cut)
        for heuristic in ("euclidean", "octile", "landmarks"):
            r = plan(grid, start, goal, method="textbook", diagonal=diagonal, heuristic=heuristic)
            assert r.found == (ref != math.inf)
            if r.found:
                solved += 1
                assert r.length == pytest.approx(ref, abs=1e-9)
                assert r.cost == pytest.approx(ref, abs=1e-9)
                assert_valid_grid_path(grid, r.cells, start, goal, cut)
    assert solved > 100


def test_textbook_astar_expands_cells_and_breaks_ties_its_own_way():
    """Same length as the jump point search; every expansion a cell; on an open grid the
    Euclidean heuristic's ties lead it along the x axis first (two turns), where the jump
    point search's canonical path runs diagonally first (one turn)."""
    from improved_astar import GridMap, plan
    from improved_astar.metrics import inflection_points

    grid = GridMap(np.zeros((6, 10), bool))
    jps_r = plan(grid, (0, 0), (9, 3), method="astar", heuristic="euclidean")
    tb = plan(grid, (0, 0), (9, 3), method="textbook", heuristic="euclidean")
    assert tb.length == pytest.approx(jps_r.length) == pytest.approx(6 + 3 * math.sqrt(2))
    assert tb.cells[:5].tolist() == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 1]]
    assert (inflection_points(tb.path), inflection_points(jps_r.path)) == (2, 1)
    assert tb.expansions > len(tb.cells) > jps_r.expansions
