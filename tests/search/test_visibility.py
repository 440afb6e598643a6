"""improved-visibility: the angle-change penalty solved exactly on the visibility graph of cell
centres, checked against a plain Dijkstra whose visibility is the exact segment test of
smoothing/distance.py (not the kernel's line of sight)."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest

from improved_astar import GridMap, ParameterError
from improved_astar.search.plan import plan
from improved_astar.search.visibility import MAX_VISIBILITY_CELLS
from improved_astar.smoothing.distance import segment_pairs_free, segments_free
from tests.reference import random_free_pair, random_grid, segment_clear, turn_penalty

METHOD = "improved-visibility"


def reference_optimum(grid: GridMap, start, goal, k: float) -> float:
    """Plain Dijkstra over (previous centre, centre) states; two centres see each other when
    the segment between them keeps a positive distance from every obstacle square."""
    cells = [tuple(c) for c in np.argwhere(grid.free)[:, ::-1]]  # (x, y)
    pts = np.array(cells, float) + 0.5
    i, j = np.triu_indices(len(cells), 1)
    ok = segment_pairs_free(pts[i], pts[j], grid)
    sees = {c: [] for c in cells}
    for a, b in zip(i[ok], j[ok]):
        sees[cells[a]].append(cells[b])
        sees[cells[b]].append(cells[a])
    best = {(None, start): 0.0}
    pq = [(0.0, 0, None, start)]
    count = 1
    while pq:
        d, _, prev, v = heapq.heappop(pq)
        if d > best.get((prev, v), math.inf):
            continue
        if v == goal:
            return d
        into = None if prev is None else (v[0] - prev[0], v[1] - prev[1])
        for w in sees[v]:
            out = (w[0] - v[0], w[1] - v[1])
            nd = d + math.hypot(*out) + turn_penalty(into, out, k)
            if nd < best.get((v, w), math.inf) - 1e-12:
                best[(v, w)] = nd
                heapq.heappush(pq, (nd, count, v, w))
                count += 1
    return math.inf


def _j(cells: np.ndarray, k: float) -> float:
    seg = [tuple(map(float, b - a)) for a, b in zip(cells[:-1], cells[1:])]
    return sum(math.hypot(*v) for v in seg) + sum(
        turn_penalty(a, b, k) for a, b in zip(seg[:-1], seg[1:]))


def test_optimal_against_a_plain_dijkstra_on_the_visibility_graph():
    rng = np.random.default_rng(5)
    checked = 0
    while checked < 36:
        grid = random_grid(rng, (3, 8), density=0.3)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        s, g = pair
        k = (0.0, 0.5, 3.0)[checked % 3]
        r = plan(grid, s, g, method=METHOD, k=k)
        ref = reference_optimum(grid, s, g, k)
        assert r.cost == pytest.approx(ref, abs=1e-9)
        if r.found:
            assert r.cost == pytest.approx(_j(r.cells, k), abs=1e-9)
        checked += 1


@pytest.mark.parametrize("diagonal", ["no-corner-cutting", "corner-cutting"])
def test_paths_are_free_keep_endpoints_and_are_never_longer_than_theta_star_at_k0(diagonal):
    rng = np.random.default_rng(9)
    checked = 0
    while checked < 40:
        grid = random_grid(rng, (6, 16), density=0.25)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        s, g = pair
        theta = plan(grid, s, g, method="theta*", diagonal=diagonal)
        r = plan(grid, s, g, method=METHOD, k=0.0, diagonal=diagonal)
        assert r.found == theta.found
        if r.found:
            assert tuple(r.cells[0]) == s and tuple(r.cells[-1]) == g
            assert r.length <= theta.length + 1e-9
            assert r.cost == pytest.approx(r.length, abs=1e-9)
            pen = plan(grid, s, g, method=METHOD, k=2.0, diagonal=diagonal)
            assert _j(pen.cells, 2.0) <= _j(theta.cells, 2.0) + 1e-9  # optimal for J
            for path in (r.path, pen.path):
                if diagonal == "no-corner-cutting":
                    assert segments_free(path, grid).all()
                else:
                    assert all(segment_clear(grid.occupancy, p, q)
                               for p, q in zip(path[:-1], path[1:]))
                x = path[1:] - path[:-1]  # no waypoint where the path goes straight on
                cross = x[:-1, 0] * x[1:, 1] - x[:-1, 1] * x[1:, 0]
                dot = (x[:-1] * x[1:]).sum(axis=1)
                assert not np.any((np.abs(cross) < 1e-12) & (dot > 0))
        checked += 1


def test_a_map_too_large_is_refused_naming_the_limit_and_bad_k_too():
    side = int(math.isqrt(MAX_VISIBILITY_CELLS)) + 1
    grid = GridMap(np.zeros((side, side), bool))
    with pytest.raises(ParameterError, match=f"at most {MAX_VISIBILITY_CELLS} free cells"):
        plan(grid, (0, 0), (side - 1, side - 1), method=METHOD)
    with pytest.raises(ParameterError, match="k must be"):
        plan(GridMap(np.zeros((3, 3), bool)), (0, 0), (2, 2), method=METHOD, k=-1.0)
    r = plan(GridMap(np.array([[0, 1, 0]], bool)), (0, 0), (2, 0), method=METHOD)
    assert not r.found and r.cost == math.inf
