"""Landmarks (differential heuristic): a true, consistent lower bound, and A* with it returns
the same optimum as without - against plain Dijkstra and MovingAI's published lengths."""

from __future__ import annotations

import math

import numpy as np
import pytest

from improved_astar.errors import PlanningError
from improved_astar.maps.grid import GridMap
from improved_astar.maps.readers import load_map
from improved_astar.maps.scenarios import load_scenarios
from improved_astar.search.landmarks import Landmarks, landmarks_for
from improved_astar.search.plan import plan
from tests.reference import MOVES8, SQRT2, dijkstra_cells, random_free_pair, step_allowed


def all_distances(occ, source, corner_cutting=False) -> np.ndarray:
    """(H, W) path lengths from ``source`` by the plain Dijkstra of test_search, cell by cell."""
    h, w = occ.shape
    out = np.full((h, w), math.inf)
    for y in range(h):
        for x in range(w):
            if not occ[y, x]:
                out[y, x] = dijkstra_cells(occ, source, (x, y), corner_cutting)
    return out


@pytest.mark.parametrize("diagonal", ["no-corner-cutting", "corner-cutting"])
def test_bound_is_a_consistent_lower_bound(diagonal):
    rng = np.random.default_rng(7)
    cut = diagonal == "corner-cutting"
    checked = 0
    for _ in range(12):
        occ = rng.random((9, 11)) < 0.3
        grid = GridMap(occ)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        goal = pair[1]
        marks = Landmarks.build(grid, 3, diagonal=diagonal)
        assert marks.corner_cutting == cut and 1 <= len(marks.cells) <= 3
        true = all_distances(occ, goal, cut)
        for y, x in np.argwhere(~occ):
            b = marks.bound((int(x), int(y)), goal)
            assert b <= true[y, x] + 1e-12  # admissible (inf only when unreachable)
            if math.isinf(b):
                assert math.isinf(true[y, x])
            for dx, dy in MOVES8:  # consistent: h(u) <= c(u, v) + h(v)
                if step_allowed(occ, int(x), int(y), dx, dy, cut):
                    b2 = marks.bound((int(x) + dx, int(y) + dy), goal)
                    if math.isfinite(b2):
                        assert b <= (SQRT2 if dx and dy else 1.0) + b2 + 1e-9
            checked += 1
    assert checked > 300


def test_landmarks_bound_exactly_along_their_own_rays():
    # on an open grid a landmark in a corner makes the bound exact toward that corner
    grid = GridMap(np.zeros((30, 40), bool))
    marks = Landmarks.build(grid, 2)
    corner = tuple(int(v) for v in marks.cells[0])
    far = (39 - corner[0], 29 - corner[1])
    assert corner in [(0, 0), (39, 0), (0, 29), (39, 29)]
    assert marks.bound(far, corner) == pytest.approx(29 * SQRT2 + 10, rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("diagonal", ["no-corner-cutting", "corner-cutting"])
def test_astar_with_landmarks_equals_dijkstra_on_random_maps(diagonal):
    rng = np.random.default_rng(11)
    cut = diagonal == "corner-cutting"
    unreachable = 0
    for _ in range(150):
        h, w = (int(v) for v in rng.integers(3, 24, 2))
        grid = GridMap(rng.random((h, w)) < rng.choice([0.1, 0.3, 0.45]))
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        start, goal = pair
        ref = dijkstra_cells(grid.occupancy, start, goal, cut)
        r = plan(grid, start, goal, method="astar", heuristic="landmarks", diagonal=diagonal)
        if math.isinf(ref):
            unreachable += 1
            assert not r.found
            continue
        assert r.found and r.cost == pytest.approx(ref, abs=1e-9)
        assert r.length == pytest.approx(ref, abs=1e-9)
        assert tuple(r.cells[0]) == start and tuple(r.cells[-1]) == goal
    assert unreachable > 5


def test_landmarks_match_movingai_and_cut_expansions(movingai):
    grid = load_map(movingai / "random512-10-0.map")
    problems = load_scenarios(movingai / "random512-10-0.map.scen")
    chosen = problems[:: max(1, len(problems) // 60)]
    total_lm = total_plain = 0
    for s in chosen:
        with_lm = plan(grid, s.start, s.goal, method="astar", heuristic="landmarks")
        plain = plan(grid, s.start, s.goal, method="astar")
        assert abs(with_lm.length - s.optimal_length) < 0.005, s
        total_lm += with_lm.expansions
        total_plain += plain.expansions
    assert total_lm < 0.6 * total_plain  # 0.48 when written


def test_landmarks_are_built_once_per_map_and_rule():
    grid = GridMap(np.zeros((12, 12), bool))
    a = landmarks_for(grid)
    assert landmarks_for(grid) is a
    assert landmarks_for(grid, diagonal="corner-cutting") is not a
    assert landmarks_for(GridMap(np.zeros((12, 12), bool))) is not a
    assert a.distances.shape == (4, (12 + 4) * (12 + 4)) and not a.distances.flags.writeable


def test_landmark_bad_input():
    grid = GridMap(np.zeros((5, 5), bool))
    for count in (0, -1, 2.5, True, "4"):
        with pytest.raises(PlanningError, match="landmark count"):
            Landmarks.build(grid, count)
    with pytest.raises(PlanningError, match="no free cell"):
        Landmarks.build(GridMap(np.ones((4, 4), bool)))
    for kwargs in (dict(method="improved"), dict(method="theta*")):
        with pytest.raises(PlanningError, match="method='astar', 'textbook' and paper mode only"):
            plan(grid, (0, 0), (4, 4), heuristic="landmarks", **kwargs)
