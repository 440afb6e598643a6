"""Speed of the RK4 smoother against OMPL's ``PathSimplifier.smoothBSpline``, same run.

    .venv/bin/python benchmarks/bench_smoothing.py [--sizes 100 1000 10000] [--repeats N]

Paths: basic A* paths with about N waypoints (cell centres) through a serpentine map
(corridors three cells wide, a scattered obstacle every few cells to make the path weave),
built deterministically for each N. Every repeat runs, on copies of the same path:

* ``smoothBSpline``: ``og.PathSimplifier(si).smoothBSpline(path)`` (maxSteps 5), where ``si``
  is a RealVector(2) space information whose validity checker is the grid (a Python
  ``StateValidityChecker``, motions checked every quarter cell);
* ``RK4Smoother``: ``RK4Smoother(si, grid=grid).smooth(path)`` on the same ``si``: the same
  validity checker, called from its continuous check every 0.05 cells (five times finer), with
  repair and the clearance constraint (the defaults); this is the baseline comparison
  (target: <= 2x smoothBSpline);
* ``RK4Smoother paper``: the same with the ``paper`` preset (no clearance constraint): what
  the constraint costs;
* ``smooth_rk4 (exact grid)``: the library function on the same points with the exact
  segment-vs-grid check instead of the validity checker.

Prints median wall time per path, the ratio to smoothBSpline (median over repeats of the
per-repeat ratio), RK4 iterations, and the growth exponent between sizes
(log(t2/t1) / log(N2/N1); 1 = linear). Last, the first call of each smoother in a fresh
process (the numba cache is warm by then: this run compiled the kernel if it had to), for the
smallest size: the cost a one-shot command-line user sees on top of the steady state.
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

from improved_astar.maps import GridMap  # noqa: E402
from improved_astar.ompl import RK4Smoother, array_to_path, make_space_information  # noqa: E402
from improved_astar.search import plan  # noqa: E402
from improved_astar.smoothing import smooth_rk4  # noqa: E402


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def serpentine(n_waypoints: int, seed: int = 0) -> tuple[GridMap, tuple, tuple]:
    """A map whose start-goal A* path has about ``n_waypoints`` cells."""
    width = int(np.clip(round(math.sqrt(n_waypoints) * 2), 20, 200))
    legs = max(2, round(n_waypoints / width))
    height = 4 * legs + 1
    occ = np.zeros((height, width), bool)
    rng = np.random.default_rng(seed)
    for leg in range(1, legs):
        y = 4 * leg
        occ[y, :] = True
        gap = width - 1 if leg % 2 else 0  # alternate ends, so the path snakes
        occ[y, gap] = False
    # Scattered single obstacles on the middle row of each corridor (never blocking it).
    for leg in range(legs):
        y = 4 * leg + 2
        xs = np.arange(3, width - 3, 5) + rng.integers(-1, 2, size=len(range(3, width - 3, 5)))
        occ[y, np.clip(xs, 2, width - 3)] = True
    return GridMap(occ, name=f"serpentine{width}x{height}"), (0, 1), (
        (width - 1 if legs % 2 else 0), 4 * (legs - 1) + 1)


def median(xs):
    return statistics.median(xs)


def first_calls(n: int) -> None:
    """Child process: time the first smoothBSpline / RK4Smoother / smooth_rk4 call here."""
    from ompl import geometric as og

    grid, start, goal = serpentine(n)
    res = plan(grid, start, goal, method="astar")
    si = make_space_information(grid, kind="r2")
    pts = grid.to_world(res.path)
    out = []
    for name, run in (
        ("smoothBSpline", lambda: og.PathSimplifier(si).smoothBSpline(array_to_path(si, pts))),
        ("RK4Smoother", lambda: RK4Smoother(si, grid=grid).smooth(array_to_path(si, pts))),
        ("smooth_rk4 (exact grid)", lambda: smooth_rk4(res.path, grid)),
    ):
        t0 = time.perf_counter()
        run()
        out.append(f"{name} {1e3 * (time.perf_counter() - t0):.1f} ms")
    print(f"first call in a fresh process (warm numba cache), {len(pts)} waypoints: "
          + ", ".join(out))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--first-calls", type=int, metavar="N", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.first_calls:
        first_calls(args.first_calls)
        return 0
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    ou.RNG.setSeed(1)
    rows = []
    for n in args.sizes:
        grid, start, goal = serpentine(n)
        res = plan(grid, start, goal, method="astar")
        assert res.found, "benchmark map must be connected"
        si = make_space_information(grid, kind="r2")
        pts = grid.to_world(res.path)
        times = {"smoothBSpline": [], "RK4Smoother": [], "RK4Smoother paper": [],
                 "smooth_rk4 (exact grid)": []}
        ratios = {k: [] for k in times}
        iters = []
        smoother = RK4Smoother(si, grid=grid)
        paper = RK4Smoother(si, "paper", grid=grid)
        for rep in range(args.repeats):
            log(f"N={len(pts)} repeat {rep + 1}/{args.repeats}")
            path = array_to_path(si, pts)
            simplifier = og.PathSimplifier(si)
            t0 = time.perf_counter()
            simplifier.smoothBSpline(path)
            t_bs = time.perf_counter() - t0
            path = array_to_path(si, pts)
            t0 = time.perf_counter()
            smoother.smooth(path)
            t_rk = time.perf_counter() - t0
            assert smoother.last_report.valid and path.check()
            iters.append(smoother.last_report.iterations)
            path = array_to_path(si, pts)
            t0 = time.perf_counter()
            paper.smooth(path)
            t_paper = time.perf_counter() - t0
            assert paper.last_report.valid
            t0 = time.perf_counter()
            _, report = smooth_rk4(res.path, grid)
            t_ex = time.perf_counter() - t0
            assert report.valid
            for k, t in (("smoothBSpline", t_bs), ("RK4Smoother", t_rk),
                         ("RK4Smoother paper", t_paper), ("smooth_rk4 (exact grid)", t_ex)):
                times[k].append(t)
                ratios[k].append(t / t_bs)
        rows.append((len(pts), grid.name, {k: median(v) for k, v in times.items()},
                     {k: median(v) for k, v in ratios.items()}, int(median(iters))))

    names = ["smoothBSpline", "RK4Smoother", "RK4Smoother paper", "smooth_rk4 (exact grid)"]
    print(f"{'waypoints':>9}  {'map':<18}  " + "  ".join(f"{k:>24}" for k in names)
          + f"  {'RK4 iters':>9}")
    for n, name, med, ratio, it in rows:
        cells = [f"{1e3 * med[k]:9.1f} ms ({ratio[k]:5.2f}x)" for k in names]
        print(f"{n:>9}  {name:<18}  " + "  ".join(f"{c:>24}" for c in cells) + f"  {it:>9}")
    print("(times: median per path; (x): median ratio to smoothBSpline in the same repeat;"
          " target RK4Smoother <= 2x)")
    if len(rows) > 1:
        print("growth exponent d log(time) / d log(N) between consecutive sizes (1 = linear):")
        for (n1, _, m1, _, _), (n2, _, m2, _, _) in zip(rows[:-1], rows[1:], strict=True):
            exps = [math.log(m2[k] / m1[k]) / math.log(n2 / n1) for k in names]
            print(f"  {n1:>6} -> {n2:<6} " + "  ".join(f"{k}: {e:.2f}"
                                                     for k, e in zip(names, exps, strict=True)))
    sys.stdout.flush()
    subprocess.run([sys.executable, __file__, "--first-calls", str(min(args.sizes))], check=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
