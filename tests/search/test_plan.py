"""plan() against independent references: MovingAI's published optima, plain Dijkstra over
cells and over the heading lattice; its errors."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from improved_astar.errors import PlanningError
from improved_astar.maps.grid import GridMap
from improved_astar.maps.readers import load_map
from improved_astar.maps.scenarios import load_scenarios as scenarios_of
from improved_astar.search.moves import lattice_moves
from improved_astar.search.options import MAX_K
from improved_astar.search.plan import plan
from tests.reference import (
    K_SWEEP,
    assert_valid_grid_path,
    dijkstra_cells,
    lattice_dijkstra,
    lattice_problems,
    random_free_pair,
    random_grid,
    turn_penalty,
)

# -- MovingAI optimal lengths ------------------------------------------------------------------
SMALL_MAPS = {"arena.map": "arena.map.scen", "den312d.map": "den312d-random-1.scen",
              "maze-32-32-2.map": "maze-32-32-2-random-1.scen",
              "random-32-32-20.map": "random-32-32-20-random-1.scen",
              "room-32-32-4.map": "room-32-32-4-random-1.scen"}


BIG_MAPS = {"random512-10-0.map": "random512-10-0.map.scen",
            "maze512-32-9.map": "maze512-32-9.map.scen"}


@pytest.mark.parametrize("map_name", sorted(SMALL_MAPS))
def test_basic_astar_matches_movingai_on_every_small_map_scenario(movingai, map_name):
    grid = load_map(movingai / map_name)
    problems = scenarios_of(movingai / SMALL_MAPS[map_name])
    errors = [abs(plan(grid, s.start, s.goal, method="astar").length - s.optimal_length)
              for s in problems]
    assert len(errors) == len(problems) > 100
    assert max(errors) < 0.005


@pytest.mark.parametrize("map_name", sorted(BIG_MAPS))
def test_basic_astar_matches_movingai_on_512_maps(movingai, map_name):
    grid = load_map(movingai / map_name)
    problems = scenarios_of(movingai / BIG_MAPS[map_name])
    buckets = sorted({s.bucket for s in problems})
    per_bucket = math.ceil(200 / len(buckets))
    chosen = []
    for b in buckets:  # spread over every bucket, short and long problems alike
        in_b = [s for s in problems if s.bucket == b]
        idx = np.linspace(0, len(in_b) - 1, min(per_bucket, len(in_b))).round().astype(int)
        chosen += [in_b[i] for i in sorted(set(idx))]
    assert len(chosen) >= 200
    for s in chosen:
        r = plan(grid, s.start, s.goal, method="astar")
        assert abs(r.length - s.optimal_length) < 0.005, (s, r.length)
        assert abs(r.cost - r.length) < 1e-9


def test_heuristics_and_diagonal_rules_agree_with_dijkstra():
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(150):
        grid = random_grid(rng)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        s, g = pair
        for cut in (False, True):
            ref = dijkstra_cells(grid.occupancy, s, g, cut)
            rule = "corner-cutting" if cut else "no-corner-cutting"
            for heuristic in ("octile", "euclidean"):
                r = plan(grid, s, g, method="astar", diagonal=rule, heuristic=heuristic)
                assert r.found == math.isfinite(ref)
                if r.found:
                    assert r.length == pytest.approx(ref, abs=1e-9)
                    assert_valid_grid_path(grid, r.cells, s, g, cut)
                    checked += 1
    assert checked > 300


# -- exact mode -----------------------------------------------------------------------------------
def test_exact_mode_equals_lattice_dijkstra_on_random_maps():
    rng = np.random.default_rng(2026)
    moves = lattice_moves(8).tolist()
    maps = 0
    while maps < 200:
        grid = random_grid(rng)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        s, g = pair
        maps += 1
        for k in K_SWEEP:
            ref = lattice_dijkstra(grid.free[None], moves, s, g, k)
            r = plan(grid, s, g, method="improved", mode="exact", k=k)
            assert r.found == math.isfinite(ref), (s, g, k)
            if not r.found:
                break
            assert r.cost == pytest.approx(ref, abs=1e-9), (s, g, k)
            assert_valid_grid_path(grid, r.cells, s, g)
            # the reported cost is the documented objective of the returned path
            steps = np.diff(r.cells, axis=0)
            objective = sum(math.hypot(*d) for d in steps) + sum(
                turn_penalty(a, b, k) for a, b in zip(steps[:-1], steps[1:]))
            assert r.cost == pytest.approx(objective, abs=1e-9)


def test_penalty_trades_length_for_turning_monotonically_on_paper_maps():
    """For exact minimisers of L + k P, raising k never raises P nor lowers L."""
    from tests.conftest import PAPER_MAPS

    for p in scenarios_of(PAPER_MAPS / "paper.scen"):
        grid = load_map(PAPER_MAPS / p.map_name)
        basic = plan(grid, p.start, p.goal, method="astar")
        lengths, penalties = [], []
        for k in K_SWEEP:
            r = plan(grid, p.start, p.goal, method="improved", k=k)
            steps = np.diff(r.cells, axis=0)
            penalties.append(sum(turn_penalty(a, b, 1.0) for a, b in zip(steps[:-1], steps[1:])))
            lengths.append(r.length)
        assert lengths[0] == pytest.approx(basic.length)
        assert all(b >= a - 1e-9 for a, b in zip(lengths, lengths[1:])), lengths
        assert all(b <= a + 1e-9 for a, b in zip(penalties, penalties[1:])), penalties


# -- bad input ------------------------------------------------------------------------------------
@pytest.fixture
def small():
    occ = np.zeros((4, 5), bool)
    occ[1, 2] = True
    return GridMap(occ)


@pytest.mark.parametrize("kwargs, words", [
    ({"start": (5, 0)}, "outside"),
    ({"start": (-1, 0)}, "outside"),
    ({"goal": (0, 4)}, "outside"),
    ({"goal": (2, 1)}, "obstacle"),
    ({"start": (0.5, 0)}, "integer"),
    ({"start": (float("nan"), 0)}, "integer"),
    ({"start": "ab"}, "pair"),
    ({"start": (1, 2, 3)}, "pair"),
    ({"k": -1.0}, "k must be"),
    ({"k": float("nan")}, "k must be"),
    ({"k": float("inf")}, "k must be"),
    ({"k": "two"}, "k must be"),
    ({"method": "dijkstra"}, "method"),
    ({"mode": "fast"}, "mode"),
    ({"diagonal": "sometimes"}, "diagonal"),
    ({"heuristic": "manhattan"}, "heuristic"),
])
def test_bad_input_gets_a_clear_error(small, kwargs, words):
    args = {"start": (0, 0), "goal": (4, 3), "method": "improved"}
    args.update(kwargs)
    start, goal = args.pop("start"), args.pop("goal")
    with pytest.raises(PlanningError, match=words):
        plan(small, start, goal, **args)


@pytest.mark.parametrize("mode", ["exact", "paper"])
def test_a_penalty_scale_that_would_overflow_the_objective_is_refused(small, mode):
    # k = 1e308 made the exact objective inf: every path tied and the one found turned 990 deg
    for k in (1e308, 1e7, MAX_K * (1 + 1e-15)):
        with pytest.raises(PlanningError, match=re.escape("k must be a finite number in "
                                                          "[0, 1e+06], got")):
            plan(small, (0, 0), (4, 3), k=k, mode=mode)
    top = plan(small, (0, 0), (4, 3), k=MAX_K, mode=mode)
    assert top.found and math.isfinite(top.cost)
    if mode == "exact":  # still the optimum of the objective, with the length in it
        ref = lattice_dijkstra(small.free[None], lattice_moves(8), (0, 0), (4, 3), MAX_K)
        assert top.cost == pytest.approx(ref, rel=1e-12)
        assert top.cost - top.length == pytest.approx(2 * turn_penalty((1, 1), (1, 0), MAX_K))


@pytest.mark.parametrize("method, mode", [("astar", "exact"), ("improved", "exact"),
                                          ("improved", "paper"), ("theta*", "exact")])
def test_unreachable_goal_and_degenerate_maps(method, mode):
    occ = np.zeros((5, 5), bool)
    occ[:, 2] = True
    r = plan(GridMap(occ), (0, 0), (4, 4), method=method, mode=mode)
    assert not r.found and r.length == math.inf and r.cost == math.inf
    assert r.cells.shape == (0, 2) and r.path.shape == (0, 2) and not r
    one = plan(GridMap(np.zeros((1, 1), bool)), (0, 0), (0, 0), method=method, mode=mode)
    assert one.found and one.length == 0 and one.cells.tolist() == [[0, 0]]
    with pytest.raises(PlanningError, match="obstacle"):
        plan(GridMap(np.ones((3, 3), bool)), (0, 0), (2, 2), method=method, mode=mode)
    # only the diagonal through a blocked corner: no path under the MovingAI rule
    corner = GridMap(np.array([[False, True], [True, False]]))
    assert not plan(corner, (0, 0), (1, 1), method=method, mode=mode).found
    assert plan(corner, (0, 0), (1, 1), method=method, mode=mode,
                diagonal="corner-cutting").found


# -- bounded-suboptimal exact mode ---------------------------------------------------------------
def test_exact_mode_with_epsilon_stays_within_the_bound_on_random_maps():
    """Weighted A*: J within epsilon of the lattice Dijkstra optimum, the reported cost the
    objective of the returned path, never more expansions in total than A* does."""
    above_optimum = 0
    expansions = {1.0: 0, 1.5: 0, 3.0: 0}
    for grid, s, g, ref in lattice_problems(np.random.default_rng(1515), 150, (6, 17), 0.2):
        if not math.isfinite(ref):
            continue
        for epsilon in (1.0, 1.2, 1.5, 3.0):
            r = plan(grid, s, g, epsilon=epsilon)
            assert r.found
            assert ref - 1e-9 <= r.cost <= epsilon * ref + 1e-9, (s, g, epsilon)
            assert_valid_grid_path(grid, r.cells, s, g)
            steps = np.diff(r.cells, axis=0)
            objective = sum(math.hypot(*d) for d in steps) + sum(
                turn_penalty(a, b, 2.0) for a, b in zip(steps[:-1], steps[1:]))
            assert r.cost == pytest.approx(objective, abs=1e-9)
            above_optimum += r.cost > ref + 1e-9
            if epsilon in expansions:
                expansions[epsilon] += r.expansions
    assert above_optimum > 0  # the weight does something
    assert expansions[3.0] < expansions[1.5] < expansions[1.0]


def test_epsilon_is_ignored_by_the_optimal_methods():
    grid = GridMap(np.zeros((5, 6), bool))
    for method, mode in (("astar", "exact"), ("theta*", "exact"), ("improved", "paper")):
        a = plan(grid, (0, 0), (5, 4), method=method, mode=mode)
        b = plan(grid, (0, 0), (5, 4), method=method, mode=mode, epsilon=4.0)
        assert a.cost == b.cost and a.cells.tolist() == b.cells.tolist()
