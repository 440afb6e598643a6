"""Grid search speed against nano-astar (a C++ A* solving our basic problem), same run.

    .venv/bin/python benchmarks/bench_search.py [--quick] [--repeats N]

The baseline is nano-astar (``nano_astar.astar(grid, (row, col), (row, col),
heuristic="octile", diagonal=True)``): 8-connected, diagonal steps cost sqrt(2), no corner
cutting, a 4-ary heap; exactly the problem basic A* solves. pyastar2d (a C++ A* with diagonal
cost 1 that cuts corners, an easier problem) stays as a second reference column.

Maps (built deterministically): random 20 % obstacles 1000 x 1000 and 2000 x 2000 (corner
cells freed, corner-to-corner connectivity checked) and a 1001 x 1001 perfect maze; start and
goal in opposite corners. For every map and repeat each method runs once on the same map, in
turn; the table shows median wall time of the whole call (the C++ baselines' Python wrappers
and our ``plan`` validation included) and the median over repeats of time / nano-astar's time
(and of time / pyastar2d's time) in the same repeat.

``plan`` caches the padded free mask per map (and the landmarks, once asked for), and basic
A* (jump point search; its expansions are jump points) and paper mode keep their scratch
arrays between calls.
``astar (cold)`` times a query on a fresh GridMap object with the scratch arrays released
first (padding, allocation and first-touch page faults included: a first query in a
process), ``astar (1st)`` a fresh GridMap with warm scratch (a new map in a running
process), every other row a repeat query on the same map. ``lm`` rows use
``heuristic="landmarks"``: ``astar lm (1st)`` on a fresh GridMap, so building the landmarks is
timed; the other ``lm`` rows reuse the map's landmarks. ``e=1.5`` / ``e=1.1`` rows are exact
mode with ``epsilon`` (weighted A*: J at most epsilon times the optimum). ``anytime first``
times :func:`plan_anytime` (k = 2, its default first bound) to its first solution, ``anytime
1.1`` until a round proves a bound of at most 1.1. ``floor 1.1`` is what any proof of that
bound with exact mode's heuristic must do: A* over the lattice until its lowest f reaches
J* / 1.1 (J* computed untimed beforehand; expansions forward and backward).

Consistency check (the script exits with status 1 if it fails): on every map, and on every
random start/goal pair, nano-astar's cost equals basic A*'s (``plan(..., method="astar").cost``)
to 1e-9, and on every map both equal the octile optimum under the no-corner-cutting rule (the
MovingAI rule), computed independently by scipy's Dijkstra. "opt?" compares each returned path
length with that optimum: pyastar2d charges a diagonal step like a straight one, so its paths
are not octile-optimal; exact mode minimises length + turn penalties, paper mode minimises
nothing exactly: their lengths are shown as excess over the optimum.

Then issue 11's table (median ratio to nano-astar per map, with the goals), and per method and
map the expansions and the peak memory of one call, measured in a fresh subprocess per
(method, map) as the increase of the peak resident set size (``getrusage`` ``ru_maxrss``; the
peak is reset through ``/proc/self/clear_refs`` where the kernel allows it) from just before
the call to just after it, with the map loaded, the GridMap built and the kernels loaded (by a
call on a 20 x 20 map) beforehand. Resident memory counts the C++ baselines' allocations, which
``tracemalloc`` does not see.

Below: the number of cells every A* with a consistent heuristic must expand (g* + h < C*,
from scipy distances) for our problem and for pyastar2d's, median ratios over random
start/goal pairs on the 1000 x 1000 map, warm times on 20 x 20 maps and the first ``plan``
call in a fresh process whose numba cache is warm.

Targets (issue 11, ratio to nano-astar, every map): basic A* <= 0.6, paper mode <= 1.0,
exact mode k = 2 <= 3.0; on the random 1000 x 1000 map, anytime exact mode's first solution
<= 1.0 and a bound <= 1.1 <= 2.0.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nano_astar
import numpy as np
import pyastar2d
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

from improved_astar.maps import GridMap  # noqa: E402
from improved_astar.search import plan, plan_anytime  # noqa: E402
from improved_astar.search.options import Method, Mode, SearchOptions  # noqa: E402
from improved_astar.search.plan import exact_search  # noqa: E402
from improved_astar.search.scratch import release_scratch  # noqa: E402

BASE = "nano-astar"  # every ratio is time / this method's time (same map, same repeat)
REFERENCE = "pyastar2d"  # a second reference column
# issue 11's table: row label, method, goal (ratio to nano-astar; None: no goal) and the maps
# the goal is for (None: every map)
ISSUE_ROWS = [
    ("basic A* (JPS)", "astar", 0.6, None),
    ("paper mode, k = 2", "paper k=2", 1.0, None),
    ("exact mode, k = 2, 8 headings", "exact k=2", 3.0, None),
    ("exact mode, k = 2, epsilon = 1.5", "exact k=2 e=1.5", None, None),
    ("exact mode, k = 2, epsilon = 1.1", "exact k=2 e=1.1", None, None),
    ("anytime exact: first solution", "anytime first", 1.0, ("random 1000",)),
    ("anytime exact: bound <= 1.1", "anytime 1.1", 2.0, ("random 1000",)),
    ("  floor: A* to lowest f >= J*/1.1", "floor 1.1", None, None),
]
TARGETS = {m: (goal, where) for _, m, goal, where in ISSUE_ROWS if goal is not None}
# peak memory is measured for these (the anytime rows hold what exact mode holds)
MEMORY_ROWS = [m for _, m, _, _ in ISSUE_ROWS if not m.startswith(("anytime", "floor"))]
COST_TOL = 1e-9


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
def run_nano(occ, start, goal, _grid):
    grid = occ.view(np.uint8)  # bool -> uint8 without a copy: nano-astar's zero-copy input
    t0 = time.perf_counter()
    path, cost = nano_astar.astar(grid, (start[1], start[0]), (goal[1], goal[0]),
                                  heuristic="octile", diagonal=True)
    t = time.perf_counter() - t0
    return t, path_length(path), None, float(cost)


def nano_closed(occ, start, goal):
    """Cells nano-astar closes (its exploration history; an untimed call)."""
    return len(nano_astar.astar(occ.view(np.uint8), (start[1], start[0]), (goal[1], goal[0]),
                                heuristic="octile", diagonal=True, return_history=True)[2])


_WEIGHTS: list = [None, None]  # (occ, pyastar2d weights) of the last map


def pyastar_weights(occ):
    """pyastar2d's input (float32 cell costs, inf = obstacle), built once per map, untimed."""
    if _WEIGHTS[0] is not occ:
        _WEIGHTS[:] = occ, np.where(occ, np.inf, 1.0).astype(np.float32)
    return _WEIGHTS[1]


def run_pyastar(occ, start, goal, _grid):
    weights = pyastar_weights(occ)
    t0 = time.perf_counter()
    path = pyastar2d.astar_path(weights, (start[1], start[0]), (goal[1], goal[0]),
                                allow_diagonal=True)
    t = time.perf_counter() - t0
    return t, path_length(path), None, None


def path_length(path) -> float:
    return float(np.linalg.norm(np.diff(np.asarray(path, float), axis=0), axis=1).sum())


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
    release_scratch()
    return ours(method="astar")(occ, start, goal, GridMap(occ))


def run_first_landmarks(occ, start, goal, _grid):
    # a fresh map: the landmarks are built inside the timed call
    return ours(method="astar", heuristic="landmarks")(occ, start, goal, GridMap(occ))


def anytime_until(bound: float):
    """plan_anytime (its default first bound, k = 2) until a round proves ``bound``; the
    result is that round's best path, expansions count every round's."""
    def run(_occ, start, goal, grid):
        t0 = time.perf_counter()
        for sol in plan_anytime(grid, start, goal, k=2.0):
            if sol.bound <= bound:
                break
        t = time.perf_counter() - t0
        return t, sol.result.length, sol.expansions, sol.result.cost
    return run


_OPTIMUM: dict = {}  # (id(occ), start, goal) -> exact mode's optimal J, computed untimed


def run_floor(occ, start, goal, grid, bound=1.1):
    """What any search must do to prove ``bound`` with exact mode's heuristic: A* over the
    lattice (exact distances, one chunk of 2,000 expansions at a time) until its lowest f
    reaches J* / bound; J* is computed untimed beforehand. Expansions: forward + backward."""
    key = (id(occ), start, goal)
    if key not in _OPTIMUM:
        _OPTIMUM[key] = plan(grid, start, goal, method="improved", mode="exact", k=2.0).cost
    threshold = _OPTIMUM[key] / bound
    opts = SearchOptions(Method.IMPROVED, 2.0, Mode.EXACT)
    t0 = time.perf_counter()
    search = exact_search(grid, start, goal, opts)
    while search.lowest_f < threshold and search.run(max_expansions=2000) == "running":
        pass
    t = time.perf_counter() - t0
    return t, math.nan, search.expansions + search.backward_expansions, threshold


METHODS = {
    BASE: run_nano,
    REFERENCE: run_pyastar,
    "astar (cold)": run_cold_astar,
    "astar (1st)": run_first_astar,
    "astar": ours(method="astar"),
    "astar lm (1st)": run_first_landmarks,
    "astar lm": ours(method="astar", heuristic="landmarks"),
    "paper k=2": ours(method="improved", mode="paper", k=2.0),
    "paper k=2 lm": ours(method="improved", mode="paper", k=2.0, heuristic="landmarks"),
    "exact k=2": ours(method="improved", mode="exact", k=2.0),
    "exact k=2 e=1.5": ours(method="improved", mode="exact", k=2.0, epsilon=1.5),
    "exact k=2 e=1.1": ours(method="improved", mode="exact", k=2.0, epsilon=1.1),
    "theta*": ours(method="theta*"),
    "anytime first": anytime_until(math.inf),
    "anytime 1.1": anytime_until(1.1),
    "floor 1.1": run_floor,
}


def check_costs(name, nano_cost, astar_cost, opt=None):
    """One line of the consistency check: nano-astar's cost = basic A*'s (= the optimum)."""
    ok = abs(nano_cost - astar_cost) <= COST_TOL
    line = (f"  {name:<22} nano-astar {nano_cost:.9f}  basic A* {astar_cost:.9f}  "
            f"diff {nano_cost - astar_cost:+.1e}")
    if opt is not None:
        ok &= abs(nano_cost - opt) <= COST_TOL and abs(astar_cost - opt) <= COST_TOL
        line += f"  scipy optimum {opt:.9f}"
    return ok, line + ("  ok" if ok else "  FAIL")


def bench_map(name, occ, start, goal, repeats, methods):
    log(f"[{name}] octile optimum and A*'s lower bounds (scipy Dijkstra) ...")
    opt, must_ours, must_theirs = optimum_and_must_expand(occ, start, goal)
    grid = GridMap(occ, name=name)
    # warm the per-map caches for the repeat rows; this call's cost enters the check
    astar_cost = plan(grid, start, goal, method="astar").cost
    if any("lm" in m for m in methods):
        plan(grid, start, goal, method="astar", heuristic="landmarks")
    times = {m: [] for m in methods}
    ratios = {m: [] for m in methods}
    ref_ratios = {m: [] for m in methods}
    info = {}
    for rep in range(repeats):
        log(f"[{name}] repeat {rep + 1}/{repeats}")
        for m in methods:  # BASE first
            t, length, exp, cost = METHODS[m](occ, start, goal, grid)
            times[m].append(t)
            info[m] = (length, exp, cost)
        for m in methods:
            ratios[m].append(times[m][-1] / times[BASE][-1])
            if REFERENCE in times:
                ref_ratios[m].append(times[m][-1] / times[REFERENCE][-1])
    info[BASE] = (info[BASE][0], nano_closed(occ, start, goal), info[BASE][2])
    check = check_costs(name, info[BASE][2], astar_cost, opt)
    j_exact = info["exact k=2"][2] if "exact k=2" in info else None
    rows = []
    for m in methods:
        length, exp, cost = info[m]
        if m == "theta*":
            opt_s = f"any-angle ({length / opt - 1:+.2%})"
        elif abs(length - opt) < 1e-6:
            opt_s = "yes"
        else:
            opt_s = f"no ({length / opt - 1:+.2%})"
        if m == "floor 1.1":
            opt_s = f"(J*/1.1 = {cost:.2f})"
        elif m.startswith(("exact", "anytime")):
            opt_s += f", J={cost:.2f}"
            if m != "exact k=2" and j_exact is not None:
                opt_s += f" ({cost / j_exact:.3f} x exact's)"
        target, where = TARGETS.get(m, (None, None))
        if where is not None and name not in where:
            target = None
        ratio = statistics.median(ratios[m])
        ok = "" if target is None else ("  ok" if ratio <= target else f"  MISS (<= {target})")
        ref = statistics.median(ref_ratios[m]) if ref_ratios[m] else None
        rows.append((name, m, statistics.median(times[m]) * 1e3, ratio, ref, exp, length,
                     opt_s, ok))
    return rows, (name, must_ours, must_theirs), check


def print_table(rows):
    print(f"{'map':<12} {'method':<16} {'median ms':>10} {'/ nano':>7} {'/ pyastar2d':>11} "
          f"{'expansions':>11} {'length':>9}  opt? / target")
    for name, m, ms, ratio, ref, exp, length, opt_s, ok in rows:
        exp_s = "-" if exp is None else f"{exp:,}"
        ref_s = "-" if ref is None else f"{ref:.2f}"
        print(f"{name:<12} {m:<16} {ms:>10.2f} {ratio:>7.2f} {ref_s:>11} {exp_s:>11} "
              f"{length:>9.2f}  {opt_s}{ok}")


def print_issue_table(rows, memory, map_names, reset):
    """Issue 11's table (median ratio to nano-astar, goal), then expansions and peak memory."""
    ratio = {(name, m): r for name, m, _ms, r, *_ in rows}
    expansions = {(name, m): exp for name, m, _ms, _r, _ref, exp, *_ in rows}
    head = "".join(f" {n:>12}" for n in map_names)
    print(f"\nissue 11: median ratio to nano-astar (same run, same map, interleaved)\n"
          f"{'method':<34}{head} {'goal':>8}")
    for label, m, goal, where in ISSUE_ROWS:
        if (map_names[0], m) not in ratio:
            continue
        cells = "".join(f" {ratio[n, m]:>12.2f}" for n in map_names)
        verdict = ""
        if goal is not None:
            judged = [n for n in map_names if where is None or n in where]
            verdict = "  met" if all(ratio[n, m] <= goal for n in judged) else "  missed"
            if where is not None:
                verdict += f" ({', '.join(where)})"
        print(f"{label:<34}{cells} {'-' if goal is None else f'<= {goal}':>8}{verdict}")
    head = "".join(f" {n + ' exp.':>17} {'MB':>7}" for n in map_names)
    print(f"\nexpansions and peak memory of one call per method and map\n{'method':<34}{head}")
    for label, m in [("nano-astar (closed cells)", BASE), ("pyastar2d", REFERENCE)] + \
            [(label, m) for label, m, _, _ in ISSUE_ROWS if m in MEMORY_ROWS]:
        if (map_names[0], m) not in ratio:
            continue
        cells = ""
        for n in map_names:
            exp = expansions[n, m]
            mb = memory.get((n, m))
            cells += f" {'-' if exp is None else f'{exp:,}':>17} "
            cells += f"{'-' if mb is None else f'{mb:.1f}':>7}"
        print(f"{label:<34}{cells}")
    print("expansions: nodes closed (basic A*: jump points; exact mode: lattice states, the "
          "backward distance search excluded; nano-astar: cells closed, from its history).")
    print(f"peak memory (MB): {MEMORY_LEGEND.format(reset=reset)}")


# -- peak memory: one call in a fresh process per (method, map) ---------------------------------
MEMORY_LEGEND = (
    "increase of the peak resident set size (VmHWM of /proc/self/status{reset}) over one "
    "call, in a fresh subprocess per (method, map); the map loaded from .npy, the GridMap "
    "built, pyastar2d's weights built and the kernels loaded (a 20 x 20 call) before the "
    "'before' reading, so the first call on the map (padding, basic A*'s scratch) is counted. "
    "Resident memory counts the C++ baselines' allocations too (tracemalloc would not); "
    "getrusage's ru_maxrss is not used: in a child started from a large process it reports "
    "the parent's size at the exec.")

MEMORY_CHILD = r"""
import gc, json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
from bench_search import METHODS, GridMap, pyastar_weights, random_map
def peak_kib():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmHWM:"))
method, path = sys.argv[2], sys.argv[3]
run = METHODS[method]
small = random_map(20, 7)
run(small, (0, 0), (19, 19), GridMap(small))  # load the kernels (numba cache)
occ = np.load(path)
h, w = occ.shape
grid = GridMap(occ)
pyastar_weights(occ)
gc.collect()
try:  # reset the peak to the current resident size (Linux >= 4.0)
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    reset = True
except OSError:
    reset = False
before = peak_kib()
run(occ, (0, 0), (w - 1, h - 1), grid)
print(json.dumps({"kib": peak_kib() - before, "reset": reset}))
"""


def peak_memory(maps, methods):
    """{(map name, method): MB} and whether the peak could be reset, one child per pair."""
    out, resets = {}, set()
    with tempfile.TemporaryDirectory() as tmp:
        for name, occ in maps:
            path = Path(tmp) / "map.npy"
            np.save(path, occ)
            for m in methods:
                log(f"[memory] {name}: {m}")
                res = json.loads(subprocess.run(
                    [sys.executable, "-c", MEMORY_CHILD, str(Path(__file__).parent), m,
                     str(path)], check=True, capture_output=True, text=True).stdout)
                out[name, m] = res["kib"] / 1024
                resets.add(res["reset"])
    reset = ", peak reset through /proc/self/clear_refs" if resets == {True} else \
        ", the peak not reset: a lower bound"
    return out, reset


def bench_pairs(occ, count, methods):
    """Median time ratios to nano-astar over ``count`` random free start/goal pairs (seeded)
    on one map, each method once per pair, landmarks already built; and the cost check
    (nano-astar against basic A*) on every pair."""
    grid = GridMap(occ, name="pairs")
    free = np.argwhere(~occ)
    rng = np.random.default_rng(5)
    chosen = [m for m in methods if m not in ("astar (cold)", "astar (1st)", "astar lm (1st)")
              and not m.startswith(("anytime", "floor"))]  # corner to corner only
    ratios = {m: [] for m in chosen}
    checks = []
    plan(grid, (0, 0), (0, 0), method="astar", heuristic="landmarks")
    log(f"[pairs] {count} random start/goal pairs ...")
    for i in range(count):
        while True:
            (sy, sx), (gy, gx) = free[rng.integers(len(free))], free[rng.integers(len(free))]
            start, goal = (int(sx), int(sy)), (int(gx), int(gy))
            basic = plan(grid, start, goal, method="astar")
            if basic.found:
                break
        times = {}
        for m in chosen:  # BASE first
            times[m], _length, _exp, cost = METHODS[m](occ, start, goal, grid)
            if m == BASE:
                checks.append(check_costs(f"pair {i + 1} {start}->{goal}", cost, basic.cost))
        for m in chosen:
            ratios[m].append(times[m] / times[BASE])
    h, w = occ.shape
    lines = [f"random start/goal pairs on the random {w} x {h} map: median ratio over "
             f"{count} pairs (time / nano-astar time, same pair)"]
    lines += [f"  {m:<16} {statistics.median(r):7.2f}" for m, r in ratios.items() if m != BASE]
    return "\n".join(lines), checks


# -- small maps and the fresh process -------------------------------------------------------
SMALL_METHODS = {
    "astar": dict(method="astar"),
    "paper k=2": dict(method="improved", mode="paper", k=2.0),
    "exact k=2": dict(method="improved", mode="exact", k=2.0),
    "theta*": dict(method="theta*"),
}


def small_maps():
    """The paper's four 20 x 20 maps shipped in examples/maps (paper.scen: start, goal)."""
    from improved_astar.maps import load_map, load_scenarios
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
    env = dict(os.environ, PYTHONPATH=str(REPO / "src"))
    subprocess.run(cmd, check=True, capture_output=True, env=env)  # warm the numba cache
    out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True,
                                    env=env).stdout)
    lines = [f"  import improved_astar.search: {out.pop('import_s') * 1e3:.0f} ms"]
    lines += [f"  first plan() {m:<10} {t * 1e3:8.1f} ms" for m, t in out.items()]
    return lines


def main() -> None:
    t_start = time.perf_counter()
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="1000 x 1000 and maze only, 1 repeat")
    ap.add_argument("--repeats", type=int, default=None)
    ap.add_argument("--methods", default=",".join(METHODS),
                    help="comma-separated subset of: " + ", ".join(METHODS))
    args = ap.parse_args()
    repeats = args.repeats or (1 if args.quick else 5)
    methods = [m for m in METHODS if m in args.methods.split(",") and m != BASE]
    methods.insert(0, BASE)  # the baseline runs first in every repeat
    log("building maps ...")
    maps = [("random 1000", random_map(1000, 1)), ("maze 1001", perfect_maze(1001, 1))]
    if not args.quick:
        maps.insert(1, ("random 2000", random_map(2000, 2)))
    rows, bounds, checks = [], [], []
    for name, occ in maps:
        h, w = occ.shape
        r, b, c = bench_map(name, occ, (0, 0), (w - 1, h - 1), repeats, methods)
        rows += r
        bounds.append(b)
        checks.append(c)
    pairs, pair_checks = bench_pairs(maps[0][1], 10 if args.quick else 25, methods)
    memory_methods = [m for m in [BASE, REFERENCE] + MEMORY_ROWS if m in methods]
    memory, reset = peak_memory(maps, memory_methods)
    print(f"grid search, start/goal in opposite corners, medians of {repeats} "
          f"(ratio = time / {BASE} time, same map, same repeat; also / {REFERENCE} time)")
    print_table(rows)
    print("pyastar2d charges a diagonal step 1 (like a straight one) and cuts corners: its paths "
          "are not octile-optimal (shorter than the no-corner-cutting optimum, as measured).")
    print("'lm' = heuristic='landmarks' (4 landmarks per map, built once; '(1st)' includes "
          "building them on a fresh map).")
    checks += pair_checks
    passed = all(ok for ok, _ in checks)
    print(f"\nconsistency check (tolerance {COST_TOL:g}): nano-astar's cost = basic A*'s = the "
          f"scipy Dijkstra octile optimum (corner to corner); nano-astar = basic A* on "
          f"{len(pair_checks)} random pairs: {'PASSED' if passed else 'FAILED'}")
    print("\n".join(line for ok, line in checks[:len(maps)]))
    failed = [line for ok, line in pair_checks if not ok]
    print("\n".join(failed) if failed else f"  all {len(pair_checks)} pairs ok")
    print_issue_table(rows, memory, [name for name, _ in maps], reset)
    print("\ncells any A* must expand (g* + h < C*, scipy Dijkstra), corner to corner:")
    for name, must_ours, must_theirs in bounds:
        print(f"  {name:<12} octile, no corner cutting (ours, nano-astar's): {must_ours:>9,}   "
              f"diagonal 1, corners cut, Chebyshev (pyastar2d's): {must_theirs:>9,}")
    print("\n" + pairs)
    print("\nwarm, 20 x 20 (median of 200):")
    print("\n".join(bench_small(200)))
    print("\nfresh process, warm numba cache:")
    print("\n".join(bench_fresh()))
    print(f"\nrun time {time.perf_counter() - t_start:.0f} s; {os.cpu_count()} CPUs, load "
          f"average {os.getloadavg()[0]:.2f} at the end")
    if not passed:
        sys.exit("consistency check FAILED: nano-astar and basic A* disagree on a cost")


if __name__ == "__main__":
    main()
