"""The ``improved-astar`` console script.

Subcommands: ``plan`` (one problem on a map file), ``demo`` (the paper's four maps, basic vs
improved A*), ``bench`` (comparative sweeps in OMPL's benchmark format), ``reproduce``
(the paper's experiments) and ``pareto`` (the turns-length front of every search). Errors
print one line to stderr and exit with status 2; no tracebacks.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from .errors import ImprovedAStarError
from .maps import GridMap, load_map, load_scenarios
from .metrics import METRICS, Metric, path_metrics
from .search.anytime import AnytimeSolution, plan_anytime
from .search.options import (
    DEFAULT_ANYTIME_EPSILON,
    DEFAULT_EPSILON,
    DEFAULT_K,
    Diagonal,
    Heuristic,
    Method,
    Mode,
    SearchOptions,
)
from .search.plan import PlanResult, plan

PROG = "improved-astar"


class CLIError(ImprovedAStarError):
    """An error worth one line to the user."""


def _label(method: str, mode: str, k: float, epsilon: float = DEFAULT_EPSILON) -> str:
    if method == "improved":
        bound = f", epsilon={epsilon:g}" if mode == "exact" and epsilon != DEFAULT_EPSILON else ""
        return f"improved ({mode}, k={k:g}{bound})"
    if method == "improved-theta*":
        return f"improved Theta* (k={k:g})"
    if method == "improved-visibility":
        return f"improved visibility (k={k:g})"
    return {"astar": "basic A*", "textbook": "textbook A*", "theta*": "Theta*"}.get(method, method)


def _run_methods(grid: GridMap, start, goal, args) -> tuple[list[tuple[str, PlanResult]],
                                                              list[AnytimeSolution]]:
    """Each method's ``(label, result)``, and the rounds of an anytime exact mode."""
    out: list[tuple[str, PlanResult]] = []
    rounds: list[AnytimeSolution] = []
    for method in args.method:
        if method == "improved" and args.mode == "exact" and args.anytime is not None:
            if not args.anytime >= 0:  # (NaN too)
                raise CLIError(f"--anytime must be seconds >= 0, got {args.anytime:g}")
            first = (args.epsilon if args.epsilon != DEFAULT_EPSILON
                     else DEFAULT_ANYTIME_EPSILON)
            rounds = list(plan_anytime(grid, start, goal, k=args.k, diagonal=args.diagonal,
                                       epsilon=first, seconds=args.anytime))
            if rounds:  # the best path, with the work of every round
                last = rounds[-1]
                r = replace(last.result, expansions=last.expansions, time_s=last.elapsed_s)
            else:
                r = PlanResult.none(Method.IMPROVED.value, Mode.EXACT.value, args.k)
            bound = f"bound {rounds[-1].bound:g}" if rounds else "no path in time"
            out.append((f"improved (exact, k={args.k:g}, anytime {args.anytime:g} s: {bound})",
                        r))
            continue
        r = plan(grid, start, goal, method=method, k=args.k, mode=args.mode,
                 diagonal=args.diagonal, heuristic=args.heuristic, epsilon=args.epsilon)
        out.append((_label(method, args.mode, args.k, args.epsilon), r))
    return out, rounds


class _Column:
    """A table column that is not a path metric (the search's counters and times)."""

    def __init__(self, name: str, short: str, fmt: str):
        self.name, self.short, self._fmt = name, short, fmt

    def format(self, value) -> str:
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return "-"
        return self._fmt.format(value)


_TIMING = [_Column("expansions", "expanded", "{:d}"), _Column("time_ms", "time[ms]", "{:.2f}")]
# the path metrics a table shows (all but the maximum turning, which the curvature tells)
_TABLE_METRICS = [m for m in METRICS if m.name != "max_turning"]
_WIDTH = 9


def format_table(rows: Sequence[tuple[str, dict]],
                 extra: Sequence[Metric | _Column] = ()) -> str:
    """Plain-text table: one row per (label, metrics dict), a column per path metric (short
    headings from :data:`improved_astar.metrics.METRICS`) and per ``extra`` column."""
    cols = list(_TABLE_METRICS) + list(extra)
    width = max([len("path")] + [len(label) for label, _ in rows])
    head = f"{'path':<{width}}  " + "  ".join(f"{c.short:>{_WIDTH}}" for c in cols)
    lines = [head, "-" * len(head)]
    for label, m in rows:
        cells = [f"{c.format(m.get(c.name)):>{_WIDTH}}" for c in cols]
        lines.append(f"{label:<{width}}  " + "  ".join(cells))
    return "\n".join(lines)


def _result_metrics(grid: GridMap, r: PlanResult) -> dict:
    if not r.found:
        return {"found": False, "expansions": r.expansions, "time_ms": 1e3 * r.time_s}
    m = path_metrics(r.path, grid)
    m.update(found=True, cost=r.cost, expansions=r.expansions, time_ms=1e3 * r.time_s)
    return m


def _parse_stages(text: str) -> list[str]:
    """``--smooth`` value: comma-separated simplifier stage names."""
    from .ompl.pipelines import STAGES

    stages = [s.strip() for s in text.split(",") if s.strip()]
    bad = [s for s in stages if s not in STAGES]
    if not stages or bad:
        raise argparse.ArgumentTypeError(
            f"unknown smoothing stage(s) {', '.join(bad) or repr(text)}; "
            f"valid: {', '.join(STAGES)}")
    return stages


def _smooth_results(grid: GridMap, results, stages: list[str]) -> list[tuple[str, object, dict]]:
    """Each found path after the ``--smooth`` stages (point robot on the grid, through OMPL):
    ``(label, (M, 2) map points, metrics)``."""
    from .ompl.pipelines import simplify_path
    from .ompl.space_information import make_space_information
    from .ompl.spaces import array_to_path, path_to_array

    # In the map's own axes (a rotated map_server origin turns the world, not the cells): the
    # results come back in map coordinates through the same grid.
    grid = grid.unrotated()
    si = make_space_information(grid, kind="r2")
    out = []
    for label, r in results:
        if not r.found:
            continue
        path = array_to_path(si, grid.to_world(r.path))
        report = simplify_path(path, si, stages, grid=grid)
        points = grid.to_map(path_to_array(path)[:, :2])
        m = path_metrics(points, grid)
        m.update(time_ms=1e3 * report.time_s)
        out.append((f"{label} + {'+'.join(stages)}", points, m))
    return out


def _json_ready(value):
    """``value`` with every non-finite float as None (JSON has no Infinity: a map without
    obstacles has ``min_clearance`` inf) and NumPy scalars and arrays as Python values."""
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_json_ready(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    return value


def cmd_plan(args) -> int:
    figure = None
    if args.plot:
        from .plotting import figure_path

        figure = figure_path(args.plot)  # a bad extension fails before any work
    grid = load_map(args.map)
    start, goal = tuple(args.start), tuple(args.goal)
    results, rounds = _run_methods(grid, start, goal, args)
    rows = [(label, _result_metrics(grid, r)) for label, r in results]
    smoothed = _smooth_results(grid, results, args.smooth) if args.smooth else []
    if args.json:
        payload = {"map": str(args.map), "start": start, "goal": goal, "results": [
            {"label": label, "method": r.method, "mode": r.mode, "k": r.k, **m,
             "cells": r.cells.tolist()} for (label, r), (_, m) in zip(results, rows)]}
        if rounds:
            payload["anytime"] = [{"bound": a.bound, "cost": a.result.cost,
                                   "expansions": a.expansions, "time_s": a.elapsed_s}
                                  for a in rounds]
        if smoothed:
            payload["smoothed"] = [{"label": label, **m, "points": pts.tolist()}
                                   for label, pts, m in smoothed]
        print(json.dumps(_json_ready(payload), indent=2, allow_nan=False))
    else:
        print(f"{grid.name}: {grid.width} x {grid.height}, start {start}, goal {goal}")
        print(format_table(rows + [(label, m) for label, _, m in smoothed], _TIMING))
        for label, r in results:
            if not r.found:
                print(f"{label}: no path from {start} to {goal}")
        for a in rounds:
            print(f"anytime: bound {a.bound:<6g} J {a.result.cost:.2f} after {a.elapsed_s:.3f} s "
                  f"({a.expansions} expansions)")
    if args.plot:
        from .plotting import plot_paths, save_figure

        paths = {label: r.path for label, r in results if r.found}
        paths.update({label: pts for label, pts, _ in smoothed})
        fig = plot_paths(grid, paths, start=start, goal=goal, title=grid.name)
        try:
            out = save_figure(fig, figure)
        except OSError as exc:
            raise CLIError(f"cannot write the figure {figure}: {exc.strerror or exc}") from None
        if not args.json:
            print(f"figure: {out}")
    return 0 if all(r.found for _, r in results) else 1


#: Random maps per density the demo's statistics figure computes (seeds 1..N, the first N
#: of ``improved-astar reproduce``'s 500).
DEMO_STATISTICS_MAPS = 100


def demo_statistics(maps: int = DEMO_STATISTICS_MAPS) -> dict:
    """The k sweep of the reproduction (both baselines, improved A* at every k of Table 1 in
    both modes, the shipped planner configurations) on the first ``maps`` random 20 x 20 maps
    per density, computed now with :func:`plan`: :func:`~improved_astar.bench.ksweep.
    ksweep_statistics` of the rows."""
    from .bench.configs import load_planners
    from .bench.ksweep import ksweep_statistics
    from .bench.paper_experiments import BASELINES, DENSITIES, KS, improved_planner
    from .bench.problems import random_map
    from .metrics import inflection_points

    names = [*BASELINES, *(improved_planner(k, m) for m in ("paper", "exact") for k in KS)]
    configs = load_planners(None, names)
    rows = []
    start, goal = (0, 0), (19, 19)
    for d in DENSITIES:
        for seed in range(1, maps + 1):
            grid = random_map(20, 20, d, seed)
            for cfg in configs:
                r = plan(grid, start, goal, **cfg.params)
                rows.append({"family": f"random:20x20:{d:g}", "planner": cfg.name,
                             "pipeline": "none", "length": r.length if r.found else None,
                             "inflection_points": inflection_points(r.path) if r.found
                             else None})
    return ksweep_statistics(rows)


def _demo_overview(maps: list[tuple], stats: dict, path: Path) -> Path:
    """The four paper maps (2 x 2) beside the statistics of the 30 % maps."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from .bench.ksweep import draw_ksweep
    from .plotting import plot_paths, save_figure

    fig = plt.figure(figsize=(17, 8.6))
    grid_spec = fig.add_gridspec(2, 4, width_ratios=(1, 1, 1.25, 1.25))
    for i, (grid, sc, paths) in enumerate(maps[:4]):
        ax = fig.add_subplot(grid_spec[i // 2, i % 2])
        plot_paths(grid, paths, start=sc.start, goal=sc.goal, title=grid.name, ax=ax)
        if ax.get_legend() is not None and i > 0:  # one legend: the labels repeat
            ax.get_legend().remove()
        elif ax.get_legend() is not None:
            ax.legend(fontsize=7, loc="upper left")
    dens = "0.3" if "0.3" in stats else sorted(stats)[-1]
    for row, field in enumerate(("inflection_points", "length")):
        draw_ksweep(fig.add_subplot(grid_spec[row, 2:]), stats[dens], field, dens,
                    legend=field == "inflection_points")
    fig.suptitle("The paper's four maps (left) and the same k sweep over many random maps "
                 "(right): one map cannot show the effect, the mean can", fontsize=12)
    fig.tight_layout()
    return save_figure(fig, path)


def cmd_demo(args) -> int:
    from .data import paper_maps_dir

    if args.statistics_maps < 0:
        raise CLIError(f"--statistics-maps must be >= 0, got {args.statistics_maps}")

    maps_dir = Path(args.maps) if args.maps is not None else paper_maps_dir()
    scen = maps_dir / "paper.scen"
    if not scen.is_file():
        raise CLIError(f"no paper.scen in {maps_dir} (pass --maps DIR)")
    out_dir = Path(args.out)
    from .plotting import plot_paths, save_figure
    from .smoothing.rk4 import smooth_rk4

    drawn = []
    for sc in load_scenarios(scen):
        grid = load_map(maps_dir / sc.map_name)
        basic = plan(grid, sc.start, sc.goal, method=Method.ASTAR,
                     heuristic=Heuristic.EUCLIDEAN)
        improved = plan(grid, sc.start, sc.goal, method=Method.IMPROVED, k=args.k,
                        mode=Mode.EXACT)
        label = f"improved A* (k={args.k:g})"
        paths = {"basic A*": basic.path, label: improved.path}
        rows = [("basic A*", _result_metrics(grid, basic)),
                (label, _result_metrics(grid, improved))]
        if improved.found:
            t0 = time.perf_counter()
            smoothed, _ = smooth_rk4(improved.path, grid)
            m = path_metrics(smoothed, grid)
            m["time_ms"] = 1e3 * (time.perf_counter() - t0)
            paths[f"{label} + RK4"] = smoothed
            rows.append((f"{label} + RK4", m))
        print(f"\n{grid.name}: {grid.width} x {grid.height}, {grid.obstacle_ratio:.0%} "
              f"obstacles, start {sc.start}, goal {sc.goal}")
        print(format_table(rows, _TIMING))
        fig = plot_paths(grid, paths, start=sc.start, goal=sc.goal, title=grid.name)
        print(f"figure: {save_figure(fig, out_dir / f'{grid.name}.png')}")
        drawn.append((grid, sc, paths))
    if args.statistics_maps > 0:
        from .bench.ksweep import ksweep_figure
        from .bench.paper_experiments import improved_planner

        t0 = time.perf_counter()
        stats = demo_statistics(args.statistics_maps)
        elapsed = time.perf_counter() - t0
        print(f"\nThe k sweep over {args.statistics_maps} random 20 x 20 maps per density "
              f"(computed now, {elapsed:.1f} s; `improved-astar reproduce` runs 500): mean "
              "inflection points [95 % interval]")
        for dens, planners in sorted(stats.items()):
            cells = []
            for name, label in (("textbook", "textbook A*"), ("astar", "basic A*"),
                                (improved_planner(args.k, "exact"), f"exact k={args.k:g}"),
                                (improved_planner(args.k, "paper"), f"paper k={args.k:g}")):
                if name in planners:
                    m, lo, hi = planners[name]["inflection_points"]
                    cells.append(f"{label} {m:.1f} [{lo:.1f}, {hi:.1f}]")
            print(f"  {float(dens):.0%}: " + ", ".join(cells))
        note = (f"{args.statistics_maps} maps per density, computed by improved-astar demo; "
                "improved-astar reproduce runs 500")
        print(f"figure: {ksweep_figure(stats, out_dir / 'ksweep_random.png', note=note)}")
        print(f"figure: {_demo_overview(drawn, stats, out_dir / 'overview.png')}")
    return 0


def _add_search_options(p: argparse.ArgumentParser) -> None:
    d = SearchOptions()
    p.add_argument("--method", nargs="+", choices=Method.values(), default=[d.method.value],
                   help="one or more methods; several are overlaid in --plot "
                        f"(default {d.method})")
    p.add_argument("--k", type=float, default=d.k,
                   help=f"angle penalty scale (default {d.k:g})")
    p.add_argument("--mode", choices=Mode.values(), default=d.mode.value,
                   help="improved A*: exact (heading lattice) or paper (eq. 3-5 literally)")
    p.add_argument("--diagonal", choices=Diagonal.values(), default=d.diagonal.value)
    p.add_argument("--heuristic", choices=Heuristic.values(), default=d.heuristic.value,
                   help="landmarks: for astar and paper mode, built on the first query")
    p.add_argument("--anytime", type=float, metavar="SECONDS",
                   help="exact mode, anytime: a first path with bound EPSILON (default "
                        f"{DEFAULT_ANYTIME_EPSILON:g}), then better ones, within SECONDS")
    p.add_argument("--epsilon", type=float, default=d.epsilon,
                   help="exact mode: J at most EPSILON times the optimum, fewer expansions "
                        f"(weighted A*; default {d.epsilon:g}: optimal)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("plan", help="plan on a map file and print the path metrics")
    p.add_argument("map", type=Path, help=".map (MovingAI), .yaml (ROS), .png/.pgm or .npy")
    p.add_argument("--start", nargs=2, type=int, required=True, metavar=("X", "Y"))
    p.add_argument("--goal", nargs=2, type=int, required=True, metavar=("X", "Y"))
    _add_search_options(p)
    p.add_argument("--plot", type=Path, metavar="OUT.png", help="draw map, start, goal, paths")
    p.add_argument("--json", action="store_true", help="print results as JSON")
    p.add_argument("--smooth", type=_parse_stages, metavar="STAGE[,STAGE...]",
                   help="also smooth each path with these stages in order (rk4, reduceVertices, "
                        "partialShortcutPath, smoothBSpline, perturbPath, collapseCloseVertices);"
                        " the plot shows raw and smoothed")
    p.set_defaults(func=cmd_plan)

    d = sub.add_parser("demo", help="the paper's four maps: basic A*, improved A* and improved "
                                    "A* + RK4, with figures")
    d.add_argument("--maps", default=None,
                   help="folder with paper.scen and maps (default: the packaged paper maps)")
    d.add_argument("--out", default="out/demo", help="folder for the figures (default out/demo)")
    d.add_argument("--k", type=float, default=DEFAULT_K)
    d.add_argument("--statistics-maps", type=int, default=DEMO_STATISTICS_MAPS, metavar="N",
                   help="random maps per density for the closing k-sweep figure (default "
                        f"{DEMO_STATISTICS_MAPS}; 0: none)")
    d.set_defaults(func=cmd_demo)

    from .bench.cli import (  # light: their imports are lazy
        add_bench_arguments,
        add_pareto_arguments,
        add_reproduce_arguments,
        run_bench,
        run_pareto,
        run_reproduce,
    )

    b = sub.add_parser("bench", help="comparative benchmark: planners x pipelines through "
                                     "ompl.tools.Benchmark, results as Planner Arena database")
    add_bench_arguments(b)
    b.set_defaults(func=run_bench)
    r = sub.add_parser("reproduce", help="the paper's Tables 1-2 and figures 3-6 next to ours, "
                                         "plus 500 random maps per density with CIs")
    add_reproduce_arguments(r)
    r.set_defaults(func=run_reproduce)
    f = sub.add_parser("pareto", help="turns against length over 500 random maps per density: "
                                      "every grid search and k sweep, raw and after RK4")
    add_pareto_arguments(f)
    f.set_defaults(func=run_pareto)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ImprovedAStarError, FileNotFoundError) as exc:  # the user's input; bugs propagate
        # one line, even for a file name with a line break in it
        message = str(exc).replace("\r", "\\r").replace("\n", "\\n")
        print(f"{PROG}: error: {message}", file=sys.stderr)
        return 2
    except MemoryError as exc:  # a problem larger than this machine: say so, in one line
        detail = str(exc).replace("\n", " ") or "an allocation failed"
        print(f"{PROG}: error: out of memory ({detail}); try a smaller map or a coarser "
              "mode", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
