"""Improved Theta*: any-angle paths with the angle-change penalty, checked exactly against the
obstacle squares, its J recomputed independently, and Theta* itself at k = 0."""

from __future__ import annotations

import math

import numpy as np
import pytest

from improved_astar import GridMap, ParameterError
from improved_astar.metrics import inflection_points
from improved_astar.search.options import MAX_K
from improved_astar.search.plan import plan
from improved_astar.smoothing.distance import segments_free
from tests.reference import random_free_pair, random_grid, segment_clear, turn_penalty

METHOD = "improved-theta*"


def _problems(seed: int, count: int, size_range=(5, 18), density=None):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        grid = random_grid(rng, size_range, density=density)
        pair = random_free_pair(rng, grid)
        if pair is not None:
            out.append((grid, *pair))
    return out


def _reference_cost(cells: np.ndarray, k: float) -> float:
    """J of a waypoint polyline, written from the documented objective: Euclidean length
    plus k * (eq. 5 - eq. 5 at cos = 1) at every interior waypoint (tests/reference.py)."""
    pts = [tuple(map(float, c)) for c in cells]
    seg = [(b[0] - a[0], b[1] - a[1]) for a, b in zip(pts[:-1], pts[1:])]
    length = sum(math.hypot(*v) for v in seg)
    return length + sum(turn_penalty(a, b, k) for a, b in zip(seg[:-1], seg[1:]))


@pytest.mark.parametrize("diagonal", ["no-corner-cutting", "corner-cutting"])
def test_paths_are_collision_free_keep_their_endpoints_and_cost_their_j(diagonal):
    checked = 0
    for grid, s, g in _problems(14, 90, density=0.25):
        theta = plan(grid, s, g, method="theta*", diagonal=diagonal)
        for k in (0.5, 2.0, 10.0):
            r = plan(grid, s, g, method=METHOD, k=k, diagonal=diagonal)
            assert r.found == theta.found
            if not r.found:
                assert r.length == math.inf and len(r.cells) == 0
                continue
            assert tuple(r.cells[0]) == s and tuple(r.cells[-1]) == g
            assert np.allclose(r.path, r.cells + 0.5)
            if diagonal == "no-corner-cutting":
                # exact: no segment touches an obstacle square, so none crosses a blocked
                # cell or passes a corner beside a blocked cell
                assert segments_free(r.path, grid).all()
            else:  # a corner between two blocked cells may be passed, a cell never entered
                for p, q in zip(r.path[:-1], r.path[1:]):
                    assert segment_clear(grid.occupancy, p, q)
            assert r.cost == pytest.approx(_reference_cost(r.cells, k), abs=1e-9)
            assert r.length >= math.dist(s, g) - 1e-9
            assert r.cost >= r.length - 1e-12
            checked += 1
    assert checked > 150


def test_a_corner_beside_one_blocked_cell_is_not_passed_without_corner_cutting():
    # (0, 0) to (2, 2) straight would pass the corner (1, 1)-(2, 2) exactly, between the
    # blocked cell (1, 2) and the free (2, 1): the path must go around
    occ = np.zeros((3, 3), bool)
    occ[2, 1] = True  # row y = 2, column x = 1
    grid = GridMap(occ)
    for k in (0.0, 1.0):
        r = plan(grid, (0, 0), (2, 2), method=METHOD, k=k)
        assert segments_free(r.path, grid).all()
        assert len(r.cells) > 2
        cut = plan(grid, (0, 0), (2, 2), method=METHOD, k=k, diagonal="corner-cutting")
        assert cut.cells.tolist() == [[0, 0], [2, 2]]


def test_k_zero_is_theta_star():
    for diagonal in ("no-corner-cutting", "corner-cutting"):
        for grid, s, g in _problems(3, 120, size_range=(4, 22)):
            a = plan(grid, s, g, method="theta*", diagonal=diagonal)
            b = plan(grid, s, g, method=METHOD, k=0.0, diagonal=diagonal)
            assert b.cells.tolist() == a.cells.tolist()
            assert b.length == a.length
            assert b.cost == a.cost
            assert b.expansions == a.expansions


def test_the_penalty_removes_direction_changes_for_little_length():
    # 20 x 20 maps, 20 % obstacles, corner to corner: the effect the method is for, on fixed
    # maps (the 500-map numbers are `improved-astar pareto`'s)
    rng = np.random.default_rng(20)
    turns, lengths = {0: [], 1: []}, {0: [], 1: []}
    while len(turns[0]) < 40:
        occ = rng.random((20, 20)) < 0.2
        occ[0, 0] = occ[19, 19] = False
        grid = GridMap(occ)
        theta = plan(grid, (0, 0), (19, 19), method="theta*")
        if not theta.found:
            continue
        pen = plan(grid, (0, 0), (19, 19), method=METHOD, k=1.0)
        for i, r in ((0, theta), (1, pen)):
            turns[i].append(inflection_points(r.path))
            lengths[i].append(r.length)
    assert np.mean(turns[1]) < 0.92 * np.mean(turns[0])
    assert np.mean(lengths[1]) < 1.01 * np.mean(lengths[0])


def test_start_equal_to_goal_and_unreachable_goal():
    grid = GridMap(np.array([[0, 1, 0]], bool))
    r = plan(grid, (0, 0), (0, 0), method=METHOD)
    assert r.found and r.cells.tolist() == [[0, 0]] and r.length == 0.0 and r.cost == 0.0
    r = plan(grid, (0, 0), (2, 0), method=METHOD)
    assert not r.found and r.cost == math.inf


@pytest.mark.parametrize("k", [-0.1, math.nan, math.inf, MAX_K * 2, "two", True, None])
def test_a_bad_k_is_a_parameter_error_naming_k(k):
    grid = GridMap(np.zeros((3, 3), bool))
    with pytest.raises(ParameterError, match="k must be"):
        plan(grid, (0, 0), (2, 2), method=METHOD, k=k)


def test_landmarks_are_refused():
    grid = GridMap(np.zeros((3, 3), bool))
    with pytest.raises(ParameterError, match="landmarks"):
        plan(grid, (0, 0), (2, 2), method=METHOD, heuristic="landmarks")
