"""Independent references the tests hold the library to: plain Dijkstra over cells and over the
heading lattice, a plain-Python reading of the paper's eq. 3-5, and dense validity checks."""

from __future__ import annotations

import heapq
import math

import numpy as np

from improved_astar.maps.grid import GridMap
from improved_astar.search.padded import PAD

MOVES8 = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]
SQRT2 = math.sqrt(2.0)
#: The k values of the paper's Table 1.
K_SWEEP = (0.0, 0.1, 1.0, 2.0, 5.0, 10.0)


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


def lattice_problems(rng, count: int, size_range, density: float, k: float = 2.0):
    """Random maps with a free start and goal and their lattice optimum J (the plain lattice
    Dijkstra below, 8 headings): ``(grid, start, goal, optimum)`` until ``count`` reachable
    ones (unreachable ones come too, with optimum inf)."""
    moves = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]
    found = 0
    while found < count:
        grid = random_grid(rng, size_range=size_range, density=density)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        optimum = lattice_dijkstra(grid.free[None], moves, *pair, k)
        found += math.isfinite(optimum)
        yield grid, *pair, optimum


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


def lattice_dijkstra_multi(layers, moves, starts, goals, k, corner_cutting=False,
                           removed_translations=(), removed_rotations=()) -> float:
    """The same from several ``(x, y, heading)`` starts (heading -1: none) to the nearest of
    several goal cells, without the translations into the ``(x, y, heading)`` states of
    ``removed_translations`` and the rotations between ``heading`` and ``heading + 1`` at the
    ``(x, y, heading)`` of ``removed_rotations``."""
    no_entry = {tuple(t) for t in removed_translations}
    no_turn = {tuple(r) for r in removed_rotations}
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
                if a >= 0:  # each unit rotation on the arc: (lower heading of the two)
                    units = [(a + i) % m if 2 * ((j - a) % m) <= m else (a - i - 1) % m
                             for i in range(len(arc))]
                    if any((x, y, u) in no_turn for u in units):
                        continue
            if (x + dx, y + dy, j) in no_entry:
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


# -- Theta* ---------------------------------------------------------------------------------------
def segment_clear(occ, p, q, samples=400) -> bool:
    """Independent check: dense samples of the segment never fall strictly inside a blocked cell."""
    t = np.linspace(0.0, 1.0, samples)[:, None]
    pts = p + t * (q - p)
    cells = np.floor(pts).astype(int)
    frac = pts - cells
    interior = np.all((frac > 1e-9) & (frac < 1 - 1e-9), axis=1)
    return not np.any(occ[cells[interior, 1], cells[interior, 0]])


def padded(occ):
    free = np.pad((~occ).astype(np.uint8), PAD, constant_values=0)
    return free.ravel(), free.shape[1]


def flat_index(x, y, wp):
    return (y + PAD) * wp + x + PAD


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


def dense_free(path: np.ndarray, grid: GridMap, step: float = 0.01) -> bool:
    """Independent check: sample every ``step`` cells, each sample's cell must be free and
    inside the map (the half-open cell convention, no distance code involved)."""
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1) + 1
        pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        cx, cy = np.floor(pts[:, 0]).astype(int), np.floor(pts[:, 1]).astype(int)
        if np.any((cx < 0) | (cy < 0) | (cx >= grid.width) | (cy >= grid.height)):
            return False
        if grid.occupancy[cy, cx].any():
            return False
    return True


def shapely_segment_clearances(path: np.ndarray, grid: GridMap, *,
                               border: bool = True) -> np.ndarray:
    """Independent: the distance of each segment of ``path`` to the union of the obstacle
    squares (and, with ``border``, the outside of the map), by shapely (GEOS), no code of
    the package involved. ``(N - 1,)``."""
    import shapely

    ys, xs = np.nonzero(grid.occupancy)
    shapes = [shapely.box(x, y, x + 1, y + 1) for x, y in zip(xs.tolist(), ys.tolist(),
                                                              strict=True)]
    if border:
        w, h = grid.width, grid.height
        frame = shapely.box(-1, -1, w + 1, h + 1).difference(shapely.box(0, 0, w, h))
        shapes.append(frame)
    if not shapes:
        return np.full(max(len(path) - 1, 0), np.inf)
    obstacles = shapely.union_all(shapes)
    lines = [shapely.LineString([a, b]) if np.any(a != b) else shapely.Point(a)
             for a, b in zip(path[:-1], path[1:], strict=True)]
    return np.asarray(shapely.distance(np.array(lines, dtype=object), obstacles), float)
