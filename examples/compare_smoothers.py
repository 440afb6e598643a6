"""Compare path smoothers on the paper's four maps: one table.

For each map of ``examples/maps/paper.scen`` (single obstacle, narrow channel, random 20 %,
random 30 %), the basic A* and the improved A* path, each raw and after each smoother:

* ``rk4``: :func:`improved_astar.smooth_rk4` (paper eq. 6-9, default parameters);
* ``reduceVertices``, ``partialShortcutPath``, ``smoothBSpline``: OMPL's ``PathSimplifier``
  on a RealVector(2) space whose validity checker is the grid (point robot, checked every
  quarter cell, :func:`improved_astar.ompl_support.make_space_information`);
* ``reduceVertices+rk4``: both, through :func:`improved_astar.simplify_path`.

Columns (:mod:`improved_astar.metrics`): length (cells), inflection points (vertices that
turn; on a resampled smooth curve that is nearly every vertex), curvature sign changes (the
inflections of a curve: how often it switches between turning left and right, turns below
0.1 degree ignored), total turning (degrees), maximum discrete curvature (1/cell), minimum
clearance (cells, map border not counted), valid (exact continuous check against the closed
obstacle squares, :func:`improved_astar.path_is_free`) and time of the smoothing stage (ms).

Run: ``python examples/compare_smoothers.py [--maps DIR] [--seed N]``. OMPL's stages are
randomised; ``--seed`` fixes OMPL's RNG so runs repeat.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from improved_astar import load_map, load_scenarios, path_is_free, plan
from improved_astar.metrics import path_metrics
from improved_astar.ompl import array_to_path, make_space_information, path_to_array, simplify_path
from improved_astar.smoothing import smooth_rk4

MAPS = Path(__file__).resolve().parent / "maps"
SMOOTHERS = ("rk4", "reduceVertices", "partialShortcutPath", "smoothBSpline",
             "reduceVertices+rk4")


def smooth(name: str, path: np.ndarray, grid, si) -> tuple[np.ndarray, float]:
    """``path`` (map coordinates) after smoother ``name``; and the smoothing time (s)."""
    if name == "rk4":
        t0 = time.perf_counter()
        out, _ = smooth_rk4(path, grid)
        return out, time.perf_counter() - t0
    ompl_path = array_to_path(si, grid.to_world(path))
    stages = name.split("+")
    report = simplify_path(ompl_path, si, stages, grid=grid)
    return grid.to_map(path_to_array(ompl_path)[:, :2]), report.time_s


def rows_for_map(grid, start, goal) -> list[list[str]]:
    si = make_space_information(grid, kind="r2")
    rows = []
    for label, method in (("basic A*", "astar"), ("improved A*", "improved")):
        res = plan(grid, start, goal, method=method)
        if not res.found:
            rows.append([grid.name, label, "-", "no path"] + ["-"] * 8)
            continue
        variants = [("raw", res.path, res.time_s)]
        variants += [(name, *smooth(name, res.path, grid, si)) for name in SMOOTHERS]
        for name, path, seconds in variants:
            m = path_metrics(path, grid)
            rows.append([grid.name, label, name, f"{m['length']:.2f}",
                         str(m["inflection_points"]), str(m["curvature_sign_changes"]),
                         f"{m['total_turning_deg']:.0f}", f"{m['max_curvature']:.2f}",
                         f"{m['min_clearance']:.2f}", "yes" if path_is_free(path, grid) else "NO",
                         f"{1e3 * seconds:.1f}" if name != "raw" else f"({1e3 * seconds:.1f})"])
    return rows


def format_rows(rows: list[list[str]]) -> str:
    head = ["map", "path", "smoother", "length", "inflect", "sign chg", "turn[deg]",
            "max curv", "clearance", "valid", "time[ms]"]
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    fmt = "  ".join(f"{{:<{w}}}" if i < 3 else f"{{:>{w}}}" for i, w in enumerate(widths))
    lines = [fmt.format(*head), "-" * (sum(widths) + 2 * (len(widths) - 1))]
    last_map = None
    for r in rows:
        if last_map is not None and r[0] != last_map:
            lines.append("")
        last_map = r[0]
        lines.append(fmt.format(*r))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", type=Path, default=MAPS, help="folder with paper.scen")
    parser.add_argument("--seed", type=int, default=1, help="OMPL RNG seed (positive)")
    args = parser.parse_args(argv)
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    ou.RNG.setSeed(max(args.seed, 1))
    rows = []
    for sc in load_scenarios(args.maps / "paper.scen"):
        grid = load_map(args.maps / sc.map_name)
        rows += rows_for_map(grid, sc.start, sc.goal)
    print(format_rows(rows))
    print("\nraw time = the planner's search time; valid = exact check against the closed "
          "obstacle squares.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
