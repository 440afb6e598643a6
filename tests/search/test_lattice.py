"""The heading lattice: equal to a plain lattice Dijkstra, resumable in chunks, partial paths."""

from __future__ import annotations

import math

import numpy as np
import pytest

from improved_astar.errors import PlanningError
from improved_astar.maps.grid import GridMap
from improved_astar.search.lattice import LatticeSearch
from improved_astar.search.moves import lattice_moves
from tests.reference import lattice_dijkstra, lattice_dijkstra_multi


@pytest.mark.parametrize("headings", [8, 16])
def test_lattice_with_per_heading_layers_equals_dijkstra(headings):
    """Footprint-style layers (a cell free for some headings only) and the rotation rule."""
    rng = np.random.default_rng(headings)
    moves = lattice_moves(headings).tolist()
    checked = 0
    for _ in range(60):
        h, w = (int(v) for v in rng.integers(4, 9, size=2))
        base = rng.random((h, w)) < 0.15
        layers = ~base[None] & (rng.random((headings, h, w)) > 0.15)
        any_free = np.argwhere(layers.all(axis=0))
        if len(any_free) < 2:
            continue
        a, b = rng.choice(len(any_free), 2, replace=False)
        s, g = tuple(int(v) for v in any_free[a][::-1]), tuple(int(v) for v in any_free[b][::-1])
        for k in (0.0, 2.0, 10.0):
            ref = lattice_dijkstra(layers, moves, s, g, k)
            search = LatticeSearch(layers, [g], headings=headings, k=k)
            search.add_start(*s)
            status = search.run()
            res = search.result()
            assert (status == "found") == math.isfinite(ref)
            if res.found:
                assert res.cost == pytest.approx(ref, abs=1e-9)
                assert tuple(res.cells[0]) == s and tuple(res.cells[-1]) == g
                checked += 1
    assert checked > 60


def test_lattice_runs_in_resumable_chunks():
    rng = np.random.default_rng(5)
    occ = rng.random((60, 60)) < 0.2
    occ[0, 0] = occ[-1, -1] = False
    grid = GridMap(occ)
    s, g = (0, 0), (59, 59)
    whole = LatticeSearch(grid.free[None], [g], k=2.0)
    whole.add_start(*s)
    whole.run()
    chunked = LatticeSearch(grid.free[None], [g], k=2.0)
    chunked.add_start(*s)
    calls = 0
    while chunked.run(max_expansions=25) == "running":
        calls += 1
        assert not chunked.result().found
    assert calls > 3
    a, b = whole.result(), chunked.result()
    assert a.found and b.found
    assert a.cost == b.cost and np.array_equal(a.cells, b.cells)
    assert a.expansions == b.expansions
    states, parents = chunked.explored()
    assert len(states) == chunked.expansions
    roots = np.flatnonzero(parents < 0)
    assert roots.tolist() == [int(np.flatnonzero((states == [0, 0, -1]).all(axis=1))[0])]
    child = np.flatnonzero(parents >= 0)
    step = states[child, :2] - states[parents[child], :2]
    assert np.abs(step).max() == 1 and np.all(np.abs(step).sum(axis=1) > 0)
    moves = lattice_moves(8)
    assert np.array_equal(moves[states[child, 2]], step)  # heading = the move made


def test_lattice_unreachable_gives_best_partial_path():
    occ = np.zeros((5, 9), bool)
    occ[:, 4] = True  # a wall splits the map
    search = LatticeSearch(~occ[None], [(8, 2)], k=2.0)
    search.add_start(0, 2)
    assert search.run() == "failed"
    res = search.result()
    assert not res.found and res.approximate
    assert tuple(res.cells[0]) == (0, 2) and res.cells[-1][0] == 3  # as close as it gets


def test_lattice_search_bad_input():
    free = np.ones((1, 3, 3), bool)
    with pytest.raises(PlanningError, match="headings"):
        LatticeSearch(free, [(1, 1)], headings=12)
    with pytest.raises(PlanningError, match="layers"):
        LatticeSearch(np.ones((3, 3, 3), bool), [(1, 1)])
    with pytest.raises(PlanningError, match="outside"):
        LatticeSearch(free, [(5, 1)])
    with pytest.raises(PlanningError, match="goal"):
        LatticeSearch(free, np.zeros((0, 2)))
    s = LatticeSearch(free, [(2, 2)])
    with pytest.raises(PlanningError, match="add_start"):
        s.run()
    with pytest.raises(PlanningError, match="heading"):
        s.add_start(0, 0, heading=9)
    blocked = np.ones((1, 3, 3), bool)
    blocked[0, 0, 0] = False
    s = LatticeSearch(blocked, [(2, 2)])
    with pytest.raises(PlanningError, match="collision"):
        s.add_start(0, 0)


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
