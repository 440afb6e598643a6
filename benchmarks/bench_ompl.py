#!/usr/bin/env python
"""ImprovedAStar against OMPL's own planners, each problem set up as an OMPL user would.

1. A user-built 10 m x 10 m SE2 world with a plain Python validity function (a 0.2 m disc
   among five boxes), fresh planners: time to the first exact solution against RRTConnect's,
   validity calls per solve beside RRTConnect's and RRT*'s, and the raw path length against
   RRT*'s after 1 s.
2. A 60 m x 40 m warehouse with 0.8 m doors and a 0.3 m disc robot, default settings.
3. (``--grid``) A random 20 % obstacle grid map with the FCL checker (a circle robot), where
   ImprovedAStar answers for the whole lattice at once.

Medians over the seeds; ratios against the baseline measured in the same run.

    python benchmarks/bench_ompl.py [--quick] [--grid]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
from ompl import base as ob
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


class UserWorld:
    """A disc among boxes in the user's own SE2 space, checked by a plain Python function
    that counts its calls (what an OMPL user writes without this library)."""

    def __init__(self, boxes, bounds, radius):
        self.boxes, self.bounds, self.radius, self.calls = boxes, bounds, radius, 0
        space = ob.SE2StateSpace()
        b = ob.RealVectorBounds(2)
        b.setLow(0, bounds[0])
        b.setLow(1, bounds[1])
        b.setHigh(0, bounds[2])
        b.setHigh(1, bounds[3])
        space.setBounds(b)
        self.ss = og.SimpleSetup(space)
        self.ss.setStateValidityChecker(self.valid)
        self.si = self.ss.getSpaceInformation()

    def valid(self, state) -> bool:
        self.calls += 1
        x, y = state.getX(), state.getY()
        x0, y0, x1, y1 = self.bounds
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return False
        return all(math.hypot(max(bx0 - x, 0.0, x - bx1), max(by0 - y, 0.0, y - by1))
                   > self.radius for bx0, by0, bx1, by1 in self.boxes)


ROOM = dict(boxes=[(2.0, 2.0, 3.0, 7.0), (5.0, 0.0, 5.5, 4.0), (5.0, 6.0, 5.5, 10.0),
                   (7.0, 3.0, 8.5, 4.0), (7.5, 6.5, 8.5, 8.5)],
            bounds=(0.0, 0.0, 10.0, 10.0), radius=0.2, start=(0.5, 5.0, 0.0),
            goal=(9.5, 5.0, 0.0))
WAREHOUSE = dict(boxes=[(19.8, 0.0, 20.2, 19.6), (19.8, 20.4, 20.2, 40.0),
                        (39.8, 0.0, 40.2, 9.6), (39.8, 10.4, 40.2, 40.0)],
                 bounds=(0.0, 0.0, 60.0, 40.0), radius=0.3, start=(5.0, 30.0, 0.0),
                 goal=(55.0, 5.0, 0.0))


def xy_length(path: og.PathGeometric) -> float:
    arr = path_to_array(path)
    return float(np.sum(np.hypot(*np.diff(arr[:, :2], axis=0).T))) if len(arr) > 1 else 0.0


def solve_user(problem, make, seed: int, budget: float) -> dict:
    """One fresh planner on a fresh copy of a user world."""
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)  # reseeding after the first draw logs an error, and works
    ou.RNG.setSeed(seed)
    ou.setLogLevel(level)
    world = UserWorld(problem["boxes"], problem["bounds"], problem["radius"])
    si = world.si
    world.ss.setStartAndGoalStates(make_state(si, *problem["start"]),
                                   make_state(si, *problem["goal"]))
    planner = make(si)
    world.ss.setPlanner(planner)
    t0 = time.perf_counter()
    world.ss.solve(budget)
    wall = time.perf_counter() - t0
    exact = world.ss.haveExactSolutionPath()
    path = world.ss.getSolutionPath() if exact else None
    return {"exact": exact, "time": wall, "calls": world.calls, "planner": planner,
            "length": xy_length(path) if exact else math.nan,
            "valid": bool(path.check()) if exact else False}


def med(rows, key):
    vals = [r[key] for r in rows if r["exact"] and math.isfinite(r[key])]
    return statistics.median(vals) if vals else math.nan


def user_world(seeds: int, rrtstar_budget: float) -> None:
    print("1. user-built 10 m SE2 world, plain Python validity function, 0.2 m disc robot")
    print(f"   medians over {seeds} seeds, fresh planners")
    rows = {
        "ImprovedAStar": [solve_user(ROOM, ImprovedAStar, s, 60.0) for s in range(1, seeds + 1)],
        "RRTConnect": [solve_user(ROOM, og.RRTConnect, s, 60.0) for s in range(1, seeds + 1)],
        f"RRTstar {rrtstar_budget:g} s": [solve_user(ROOM, og.RRTstar, s, rrtstar_budget)
                                           for s in range(1, seeds + 1)],
    }
    base = med(rows["RRTConnect"], "time")
    star = med(rows[f"RRTstar {rrtstar_budget:g} s"], "length")
    print(f"   {'planner':<16}{'solved':>8}{'time ms':>10}{'/RRTConnect':>13}"
          f"{'calls':>9}{'length m':>10}{'/RRTstar':>10}")
    for name, rs in rows.items():
        solved = sum(r["exact"] for r in rs)
        t = med(rs, "time")
        calls = statistics.median(r["calls"] for r in rs)
        length = med(rs, "length")
        print(f"   {name:<16}{solved:>5}/{len(rs):<2}{1e3 * t:>10.2f}{t / base:>13.1f}"
              f"{calls:>9.0f}{length:>10.2f}{length / star:>10.3f}")
    st = rows["ImprovedAStar"][0]["planner"].stats
    print(f"   ImprovedAStar (seed 1): resolution {st.levels[0]:.3f} m, {st.expansions} "
          f"expansions, {st.state_checks} state checks (the search's and the dense path "
          f"check's), {st.motion_checks} checkMotion calls")


def warehouse(seeds: int) -> None:
    print("\n2. 60 x 40 m warehouse, 0.8 m doors, 0.3 m disc robot, default settings")
    ours = [solve_user(WAREHOUSE, ImprovedAStar, s, 60.0) for s in range(1, seeds + 1)]
    rrtc = [solve_user(WAREHOUSE, og.RRTConnect, s, 60.0) for s in range(1, seeds + 1)]
    levels = ours[0]["planner"].stats.levels
    print(f"   ImprovedAStar: exact {sum(r['exact'] for r in ours)}/{len(ours)}, median "
          f"{med(ours, 'time'):.3f} s, {statistics.median(r['calls'] for r in ours):.0f} "
          f"validity calls, resolutions {', '.join(f'{v:.3g}' for v in levels)} m")
    print(f"   RRTConnect:    exact {sum(r['exact'] for r in rrtc)}/{len(rrtc)}, median "
          f"{med(rrtc, 'time'):.3f} s, {statistics.median(r['calls'] for r in rrtc):.0f} "
          "validity calls")


def grid_world(size: int, seeds: int) -> None:
    print(f"\n3. random 20 % grid map {size} x {size} (1 m cells), FCL circle robot "
          "r = 0.4 m, SE2")
    occ = np.random.default_rng(1).random((size, size)) < 0.2
    occ[:4, :4] = occ[-4:, -4:] = False
    grid = GridMap(occ)
    world = CollisionWorld.from_grid(grid)
    si = make_space_information(grid, lambda si: FCLValidityChecker(si, world,
                                                                    Footprint.circle(0.4)))
    start, goal = make_state(si, 1.5, 1.5, 0.0), make_state(si, size - 1.5, size - 1.5, 0.0)

    def solve(make, budget):
        ss = og.SimpleSetup(si)
        ss.setStartAndGoalStates(start, goal, 0.5)
        ss.setPlanner(make(si))
        t0 = time.perf_counter()
        ss.solve(budget)
        return ss.haveExactSolutionPath(), time.perf_counter() - t0, (
            xy_length(ss.getSolutionPath()) if ss.haveExactSolutionPath() else math.nan)

    ours = [solve(ImprovedAStar, 600.0) for _ in range(seeds)]
    rrtc = [solve(og.RRTConnect, 60.0) for _ in range(seeds)]
    rrts = [solve(og.RRTstar, 10.0) for _ in range(seeds)]

    def m(rs, i):
        vals = [r[i] for r in rs if r[0]]
        return statistics.median(vals) if vals else math.nan

    print(f"   ImprovedAStar: exact {sum(r[0] for r in ours)}/{seeds}, {m(ours, 1):.2f} s, "
          f"{m(ours, 2):.1f} m")
    print(f"   RRTConnect:    exact {sum(r[0] for r in rrtc)}/{seeds}, {m(rrtc, 1):.2f} s, "
          f"{m(rrtc, 2):.1f} m; ImprovedAStar / RRTConnect time {m(ours, 1) / m(rrtc, 1):.2f}")
    print(f"   RRTstar 10 s:  exact {sum(r[0] for r in rrts)}/{seeds}, {m(rrts, 2):.1f} m; "
          f"ImprovedAStar / RRTstar length {m(ours, 2) / m(rrts, 2):.3f}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer seeds, shorter budgets")
    parser.add_argument("--grid", action="store_true", help="also the FCL grid map (minutes)")
    args = parser.parse_args(argv)
    ou.setLogLevel(ou.LOG_ERROR)
    seeds = 3 if args.quick else 9
    solve_user(ROOM, ImprovedAStar, 1, 60.0)  # warm-up: numba loads its compiled kernels
    user_world(seeds, 1.0)
    warehouse(3 if args.quick else 5)
    if args.grid:
        grid_world(300 if args.quick else 1000, 3)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
