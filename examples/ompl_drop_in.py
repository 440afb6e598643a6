#!/usr/bin/env python
"""ImprovedAStar as a drop-in OMPL planner, in the style of OMPL's Python demos.

The same SE2 problem (a 1.2 m x 0.7 m rectangular robot in a 30 m x 20 m warehouse with
narrow doorways, python-fcl collision checking) is solved with RRT*, PRM and ImprovedAStar
through ``og.SimpleSetup``, and once more with ImprovedAStar "the hard way" (a problem
definition and the planner's own ``setup()`` and ``solve()``, as OMPL's
``RigidBodyPlanning.py`` does); each solution is then simplified by OMPL's path simplifier.
Prints a comparison table and draws one figure.

    python examples/ompl_drop_in.py --time 2 --plot out/ompl_drop_in.png
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import shapely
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


def make_problem():
    """A warehouse map (0.25 m cells), its FCL world and a rectangular robot footprint."""
    walls = [
        shapely.box(9.5, 0.0, 10.0, 8.0), shapely.box(9.5, 9.5, 10.0, 20.0),  # door at y 8-9.5
        shapely.box(19.5, 0.0, 20.0, 12.5), shapely.box(19.5, 14.0, 20.0, 20.0),
        shapely.box(3.0, 13.0, 7.0, 15.0), shapely.box(13.0, 3.0, 16.0, 6.0),  # shelves
        shapely.box(13.0, 12.0, 16.0, 17.0), shapely.box(23.0, 4.0, 27.0, 8.0),
    ]
    grid = GridMap.from_polygons(walls, 120, 80, resolution=0.25, name="warehouse")
    world = CollisionWorld.from_grid(grid)
    footprint = Footprint.rectangle(1.2, 0.7)
    return grid, world, footprint


def solve_with_simple_setup(si, planner, start, goal, solve_time: float):
    """OMPL's usual way: a SimpleSetup holds the problem and the planner."""
    ss = og.SimpleSetup(si)
    ss.setStartAndGoalStates(start, goal, 0.5)
    ss.setPlanner(planner)
    status = ss.solve(solve_time)
    return status, (og.PathGeometric(ss.getSolutionPath()) if ss.haveExactSolutionPath()
                    else None)


def solve_the_hard_way(si, planner, start, goal, solve_time: float):
    """OMPL's "hard way": a problem definition handed to the planner itself."""
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal, 0.5)
    planner.setProblemDefinition(pdef)
    planner.setup()
    status = planner.solve(solve_time)
    return status, (og.PathGeometric(pdef.getSolutionPath()) if pdef.hasExactSolution()
                    else None)


def plan(si, planner, start, goal, solve_time: float, simplify_time: float,
         hard_way: bool = False) -> dict:
    """Solve with one planner, simplify, and measure what the comparison prints."""
    solve = solve_the_hard_way if hard_way else solve_with_simple_setup
    t0 = time.perf_counter()
    status, raw = solve(si, planner, start, goal, solve_time)
    solve_s = time.perf_counter() - t0
    name = planner.getName() + (" (hard way)" if hard_way else "")
    row = {"planner": name, "status": status.asString(), "time": solve_s}
    if raw is None:
        return row
    simplified = og.PathGeometric(raw)
    simplifier = og.PathSimplifier(si)
    t0 = time.perf_counter()
    simplifier.simplify(simplified, simplify_time)
    row.update(
        simplify_time=time.perf_counter() - t0,
        raw_length=raw.length(),
        length=simplified.length(),
        xy_length=float(np.sum(np.hypot(*np.diff(path_to_array(simplified)[:, :2], axis=0).T))),
        states=simplified.getStateCount(),
        clearance=simplified.clearance(),
        valid=simplified.check(),
        path=path_to_array(simplified),
        raw_path=path_to_array(raw),
    )
    return row


def draw(grid, footprint, rows, filename: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 6.2))
    extent = (grid.origin[0], grid.origin[0] + grid.width * grid.resolution,
              grid.origin[1], grid.origin[1] + grid.height * grid.resolution)
    ax.imshow(grid.occupancy, origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=1.5)
    colours = {"RRTstar": "tab:orange", "PRM": "tab:green"}
    for row in rows:
        if "path" not in row:
            continue
        p = row["path"]
        colour = colours.get(row["planner"], "tab:blue")
        ax.plot(p[:, 0], p[:, 1], "-", color=colour, lw=2,
                label=f"{row['planner']}: {row['xy_length']:.1f} m")
        if row["planner"].startswith("ImprovedAStar"):
            raw = row["raw_path"]
            ax.plot(raw[:, 0], raw[:, 1], "--", color=colour, lw=1, label="ImprovedAStar raw")
            for x, y, yaw in p:
                outline = np.asarray(footprint.shape_at(x, y, yaw).exterior.coords)
                ax.plot(outline[:, 0], outline[:, 1], color=colour, lw=0.8, alpha=0.7)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Same SE2 problem, simplified solutions")
    if any("path" in row for row in rows):
        ax.legend(loc="upper left", fontsize=8)
    ax.set_aspect("equal")
    filename.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(filename, dpi=120, bbox_inches="tight")
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time", type=float, default=2.0, help="solve time per planner [s]")
    parser.add_argument("--simplify-time", type=float, default=0.5, help="simplifier time [s]")
    parser.add_argument("--plot", type=Path, default=Path("out/ompl_drop_in.png"))
    parser.add_argument("--seed", type=int, default=1, help="OMPL random seed (> 0)")
    parser.add_argument("--planners", nargs="+", choices=("rrtstar", "prm", "improved"),
                        default=["rrtstar", "prm", "improved"], help="which planners to compare")
    args = parser.parse_args(argv)

    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(args.seed)
    grid, world, footprint = make_problem()
    si = make_space_information(grid, lambda si: FCLValidityChecker(si, world, footprint))
    start = make_state(si, 2.0, 3.0, 0.0)
    goal = make_state(si, 28.0, 17.0, np.pi / 2)

    rrtstar = og.RRTstar(si)
    rrtstar.setRange(2.0)  # metres; the default (1/5 of the extent) wastes time on rewiring
    chosen = {"rrtstar": rrtstar, "prm": og.PRM(si), "improved": ImprovedAStar(si, k=2.0)}
    rows = [plan(si, chosen[name], start, goal, args.time, args.simplify_time)
            for name in args.planners]
    if "improved" in args.planners:
        rows.append(plan(si, ImprovedAStar(si, k=2.0), start, goal, args.time,
                         args.simplify_time, hard_way=True))

    print(f"{'planner':<58}{'status':<16}{'time s':>8}{'raw len':>9}{'len':>8}{'xy m':>7}"
          f"{'states':>7}{'clear m':>8}  valid")
    for r in rows:
        if "path" not in r:
            print(f"{r['planner']:<58}{r['status']:<16}{r['time']:>8.3f}")
            continue
        print(f"{r['planner']:<58}{r['status']:<16}{r['time']:>8.3f}{r['raw_length']:>9.2f}"
              f"{r['length']:>8.2f}{r['xy_length']:>7.2f}{r['states']:>7d}"
              f"{r['clearance']:>8.3f}  {r['valid']}")
    print("len: OMPL's SE2 path length (translation + 0.5 x rotation); xy m: translation only;"
          " clear m: mean FCL clearance of the path's states")
    draw(grid, footprint, rows, args.plot)
    print(f"figure: {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
