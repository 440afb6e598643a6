#!/usr/bin/env python
"""ImprovedAStar against OMPL's sampling planners on one problem (issue 4, Speed).

A random 20 % obstacle map (1000 x 1000 cells of 1 m), a circle robot (radius 0.4 m), the
FCL validity checker, an SE2 space, start and goal in opposite corners. In one run:

* ImprovedAStar's time to a solution, split into the precomputation (the lattice occupancy
  from FCL) and the solve, against RRTConnect's median time to its first solution;
* path lengths (translation, metres; no simplification) of ImprovedAStar against RRT* and
  PRM after 1 s and 10 s.

    python benchmarks/bench_ompl.py            # the full run (a few minutes)
    python benchmarks/bench_ompl.py --quick    # 300 x 300, shorter budgets

Targets (issue 4): faster than RRTConnect to a first solution, shorter than RRT* at 10 s.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from ompl import geometric as og
from ompl import util as ou

from improved_astar import (
    CollisionWorld,
    FCLValidityChecker,
    Footprint,
    GridMap,
    ImprovedAStar,
    make_space_information,
    path_to_array,
)
from improved_astar.ompl import make_state


def xy_length(path: og.PathGeometric) -> float:
    arr = path_to_array(path)
    return float(np.sum(np.hypot(*np.diff(arr[:, :2], axis=0).T))) if len(arr) > 1 else 0.0


def random_map(size: int, seed: int) -> GridMap:
    occ = np.random.default_rng(seed).random((size, size)) < 0.2
    occ[:4, :4] = False
    occ[-4:, -4:] = False
    return GridMap(occ, name=f"random20-{size}-seed{seed}")


def solve_once(si, planner, start, goal, budget: float):
    ss = og.SimpleSetup(si)
    ss.setStartAndGoalStates(start, goal, 0.5)
    ss.setPlanner(planner)
    t0 = time.perf_counter()
    ss.solve(budget)
    wall = time.perf_counter() - t0
    exact = ss.haveExactSolutionPath()
    path = og.PathGeometric(ss.getSolutionPath()) if exact else None
    return exact, wall, path


def median(values):
    return statistics.median(values) if values else float("nan")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="300 x 300 map, short budgets")
    parser.add_argument("--size", type=int, default=None, help="map side in cells")
    parser.add_argument("--runs", type=int, default=None, help="runs per planner")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--radius", type=float, default=0.4, help="robot radius [m]")
    args = parser.parse_args(argv)
    size = args.size or (300 if args.quick else 1000)
    runs = args.runs or 3
    budgets = (1.0, 3.0) if args.quick else (1.0, 10.0)
    rrtc_budget = 20.0 if args.quick else 60.0

    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(args.seed)
    grid = random_map(size, args.seed)
    t0 = time.perf_counter()
    world = CollisionWorld.from_grid(grid)
    world_s = time.perf_counter() - t0
    footprint = Footprint.circle(args.radius)
    si = make_space_information(grid, lambda si: FCLValidityChecker(si, world, footprint))
    start = make_state(si, 1.5, 1.5, 0.0)
    goal = make_state(si, size - 1.5, size - 1.5, 0.0)
    print(f"map {grid.name}: {size} x {size}, {grid.obstacle_ratio:.1%} obstacles, "
          f"circle r = {args.radius} m, SE2, FCL world of {world.size} boxes built in "
          f"{world_s:.2f} s (shared by all planners, not counted below)")
    print(f"runs per planner: {runs}; validity checking step "
          f"{si.getStateValidityCheckingResolution() * si.getStateSpace().getMaximumExtent():.3f}"
          " m")

    # Warm-up: the numba kernels compile (or load from cache) on first use.
    warm = random_map(20, 0)
    wsi = make_space_information(warm)
    solve_once(wsi, ImprovedAStar(wsi), make_state(wsi, 1.5, 1.5), make_state(wsi, 18.5, 18.5),
               5.0)

    # -- ImprovedAStar: precomputation and solve, fresh planner each run ------------------
    pre, sol, ours_len, ours_ok = [], [], [], 0
    for _ in range(runs):
        planner = ImprovedAStar(si, k=2.0)
        t0 = time.perf_counter()
        planner.precompute()
        pre.append(time.perf_counter() - t0)
        exact, wall, path = solve_once(si, planner, start, goal, 600.0)
        sol.append(wall)
        if exact:
            ours_ok += 1
            ours_len.append(xy_length(path))
            assert path.check()
    ours_total = [p + s for p, s in zip(pre, sol, strict=True)]
    print(f"\nImprovedAStar(k=2, 8 headings): solved {ours_ok}/{runs}; precompute "
          f"{pre[0]:.2f} s on the first run (distance field + FCL band), median "
          f"{median(pre):.2f} s (the distance field is cached per map); median solve "
          f"{median(sol):.2f} s; median total {median(ours_total):.2f} s, first run "
          f"{ours_total[0]:.2f} s; expansions {planner.stats.expansions}, repairs "
          f"{planner.stats.repairs}; length {median(ours_len):.1f} m")

    # -- RRTConnect: time to the first solution -----------------------------------------
    rrtc_t, rrtc_ok = [], 0
    for _ in range(runs):
        exact, wall, _path = solve_once(si, og.RRTConnect(si), start, goal, rrtc_budget)
        rrtc_ok += exact
        if exact:
            rrtc_t.append(wall)
    print(f"RRTConnect: solved {rrtc_ok}/{runs} within {rrtc_budget:.0f} s; median time to "
          f"first solution {median(rrtc_t):.2f} s (solved runs)")
    if rrtc_t:
        print(f"  ratio ImprovedAStar first-run total / RRTConnect median = "
              f"{ours_total[0] / median(rrtc_t):.3f} "
              f"(solve only: {median(sol) / median(rrtc_t):.3f})")
    else:
        print(f"  RRTConnect found no solution: ImprovedAStar's first-run total "
              f"{ours_total[0]:.2f} s is under 1/{rrtc_budget / ours_total[0]:.0f} of its budget")

    # -- RRT* and PRM: path length after fixed budgets ----------------------------------
    print("\npath length (m, translation, unsimplified), median over solved runs:")
    print(f"  {'planner':<12}{'budget s':>9}{'solved':>8}{'length':>9}{'ours/theirs':>13}")
    for name, make in (("RRTstar", og.RRTstar), ("PRM", og.PRM)):
        for budget in budgets:
            lengths = []
            for _ in range(runs):
                exact, _wall, path = solve_once(si, make(si), start, goal, budget)
                if exact:
                    lengths.append(xy_length(path))
            ratio = median(ours_len) / median(lengths) if lengths and ours_len else float("nan")
            print(f"  {name:<12}{budget:>9.0f}{len(lengths):>5}/{runs:<2}{median(lengths):>9.1f}"
                  f"{ratio:>13.3f}")
    print(f"  {'ImprovedAStar':<12}{'-':>9}{ours_ok:>5}/{runs:<2}{median(ours_len):>9.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
