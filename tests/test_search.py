"""The search methods against independent references: MovingAI's published optima, a plain
Dijkstra over the heading lattice, and a plain-Python reading of the paper's eq. 3-5."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest

from improved_astar import GridMap, LatticeSearch, PlanningError, angle_cost, load_map, plan
from improved_astar import load_scenarios as scenarios_of
from improved_astar.landmarks import landmarks_for
from improved_astar.search import lattice_moves

K_SWEEP = (0.0, 0.1, 1.0, 2.0, 5.0, 10.0)
MOVES8 = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]
SQRT2 = math.sqrt(2.0)


def random_grid(rng, size_range=(4, 11), density=None) -> GridMap:
    w, h = (int(v) for v in rng.integers(*size_range, size=2))
    p = rng.uniform(0.0, 0.4) if density is None else density
    return GridMap(rng.random((h, w)) < p)


def random_free_pair(rng, grid: GridMap):
    free = np.argwhere(grid.free)  # (y, x)
    if len(free) < 2:
        return None
    a, b = rng.choice(len(free), size=2, replace=False)
    return tuple(int(v) for v in free[a][::-1]), tuple(int(v) for v in free[b][::-1])


# -- independent references ------------------------------------------------------------------
def step_allowed(occ, x, y, dx, dy, corner_cutting=False) -> bool:
    h, w = occ.shape
    nx, ny = x + dx, y + dy
    if not (0 <= nx < w and 0 <= ny < h) or occ[ny, nx]:
        return False
    if dx and dy and not corner_cutting:
        return not occ[y, nx] and not occ[ny, x]
    return True


def dijkstra_cells(occ, start, goal, corner_cutting=False) -> float:
    dist = {start: 0.0}
    pq = [(0.0, start)]
    while pq:
        d, (x, y) = heapq.heappop(pq)
        if (x, y) == goal:
            return d
        if d > dist[(x, y)]:
            continue
        for dx, dy in MOVES8:
            if step_allowed(occ, x, y, dx, dy, corner_cutting):
                nd = d + (SQRT2 if dx and dy else 1.0)
                if nd < dist.get((x + dx, y + dy), math.inf):
                    dist[(x + dx, y + dy)] = nd
                    heapq.heappush(pq, (nd, (x + dx, y + dy)))
    return math.inf


def eq5(cos_t: float) -> float:
    return 2.0 * math.exp(-cos_t) - 1.0 if cos_t > 0 else 1.0 - cos_t


def turn_penalty(a, b, k) -> float:
    """k * (eq. 5 - eq. 5 at cos = 1) between move vectors a and b; 0 when there is no a."""
    if a is None:
        return 0.0
    cos_t = (a[0] * b[0] + a[1] * b[1]) / (math.hypot(*a) * math.hypot(*b))
    if abs(cos_t - 1.0) < 1e-12:
        return 0.0
    return k * (eq5(cos_t) - eq5(1.0))


def lattice_dijkstra(layers, moves, start, goal, k, corner_cutting=False) -> float:
    """Plain Dijkstra over (cell, incoming move) written from the documented move rules."""
    return lattice_dijkstra_multi(layers, moves, [(start[0], start[1], -1)], [goal], k,
                                  corner_cutting)


def lattice_dijkstra_multi(layers, moves, starts, goals, k, corner_cutting=False) -> float:
    """The same from several ``(x, y, heading)`` starts (heading -1: none) to the nearest of
    several goal cells."""
    moves = [tuple(int(v) for v in mv) for mv in moves]
    n_layers, h, w = layers.shape
    m = len(moves)
    per_heading = n_layers == m

    def free(layer, x, y):
        return 0 <= x < w and 0 <= y < h and layers[layer if per_heading else 0, y, x]

    def swept(dx, dy):
        if abs(dx) == 1 and abs(dy) == 1:
            return [] if corner_cutting else [(dx, 0), (0, dy)]
        if abs(dx) == 2:
            return [(dx // 2, 0), (dx // 2, dy)]
        if abs(dy) == 2:
            return [(0, dy // 2), (dx, dy // 2)]
        return []

    dist = {tuple(s): 0.0 for s in starts}
    pq = [(0.0, tuple(s)) for s in starts]
    heapq.heapify(pq)
    goal_set = {tuple(g) for g in goals}
    while pq:
        d, (x, y, a) = heapq.heappop(pq)
        if (x, y) in goal_set:
            return d
        if d > dist[(x, y, a)]:
            continue
        for j, (dx, dy) in enumerate(moves):
            if not free(j, x + dx, y + dy):
                continue
            if not all(free(j, x + sx, y + sy) for sx, sy in swept(dx, dy)):
                continue
            if per_heading:
                if a < 0:
                    arc = [j]
                else:
                    steps = (j - a) % m
                    if 2 * steps > m:
                        arc = [(a - i) % m for i in range(1, m - steps + 1)]
                    else:
                        arc = [(a + i) % m for i in range(1, steps + 1)]
                if not all(free(h_i, x, y) for h_i in arc):
                    continue
            nd = d + math.hypot(dx, dy) + turn_penalty(moves[a] if a >= 0 else None,
                                                       (dx, dy), k)
            key = (x + dx, y + dy, j)
            if nd < dist.get(key, math.inf) - 1e-12:
                dist[key] = nd
                heapq.heappush(pq, (nd, key))
    return math.inf


def paper_mode_reference(occ, start, goal, k, heuristic="octile", landmarks=None):
    """Eq. 3-5 read literally, with an open *dictionary*: each node once, its latest F.
    ``heuristic="landmarks"``: the larger of octile and ``landmarks.bound``."""
    def octile(x, y):
        return (max(abs(x - goal[0]), abs(y - goal[1])) +
                (SQRT2 - 1) * min(abs(x - goal[0]), abs(y - goal[1])))

    h_fun = {
        "octile": octile,
        "euclidean": lambda x, y: math.hypot(x - goal[0], y - goal[1]),
        "landmarks": lambda x, y: max(octile(x, y), landmarks.bound((x, y), goal)),
    }[heuristic]
    g = {start: 0.0}
    parent = {start: None}
    open_ = {start: (h_fun(*start), 0)}
    closed = set()
    seq = 0
    while open_:
        node = min(open_, key=lambda n: open_[n])
        del open_[node]
        closed.add(node)
        if node == goal:
            path = [node]
            while parent[path[-1]] is not None:
                path.append(parent[path[-1]])
            return path[::-1], len(closed)
        x, y = node
        p = parent[node]
        for dx, dy in MOVES8:
            nb = (x + dx, y + dy)
            if nb in closed or not step_allowed(occ, x, y, dx, dy):
                continue
            ng = g[node] + (SQRT2 if dx and dy else 1.0)
            if nb not in g or ng < g[nb]:
                g[nb] = ng
                parent[nb] = node
                cost = 0.0
                if p is not None:
                    a = (x - p[0], y - p[1])
                    cos_t = (a[0] * dx + a[1] * dy) / (math.hypot(*a) * math.hypot(dx, dy))
                    cost = eq5(cos_t)
                seq += 1
                open_[nb] = (ng + h_fun(*nb) + k * cost, seq)
    return None, len(closed)


def assert_valid_grid_path(grid, cells, start, goal, corner_cutting=False):
    assert tuple(cells[0]) == tuple(start) and tuple(cells[-1]) == tuple(goal)
    for (x, y), (nx, ny) in zip(cells[:-1], cells[1:]):
        dx, dy = nx - x, ny - y
        assert max(abs(dx), abs(dy)) == 1, "steps must join adjacent cells"
        assert step_allowed(grid.occupancy, x, y, dx, dy, corner_cutting)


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


def test_turn_costs_follow_eq5():
    assert angle_cost(1.0) == pytest.approx(2 / math.e - 1)
    assert angle_cost(0.0) == pytest.approx(1.0)
    assert angle_cost(-1.0) == pytest.approx(2.0)
    assert angle_cost(math.cos(math.pi / 4)) == pytest.approx(2 * math.exp(-SQRT2 / 2) - 1)
    # exact mode on an empty map: a straight line has no penalty, one 90-degree turn costs
    # k * (1 - (2/e - 1))
    empty = GridMap(np.zeros((3, 6), bool))
    assert plan(empty, (0, 1), (5, 1), k=2.0).cost == pytest.approx(5.0)
    wall = np.zeros((4, 4), bool)
    wall[1:, :3] = True  # forces (0,0) -> (3,0) -> (3,3): one 90-degree turn
    r = plan(GridMap(wall), (0, 0), (3, 3), k=2.0)
    assert r.cost == pytest.approx(6.0 + 2.0 * (1.0 - (2 / math.e - 1)))


def test_penalty_trades_length_for_turning_monotonically_on_paper_maps():
    """For exact minimisers of L + k P, raising k never raises P nor lowers L."""
    from .conftest import PAPER_MAPS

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


# -- paper mode -----------------------------------------------------------------------------------
def test_paper_mode_equals_plain_python_reading_of_eq_3_to_5():
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(120):
        grid = random_grid(rng, (4, 13))
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        s, g = pair
        for k in K_SWEEP:
            for heuristic in ("octile", "euclidean", "landmarks"):
                ref, closed = paper_mode_reference(grid.occupancy, s, g, k, heuristic,
                                                   landmarks_for(grid))
                r = plan(grid, s, g, method="improved", mode="paper", k=k, heuristic=heuristic)
                assert r.found == (ref is not None)
                if ref is None:
                    continue
                assert [tuple(c) for c in r.cells] == ref
                assert r.expansions == closed
                assert_valid_grid_path(grid, r.cells, s, g)
                checked += 1
    assert checked > 900


def test_paper_mode_k0_is_basic_astar_length():
    rng = np.random.default_rng(3)
    for _ in range(50):
        grid = random_grid(rng)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        a = plan(grid, *pair, method="improved", mode="paper", k=0.0)
        b = plan(grid, *pair, method="astar")
        assert a.found == b.found and (not a.found or a.length == pytest.approx(b.length))


# -- Theta* ---------------------------------------------------------------------------------------
def segment_clear(occ, p, q, samples=400) -> bool:
    """Independent check: dense samples of the segment never fall strictly inside a blocked cell."""
    t = np.linspace(0.0, 1.0, samples)[:, None]
    pts = p + t * (q - p)
    cells = np.floor(pts).astype(int)
    frac = pts - cells
    interior = np.all((frac > 1e-9) & (frac < 1 - 1e-9), axis=1)
    return not np.any(occ[cells[interior, 1], cells[interior, 0]])


def test_theta_star_paths_are_any_angle_and_collision_free():
    rng = np.random.default_rng(8)
    checked = 0
    for _ in range(120):
        grid = random_grid(rng, (5, 16), density=0.2)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        s, g = pair
        r = plan(grid, s, g, method="theta*")
        a = plan(grid, s, g, method="astar")
        assert r.found == a.found
        if not r.found:
            continue
        assert tuple(r.cells[0]) == s and tuple(r.cells[-1]) == g
        assert math.dist(s, g) - 1e-9 <= r.length <= a.length + 1e-9
        for p, q in zip(r.path[:-1], r.path[1:]):
            assert segment_clear(grid.occupancy, p, q)
        checked += 1
    assert checked > 80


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
