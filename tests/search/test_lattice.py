"""The heading lattice: equal to a plain lattice Dijkstra, resumable in chunks, partial paths."""

from __future__ import annotations

import math

import numpy as np
import pytest

from improved_astar.errors import ParameterError, PlanningError
from improved_astar.maps.grid import GridMap
from improved_astar.search.lattice import UNKNOWN, LatticeSearch
from improved_astar.search.moves import lattice_moves, swept_cells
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


@pytest.mark.parametrize("exact_distances", [True, False])
def test_lowest_f_rises_to_the_optimum_as_a_lower_bound(exact_distances):
    """With epsilon 1, lowest_f never falls, never exceeds the optimal J (the plain lattice
    Dijkstra's), and is the optimum when the goal is taken."""
    rng = np.random.default_rng(8)
    occ = rng.random((40, 40)) < 0.25
    occ[0, 0] = occ[-1, -1] = False
    grid = GridMap(occ)
    optimum = lattice_dijkstra(grid.free[None], lattice_moves(8), (0, 0), (39, 39), 2.0)
    assert math.isfinite(optimum)
    search = LatticeSearch(grid.free[None], [(39, 39)], k=2.0, exact_distances=exact_distances)
    assert search.lowest_f == -math.inf
    search.add_start(0, 0)
    seen = [search.lowest_f]
    while search.run(max_expansions=10) == "running":
        seen.append(search.lowest_f)
    seen.append(search.lowest_f)
    assert len(seen) > 10 and all(b >= a for a, b in zip(seen, seen[1:]))
    assert max(seen) <= optimum + 1e-9
    assert seen[-1] == pytest.approx(optimum, abs=1e-9) == search.result().cost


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


class _Asked:
    """A validity oracle over known layers that records what the search asks."""

    def __init__(self, layers):
        self.layers = layers
        self.asked: list[tuple[int, int, int]] = []

    def __call__(self, layer, x, y):
        self.asked.append((layer, x, y))
        return bool(self.layers[layer, y, x])


def _lazy_case(rng, headings, per_heading):
    h, w = (int(v) for v in rng.integers(5, 14, size=2))
    base = rng.random((h, w)) < 0.2
    n = headings if per_heading else 1
    layers = ~base[None] & (rng.random((n, h, w)) > (0.15 if per_heading else 0.0))
    free = np.argwhere(layers.all(axis=0))
    if len(free) < 2:
        return None
    a, b = rng.choice(len(free), 2, replace=False)
    return layers, tuple(int(v) for v in free[a][::-1]), tuple(int(v) for v in free[b][::-1])


@pytest.mark.parametrize("exact_distances", [True, False])
@pytest.mark.parametrize("headings, per_heading", [(8, False), (8, True), (16, True)])
def test_lazy_validity_gives_the_same_search_asking_each_entry_once(headings, per_heading,
                                                                     exact_distances):
    rng = np.random.default_rng(40 + headings + per_heading)
    checked = 0
    for _ in range(80):
        case = _lazy_case(rng, headings, per_heading)
        if case is None:
            continue
        layers, s, g = case
        k = float(rng.choice([0.0, 2.0, 5.0]))
        eager = LatticeSearch(layers, [g], headings=headings, k=k)
        eager.add_start(*s)
        eager.run()
        oracle = _Asked(layers)
        unknown = np.full(layers.shape, UNKNOWN, np.uint8)
        lazy = LatticeSearch(unknown, [g], headings=headings, k=k, validity=oracle,
                             exact_distances=exact_distances)
        lazy.add_start(*s)
        chunks = 0
        while lazy.run(max_expansions=int(rng.integers(1, 30))) == "running":
            chunks += 1
        a, b = eager.result(), lazy.result()
        assert a.found == b.found
        if a.found:
            assert b.cost == pytest.approx(a.cost, abs=1e-9)
            checked += 1
        assert len(oracle.asked) == len(set(oracle.asked))  # each entry at most once
        assert len(oracle.asked) <= layers.size
    assert checked > 40


@pytest.mark.parametrize("headings, per_heading", [(8, False), (8, True), (16, True)])
def test_weighted_search_stays_within_epsilon_of_the_lattice_dijkstra(headings, per_heading):
    """epsilon > 1, eager and lazy, per-heading layers with rotations: J within the bound of
    the plain lattice Dijkstra's optimum."""
    rng = np.random.default_rng(70 + headings + per_heading)
    moves = lattice_moves(headings).tolist()
    checked = 0
    for _ in range(60):
        case = _lazy_case(rng, headings, per_heading)
        if case is None:
            continue
        layers, s, g = case
        ref = lattice_dijkstra(layers, moves, s, g, 2.0)
        for epsilon in (1.3, 2.5):
            for lazy in (False, True):
                free = np.full(layers.shape, UNKNOWN, np.uint8) if lazy else layers
                search = LatticeSearch(free, [g], headings=headings, k=2.0, epsilon=epsilon,
                                       validity=_Asked(layers) if lazy else None,
                                       exact_distances=not lazy)
                search.add_start(*s)
                assert (search.run() == "found") == math.isfinite(ref)
                if math.isfinite(ref):
                    cost = search.result().cost
                    assert ref - 1e-9 <= cost <= epsilon * ref + 1e-9, (s, g, epsilon, lazy)
                    checked += 1
    assert checked > 100


@pytest.mark.parametrize("wall, share", [(False, 0.02), (True, 0.3)])
def test_lazy_validity_asks_only_around_what_it_expands(wall, share):
    free = np.ones((1, 200, 200), bool)
    free[0, 95:105, 95:105] = False
    if wall:  # the searches (forward and the backward distances) must go around it
        free[0, 50:150, 100] = False
    oracle = _Asked(free)
    search = LatticeSearch(np.full(free.shape, UNKNOWN, np.uint8), [(190, 120)],
                           validity=oracle, exact_distances=False)
    search.add_start(10, 80)
    assert search.run() == "found"
    assert search.result().cost == pytest.approx(lattice_dijkstra(
        free, lattice_moves(8).tolist(), (10, 80), (190, 120), 2.0), abs=1e-9)
    assert len(oracle.asked) < share * free.size


def test_lazy_validity_needs_an_oracle():
    with pytest.raises(ParameterError, match="validity="):
        LatticeSearch(np.full((1, 3, 3), UNKNOWN, np.uint8), [(2, 2)])
    with pytest.raises(ParameterError, match="boolean or hold"):
        LatticeSearch(np.full((1, 3, 3), 7, np.uint8), [(2, 2)],
                      validity=lambda layer, x, y: True)


class _Failing(_Asked):
    """An oracle that raises at chosen calls (by call number), then answers again."""

    def __init__(self, layers, fail_at):
        super().__init__(layers)
        self.fail_at, self.calls = set(fail_at), 0

    def __call__(self, layer, x, y):
        self.calls += 1
        if self.calls in self.fail_at:
            raise KeyError(f"checker failed at call {self.calls}")
        return super().__call__(layer, x, y)


@pytest.mark.parametrize("exact_distances", [True, False])
def test_an_exception_of_the_validity_function_leaves_the_search_resumable(exact_distances):
    """What the validity function raises inside the compiled search comes out of run()
    unchanged; the entry it was asked for stays unknown, and the next run() goes on to the
    same search as one never interrupted (same cost, same expansions)."""
    rng = np.random.default_rng(5)
    layers = rng.random((8, 24, 30)) > 0.1
    layers[:, 1, 1] = layers[:, 22, 28] = True
    whole = _Asked(layers)
    uninterrupted = LatticeSearch(np.full(layers.shape, UNKNOWN, np.uint8), [(28, 22)],
                                  k=2.0, validity=whole, exact_distances=exact_distances)
    uninterrupted.add_start(1, 1)
    assert uninterrupted.run() == "found"
    failing = _Failing(layers, fail_at=[3, 40, 41, 200])
    lazy = LatticeSearch(np.full(layers.shape, UNKNOWN, np.uint8), [(28, 22)], k=2.0,
                         validity=failing, exact_distances=exact_distances)
    lazy.add_start(1, 1)
    raised = 0
    while True:
        try:
            status = lazy.run()
            break
        except KeyError as exc:
            assert "checker failed at call" in str(exc)
            raised += 1
    assert raised == 4  # (calls 1-2 are add_start's: the start's and the goal's cells)
    a, b = uninterrupted.result(), lazy.result()
    assert status == "found" and b.cost == pytest.approx(a.cost, abs=1e-12)
    assert b.expansions == a.expansions
    assert lazy.backward_expansions == uninterrupted.backward_expansions
    assert sorted(failing.asked) == sorted(whole.asked)  # each entry asked once when answered


@pytest.mark.parametrize("headings", [8, 16])
def test_removed_motions_and_restart_equal_a_dijkstra_without_them(headings):
    rng = np.random.default_rng(7 + headings)
    moves = lattice_moves(headings).tolist()
    checked = 0
    for _ in range(60):
        case = _lazy_case(rng, headings, True)
        if case is None:
            continue
        layers, s, g = case
        search = LatticeSearch(layers, [g], headings=headings, k=2.0)
        search.add_start(*s)
        if search.run() != "found" or len(search.result().cells) < 3:
            continue
        removed_t, removed_r = [], []
        for _round in range(3):  # take out a motion of each path found, search again
            res = search.result()
            i = int(rng.integers(1, len(res.cells)))
            x, y = (int(v) for v in res.cells[i])
            removed_t.append((x, y, int(res.headings[i])))
            search.remove_translation(*removed_t[-1])
            hx, hy = (int(v) for v in res.cells[i - 1])
            turn = int(rng.integers(0, headings))
            removed_r.append((hx, hy, turn))
            search.remove_rotation(*removed_r[-1])
            search.restart()
            search.add_start(*s)
            status = search.run()
            ref = lattice_dijkstra_multi(layers, moves, [(s[0], s[1], -1)], [g], 2.0,
                                         removed_translations=removed_t,
                                         removed_rotations=removed_r)
            assert (status == "found") == math.isfinite(ref)
            if status != "found":
                break
            assert search.result().cost == pytest.approx(ref, abs=1e-9)
            checked += 1
    assert checked > 60


@pytest.mark.parametrize("headings", [8, 16])
def test_lazy_validity_asks_only_what_the_expanded_states_read(headings):
    """Nothing is asked ahead of need: on a free map (no state rejected), the entries asked
    are exactly those the closed states' moves read - each one's own entry, its move's swept
    cells and the rotation in place at its parent's cell - plus the start cell's."""
    moves = lattice_moves(headings)
    sweep, sweep_n = swept_cells(moves, corner_cutting=False)
    free = np.ones((headings, 15, 20), bool)
    oracle = _Asked(free)
    search = LatticeSearch(np.full(free.shape, UNKNOWN, np.uint8), [(17, 11)],
                           headings=headings, k=2.0, validity=oracle, exact_distances=False)
    search.add_start(2, 3)
    assert search.run() == "found"
    states, parents = search.explored()
    expected = {(0, 2, 3)}  # the start without heading: free in its first layer
    for (x, y, j), p in zip(states.tolist(), parents.tolist()):
        if p < 0:
            continue
        cx, cy, a = states[p].tolist()
        expected.add((j, x, y))
        expected.update((j, cx + sx, cy + sy) for sx, sy in sweep[j][:sweep_n[j]].tolist())
        steps = (j - a) % headings if a >= 0 else 1  # the turn from the parent's heading
        step = 1 if a < 0 or 2 * steps <= headings else -1
        steps = steps if step == 1 else headings - steps
        h = a if a >= 0 else (j - 1) % headings
        for _ in range(steps):
            h = (h + step) % headings
            expected.add((h, cx, cy))
    assert len(oracle.asked) == len(set(oracle.asked))
    assert set(oracle.asked) == expected
