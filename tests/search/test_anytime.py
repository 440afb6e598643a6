"""Anytime exact mode: each round within its bound of the lattice Dijkstra optimum, better
paths as the bound tightens, the budget honoured."""

from __future__ import annotations

import math

import numpy as np
import pytest

from improved_astar.errors import InvalidStart, ParameterError
from improved_astar.maps.grid import GridMap
from improved_astar.search.anytime import epsilon_schedule, plan_anytime
from improved_astar.search.plan import plan
from tests.reference import assert_valid_grid_path, lattice_problems


def test_the_schedule_halves_the_excess_down_to_one():
    assert epsilon_schedule(3.0) == [3.0, 2.0, 1.5, 1.25, 1.125, 1.0]
    assert epsilon_schedule(1.15) == [1.15, 1.0]
    assert epsilon_schedule(1) == [1.0]
    with pytest.raises(ParameterError, match="epsilon"):
        epsilon_schedule(0.9)


def test_every_round_is_within_its_bound_and_the_last_is_optimal():
    improved = 0
    for grid, s, g, ref in lattice_problems(np.random.default_rng(77), 60, (8, 17), 0.2):
        if not math.isfinite(ref):
            assert list(plan_anytime(grid, s, g)) == []
            continue
        rounds = list(plan_anytime(grid, s, g, epsilon=3.0))
        assert [r.bound for r in rounds] == epsilon_schedule(3.0)
        for r in rounds:
            assert ref - 1e-9 <= r.result.cost <= r.bound * ref + 1e-9, (s, g, r.bound)
            assert_valid_grid_path(grid, r.result.cells, s, g)
        costs = [r.result.cost for r in rounds]
        assert costs == sorted(costs, reverse=True)  # the best so far, never worse
        assert [r.expansions for r in rounds] == sorted(r.expansions for r in rounds)
        assert rounds[-1].result.cost == pytest.approx(ref, abs=1e-9)
        improved += costs[0] > costs[-1] + 1e-9
    assert improved > 10


def test_the_budget_ends_the_rounds():
    occ = np.random.default_rng(5).random((40, 40)) < 0.2
    occ[0, 0] = occ[-1, -1] = False
    grid = GridMap(occ)
    full = list(plan_anytime(grid, (0, 0), (39, 39)))
    assert full[-1].bound == 1.0
    assert full[-1].result.cost == pytest.approx(plan(grid, (0, 0), (39, 39)).cost)
    budgeted = list(plan_anytime(grid, (0, 0), (39, 39), max_expansions=10**9))
    assert [r.result.cost for r in budgeted] == [r.result.cost for r in full]
    cut = list(plan_anytime(grid, (0, 0), (39, 39), max_expansions=budgeted[1].expansions))
    assert [r.result.cost for r in cut] == [r.result.cost for r in full[:2]]
    assert cut[-1].expansions <= budgeted[1].expansions
    assert list(plan_anytime(grid, (0, 0), (39, 39), max_expansions=0)) == []
    assert list(plan_anytime(grid, (0, 0), (39, 39), seconds=0)) == []


def test_bad_input_is_refused():
    occ = np.zeros((4, 4), bool)
    occ[0, 0] = True
    grid = GridMap(occ)
    with pytest.raises(InvalidStart):
        next(plan_anytime(grid, (0, 0), (3, 3)))
    for kwargs, words in (({"seconds": -1}, "seconds"), ({"max_expansions": 1.5},
                                                          "max_expansions"),
                          ({"epsilon": float("nan")}, "epsilon"), ({"k": -1}, "k")):
        with pytest.raises(ParameterError, match=words):
            next(plan_anytime(grid, (1, 1), (3, 3), **kwargs))
