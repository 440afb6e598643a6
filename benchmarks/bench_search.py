"""Speed of the grid searches against pyastar2d (a C++ grid A*), measured in the same run.

    .venv/bin/python benchmarks/bench_search.py [--quick] [--repeats N]

Maps (built deterministically): random 20 % obstacles 1000 x 1000 and 2000 x 2000 (corner
cells freed, corner-to-corner connectivity checked) and a 1001 x 1001 perfect maze; start and
goal in opposite corners. For every map and repeat each method runs once on the same map, in
turn; the table shows median wall time of the whole call (pyastar2d's Python wrapper and our
``plan`` validation included) and the median over repeats of time / pyastar2d's time.

``plan`` caches the padded free mask per map (and the landmarks, once asked for), and basic
A* (jump point search; its expansions are jump points) keeps its scratch arrays between calls.
``astar (cold)`` times a query on a fresh GridMap object with the scratch arrays released
first (padding, allocation and first-touch page faults included: a first query in a
process), ``astar (1st)`` a fresh GridMap with warm scratch (a new map in a running
process), every other row a repeat query on the same map. ``lm`` rows use
``heuristic="landmarks"``: ``astar lm (1st)`` on a fresh GridMap, so building the landmarks is
timed; the other ``lm`` rows reuse the map's landmarks.

Below the table: the number of cells every A* with a consistent heuristic must expand
(g* + h < C*, from scipy distances) for our problem and for pyastar2d's, and median ratios
over random start/goal pairs on the 1000 x 1000 map.

"opt?" compares the returned path length with the octile optimum under the no-corner-cutting
rule (the MovingAI rule), computed independently by scipy's Dijkstra. pyastar2d charges a
diagonal step like a straight one, so its paths are not octile-optimal; exact mode minimises
length + turn penalties, paper mode minimises nothing exactly: their lengths are shown as
excess over the optimum. Also printed: warm times on 20 x 20 maps and the first ``plan`` call
in a fresh process whose numba cache is warm.

Targets (issue 2): basic A* <= 1.0, paper mode <= 1.5, exact mode <= 10.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyastar2d
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

from improved_astar.maps import GridMap  # noqa: E402
from improved_astar.search import plan  # noqa: E402
from improved_astar.search.astar import release_jps_scratch  # noqa: E402

TARGETS = {"astar": 1.0, "astar (1st)": 1.0, "astar (cold)": 1.0, "astar lm (1st)": 1.0,
           "astar lm": 1.0, "paper k=2": 1.5, "paper k=2 lm": 1.5, "exact k=2": 10.0}


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# -- maps --------------------------------------------------------------------------------------
def random_map(size: int, seed: int, density: float = 0.2) -> np.ndarray:
    """Occupancy (size, size), ``density`` obstacles, corners free and 4-connected (the
    reachability of the no-corner-cutting rule); redrawn with the next seed otherwise."""
    while True:
        occ = np.random.default_rng(seed).random((size, size)) < density
        occ[0, 0] = occ[-1, -1] = False
        labels, _ = ndimage.label(~occ)  # 4-connectivity
        if labels[0, 0] == labels[-1, -1]:
            return occ
        seed += 1000


def perfect_maze(size: int, seed: int) -> np.ndarray:
    """A perfect maze (one path between any two cells), randomised depth-first carving.
    Rooms are the even (x, y); ``size`` must be odd, so (0, 0) and (size-1, size-1) are rooms."""
    n = (size + 1) // 2
    rng = np.random.default_rng(seed)
    occ = np.ones((size, size), bool)
    seen = np.zeros((n, n), bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    occ[0, 0] = False
    steps = ((1, 0), (-1, 0), (0, 1), (0, -1))
    while stack:
        x, y = stack[-1]
        options = [(dx, dy) for dx, dy in steps
                   if 0 <= x + dx < n and 0 <= y + dy < n and not seen[y + dy, x + dx]]
        if not options:
            stack.pop()
            continue
        dx, dy = options[rng.integers(len(options))]
        seen[y + dy, x + dx] = True
        occ[2 * y + dy, 2 * x + dx] = False
        occ[2 * (y + dy), 2 * (x + dx)] = False
        stack.append((x + dx, y + dy))
    return occ


def grid_graph(occ: np.ndarray, corner_cutting: bool, diagonal_cost: float):
    """8-connected grid as a scipy CSR graph (node = y * W + x), independent of the library."""
    h, w = occ.shape
    free = ~occ
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, vals = [], [], []
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
        ys = slice(max(0, -dy), h - max(0, dy))
        xs = slice(0, w - dx)
        yt = slice(max(0, dy), h - max(0, -dy))
        xt = slice(dx, w)
        ok = free[ys, xs] & free[yt, xt]
        if dx and dy and not corner_cutting:  # both side cells free
            ok &= free[ys, xt] & free[yt, xs]
        rows.append(idx[ys, xs][ok])
        cols.append(idx[yt, xt][ok])
        vals.append(np.full(ok.sum(), diagonal_cost if dx and dy else 1.0))
    r, c, v = (np.concatenate(a) for a in (rows, cols, vals))
    return coo_matrix((v, (r, c)), shape=(h * w, h * w)).tocsr()


def optimum_and_must_expand(occ, start, goal):
    """Octile optimum under the no-corner-cutting rule (scipy Dijkstra) and lower bounds on
    A*'s work: the number of cells n with g*(n) + h(n) < C*, which every A* with a consistent
    heuristic h must expand, for our problem (octile h) and for the one pyastar2d solves
    (diagonal step 1, corners cut, Chebyshev h)."""
    h, w = occ.shape
    ys, xs = np.divmod(np.arange(h * w), w)
    dx, dy = np.abs(xs - goal[0]), np.abs(ys - goal[1])
    s = start[1] * w + start[0]
    t = goal[1] * w + goal[0]
    d = dijkstra(grid_graph(occ, False, math.sqrt(2)), directed=False, indices=s)
    octile = np.maximum(dx, dy) + (math.sqrt(2) - 1) * np.minimum(dx, dy)
    ours = int(np.sum(d + octile < d[t] - 1e-9))
    d_cheb = dijkstra(grid_graph(occ, True, 1.0), directed=False, indices=s)
    theirs = int(np.sum(d_cheb + np.maximum(dx, dy) < d_cheb[t] - 1e-9))
    return float(d[t]), ours, theirs


# -- methods ------------------------------------------------------------------------------------
def run_pyastar(occ, start, goal, _grid):
    weights = np.where(occ, np.inf, 1.0).astype(np.float32)
    t0 = time.perf_counter()
    path = pyastar2d.astar_path(weights, (start[1], start[0]), (goal[1], goal[0]),
                                allow_diagonal=True)
    t = time.perf_counter() - t0
    length = float(np.linalg.norm(np.diff(path.astype(float), axis=0), axis=1).sum())
    return t, length, None, None


def ours(**kwargs):
    def run(_occ, start, goal, grid):
        t0 = time.perf_counter()
        r = plan(grid, start, goal, **kwargs)
        t = time.perf_counter() - t0
        assert r.found
        return t, r.length, r.expansions, r.cost
    return run


def run_first_astar(occ, start, goal, _grid):
    return ours(method="astar")(occ, start, goal, GridMap(occ))


def run_cold_astar(occ, start, goal, _grid):
    release_jps_scratch()
    return ours(method="astar")(occ, start, goal, GridMap(occ))


def run_first_landmarks(occ, start, goal, _grid):
    # a fresh map: the landmarks are built inside the timed call
    return ours(method="astar", heuristic="landmarks")(occ, start, goal, GridMap(occ))


METHODS = {
    "pyastar2d": run_pyastar,
    "astar (cold)": run_cold_astar,
    "astar (1st)": run_first_astar,
    "astar": ours(method="astar"),
    "astar lm (1st)": run_first_landmarks,
    "astar lm": ours(method="astar", heuristic="landmarks"),
    "paper k=2": ours(method="improved", mode="paper", k=2.0),
    "paper k=2 lm": ours(method="improved", mode="paper", k=2.0, heuristic="landmarks"),
    "exact k=2": ours(method="improved", mode="exact", k=2.0),
    "theta*": ours(method="theta*"),
}


def bench_map(name, occ, start, goal, repeats, methods):
    log(f"[{name}] octile optimum and A*'s lower bounds (scipy Dijkstra) ...")
    opt, must_ours, must_theirs = optimum_and_must_expand(occ, start, goal)
    grid = GridMap(occ, name=name)
    plan(grid, start, goal, method="astar")  # warm the per-map caches for the repeat rows
    if any("lm" in m for m in methods):
        plan(grid, start, goal, method="astar", heuristic="landmarks")
    times = {m: [] for m in methods}
    ratios = {m: [] for m in methods}
    info = {}
    for rep in range(repeats):
        log(f"[{name}] repeat {rep + 1}/{repeats}")
        base = None
        for m in methods:
            t, length, exp, cost = METHODS[m](occ, start, goal, grid)
            times[m].append(t)
            if m == "pyastar2d":
                base = t
            ratios[m].append(t / base)
            info[m] = (length, exp, cost)
    rows = []
    for m in methods:
        length, exp, cost = info[m]
        if m == "theta*":
            opt_s = f"any-angle ({length / opt - 1:+.2%})"
        elif abs(length - opt) < 1e-6:
            opt_s = "yes"
        else:
            opt_s = f"no ({length / opt - 1:+.2%})"
        if m == "exact k=2":
            opt_s += f", J={cost:.2f}"
        target = TARGETS.get(m)
        ratio = statistics.median(ratios[m])
        ok = "" if target is None else ("  ok" if ratio <= target else f"  MISS (<= {target})")
        rows.append((name, m, statistics.median(times[m]) * 1e3, ratio, exp, length, opt_s, ok))
    return rows, (name, must_ours, must_theirs)


def print_table(rows):
    print(f"{'map':<14} {'method':<12} {'median ms':>10} {'ratio':>7} {'expansions':>11} "
          f"{'length':>9}  opt? / target")
    for name, m, ms, ratio, exp, length, opt_s, ok in rows:
        exp_s = "-" if exp is None else f"{exp:,}"
        print(f"{name:<14} {m:<12} {ms:>10.2f} {ratio:>7.2f} {exp_s:>11} {length:>9.2f}  "
              f"{opt_s}{ok}")


def bench_pairs(occ, count, methods):
    """Median time ratios to pyastar2d over ``count`` random free start/goal pairs (seeded)
    on one map, each method once per pair, landmarks already built."""
    grid = GridMap(occ, name="pairs")
    free = np.argwhere(~occ)
    rng = np.random.default_rng(5)
    chosen = [m for m in methods if m not in ("astar (cold)", "astar (1st)", "astar lm (1st)")]
    ratios = {m: [] for m in chosen}
    plan(grid, (0, 0), (0, 0), method="astar", heuristic="landmarks")
    log(f"[pairs] {count} random start/goal pairs ...")
    for _ in range(count):
        while True:
            (sy, sx), (gy, gx) = free[rng.integers(len(free))], free[rng.integers(len(free))]
            start, goal = (int(sx), int(sy)), (int(gx), int(gy))
            if plan(grid, start, goal, method="astar").found:
                break
        base = None
        for m in chosen:
            t = METHODS[m](occ, start, goal, grid)[0]
            base = t if m == "pyastar2d" else base
            ratios[m].append(t / base)
    h, w = occ.shape
    lines = [f"random start/goal pairs on the random {w} x {h} map: median ratio over "
             f"{count} pairs (time / pyastar2d time, same pair)"]
    lines += [f"  {m:<14} {statistics.median(r):7.2f}" for m, r in ratios.items()
              if m != "pyastar2d"]
    return "\n".join(lines)


# -- small maps and the fresh process -------------------------------------------------------
SMALL_METHODS = {
    "astar": dict(method="astar"),
    "paper k=2": dict(method="improved", mode="paper", k=2.0),
    "exact k=2": dict(method="improved", mode="exact", k=2.0),
    "theta*": dict(method="theta*"),
}


def small_maps():
    """The paper's four 20 x 20 maps shipped in examples/maps (paper.scen: start, goal)."""
    from improved_astar.scenarios import load_scenarios

    from improved_astar.maps import load_map
    folder = REPO / "examples" / "maps"
    maps = []
    if (folder / "paper.scen").exists():
        for s in load_scenarios(folder / "paper.scen"):
            maps.append((Path(s.map_name).stem, load_map(folder / s.map_name), s.start, s.goal))
    if not maps:  # not shipped (yet): one random 20 % map
        maps.append(("random20 (generated)", GridMap(random_map(20, 7)), (0, 0), (19, 19)))
    return maps


def bench_small(repeats):
    lines = []
    for name, g, start, goal in small_maps():
        for m, kw in SMALL_METHODS.items():
            plan(g, start, goal, **kw)
            ts = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                plan(g, start, goal, **kw)
                ts.append(time.perf_counter() - t0)
            lines.append(f"  {name:<22} {m:<10} {statistics.median(ts) * 1e6:8.1f} us")
    return lines


FRESH = r"""
import json, sys, time
t0 = time.perf_counter()
import numpy as np
from improved_astar.maps import GridMap
from improved_astar.search import plan
t1 = time.perf_counter()
occ = np.zeros((20, 20), bool); occ[5:15, 10] = True
g = GridMap(occ)
out = {"import_s": t1 - t0}
for name, kw in json.loads(sys.argv[1]).items():
    t = time.perf_counter()
    plan(g, (0, 0), (19, 19), **kw)
    out[name] = time.perf_counter() - t
print(json.dumps(out))
"""


def bench_fresh():
    cmd = [sys.executable, "-c", FRESH, json.dumps(SMALL_METHODS)]
    env_path = str(REPO / "src")
    import os
    env = dict(os.environ, PYTHONPATH=env_path)
    subprocess.run(cmd, check=True, capture_output=True, env=env)  # warm the numba cache
    out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True,
                                    env=env).stdout)
    lines = [f"  import improved_astar.search: {out.pop('import_s') * 1e3:.0f} ms"]
    lines += [f"  first plan() {m:<10} {t * 1e3:8.1f} ms" for m, t in out.items()]
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="1000 x 1000 and maze only, 1 repeat")
    ap.add_argument("--repeats", type=int, default=None)
    ap.add_argument("--methods", default=",".join(METHODS),
                    help="comma-separated subset of: " + ", ".join(METHODS))
    args = ap.parse_args()
    repeats = args.repeats or (1 if args.quick else 5)
    methods = [m for m in METHODS if m in args.methods.split(",")]
    if "pyastar2d" not in methods:
        methods.insert(0, "pyastar2d")
    log("building maps ...")
    maps = [("random 1000", random_map(1000, 1)), ("maze 1001", perfect_maze(1001, 1))]
    if not args.quick:
        maps.insert(1, ("random 2000", random_map(2000, 2)))
    rows, bounds = [], []
    for name, occ in maps:
        h, w = occ.shape
        r, b = bench_map(name, occ, (0, 0), (w - 1, h - 1), repeats, methods)
        rows += r
        bounds.append(b)
    pairs = bench_pairs(maps[0][1], 10 if args.quick else 25, methods)
    print(f"grid search, start/goal in opposite corners, medians of {repeats} "
          f"(ratio = time / pyastar2d time, same map, same repeat)")
    print_table(rows)
    print("pyastar2d charges a diagonal step 1 (like a straight one) and cuts corners: its paths "
          "are not octile-optimal (shorter than the no-corner-cutting optimum, as measured).")
    print("'lm' = heuristic='landmarks' (4 landmarks per map, built once; '(1st)' includes "
          "building them on a fresh map).")
    print("\ncells any A* must expand (g* + h < C*, scipy Dijkstra), corner to corner:")
    for name, must_ours, must_theirs in bounds:
        print(f"  {name:<12} octile, no corner cutting (ours): {must_ours:>9,}   "
              f"diagonal 1, corners cut, Chebyshev (pyastar2d's): {must_theirs:>9,}")
    print("\n" + pairs)
    print("\nwarm, 20 x 20 (median of 200):")
    print("\n".join(bench_small(200)))
    print("\nfresh process, warm numba cache:")
    print("\n".join(bench_fresh()))


if __name__ == "__main__":
    main()
