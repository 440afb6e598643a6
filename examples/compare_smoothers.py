"""What each path smoother trades: length, clearance, curvature and time, on the paper's maps
and on random maps.

Input paths: basic A* and improved A* (k = 2, exact mode), corner to corner. Smoothers:

* ``rk4``: :func:`improved_astar.smooth_rk4` with its defaults (eq. 6-9 with the clearance
  constraint: the result keeps the input's own clearance, 0.5 cells for a grid path);
* ``rk4_paper``: the same with the ``paper`` preset (eq. 6-9 literally, no constraint);
* ``reduceVertices``, ``partialShortcutPath``, ``smoothBSpline``: OMPL's ``PathSimplifier`` on
  a RealVector(2) space whose validity checker is the grid (point robot, motions checked
  every quarter cell, :func:`improved_astar.ompl.make_space_information`);
* pipelines through :func:`improved_astar.ompl.simplify_path`: ``reduceVertices+rk4``,
  ``reduceVertices+rk4_paper``, ``partialShortcutPath+smoothBSpline``.

Columns (:data:`improved_astar.metrics.METRICS`): length (cells), its change against the
input path (%), minimum and mean clearance (cells, exact distance of the continuous path to
the obstacle squares, map border not counted), maximum discrete curvature (1/cell),
curvature sign changes (how often the path switches between turning left and right), the
smoothing time (ms) and valid (the exact continuous check against the closed obstacle
squares, :func:`improved_astar.path_is_free`, in % of paths). On random maps each value is the
mean over the maps (for the length change with its 95 % interval).

Run::

    python examples/compare_smoothers.py [--maps N] [--seed S] [--plot FILE]

``--maps`` random 20 x 20 maps per density (20 %, 30 %; the harness's ``random:20x20:<d>:1-N``
maps). The full run is ``--maps 500`` (about 7 minutes on one core); the default 50. The
figure (default ``compare_smoothers.png``) plots each smoother's mean length change
against its mean minimum clearance, per density and input path. OMPL's stages are
randomised; ``--seed`` fixes OMPL's RNG so runs repeat.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from improved_astar import load_map, load_scenarios, path_is_free, plan
from improved_astar.bench.problems import random_map
from improved_astar.bench.report import mean_ci
from improved_astar.metrics import path_metrics
from improved_astar.ompl import array_to_path, make_space_information, path_to_array, simplify_path
from improved_astar.smoothing import smooth_rk4

MAPS = Path(__file__).resolve().parent / "maps"
PLANNERS = (("basic A*", "astar"), ("improved A*", "improved"))
SMOOTHERS = ("raw", "rk4", "rk4_paper", "reduceVertices", "partialShortcutPath",
             "smoothBSpline", "reduceVertices+rk4", "reduceVertices+rk4_paper",
             "partialShortcutPath+smoothBSpline")
COLUMNS = ("length", "min_clearance", "mean_clearance", "max_curvature",
           "curvature_sign_changes")


def smooth(name: str, path: np.ndarray, grid, si) -> tuple[np.ndarray, float]:
    """``path`` (map coordinates) after smoother ``name``, and the smoothing time (s)."""
    if name == "raw":
        return path, 0.0
    if name in ("rk4", "rk4_paper"):
        t0 = time.perf_counter()
        out, _ = smooth_rk4(path, grid, "paper" if name == "rk4_paper" else None)
        return out, time.perf_counter() - t0
    ompl_path = array_to_path(si, grid.to_world(path))
    report = simplify_path(ompl_path, si, name.split("+"), grid=grid)
    return grid.to_map(path_to_array(ompl_path)[:, :2]), report.time_s


def measure(grid, start, goal) -> list[dict]:
    """One record per input path and smoother on ``grid``."""
    si = make_space_information(grid, kind="r2")
    records = []
    for label, method in PLANNERS:
        res = plan(grid, start, goal, method=method)
        if not res.found:
            continue
        base = None
        for name in SMOOTHERS:
            out, seconds = smooth(name, res.path, grid, si)
            m = path_metrics(out, grid)
            if name == "raw":
                base = m["length"]
            records.append({"map": grid.name, "planner": label, "smoother": name,
                            **{k: m[k] for k in COLUMNS},
                            "change": 100.0 * (m["length"] / base - 1.0),
                            "time_ms": 1e3 * seconds,
                            "valid": bool(path_is_free(out, grid, border_is_obstacle=False))})
    return records


def _cell(v: float, digits: int = 2) -> str:
    return "-" if v is None or not math.isfinite(v) else f"{v:.{digits}f}"


def table(rows: list[list[str]], head: list[str]) -> str:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    fmt = "  ".join(f"{{:<{w}}}" if i < 3 else f"{{:>{w}}}" for i, w in enumerate(widths))
    lines = [fmt.format(*head), "-" * (sum(widths) + 2 * (len(widths) - 1))]
    last = None
    for r in rows:
        if last is not None and r[0] != last:
            lines.append("")
        last = r[0]
        lines.append(fmt.format(*r))
    return "\n".join(lines)


HEAD = ["map", "path", "smoother", "length", "change[%]", "min clr", "mean clr", "max curv",
        "sign chg", "time[ms]", "valid"]


def paper_table(records: list[dict]) -> str:
    rows = [[r["map"], r["planner"], r["smoother"], _cell(r["length"]), _cell(r["change"]),
             _cell(r["min_clearance"]), _cell(r["mean_clearance"]), _cell(r["max_curvature"]),
             str(r["curvature_sign_changes"]), _cell(r["time_ms"], 1),
             "yes" if r["valid"] else "NO"] for r in records]
    return table(rows, HEAD)


def summarise(records: list[dict]) -> dict:
    """(family, planner, smoother) -> means (and the length change's 95 % interval)."""
    groups = defaultdict(list)
    for r in records:
        groups[(r["family"], r["planner"], r["smoother"])].append(r)
    out = {}
    for key, rs in groups.items():
        s = {k: float(np.mean([r[k] for r in rs])) for k in (*COLUMNS, "time_ms")}
        s["change"], s["change_lo"], s["change_hi"] = mean_ci([r["change"] for r in rs])
        s["min_clearance_ci"] = mean_ci([r["min_clearance"] for r in rs])
        s["valid"] = 100.0 * np.mean([r["valid"] for r in rs])
        s["n"] = len(rs)
        out[key] = s
    return out


def random_table(summary: dict) -> str:
    rows = []
    for (family, planner, smoother), s in summary.items():
        rows.append([family, planner, smoother, _cell(s["length"]),
                     f"{s['change']:.2f} [{_cell(s['change_lo'])}, {_cell(s['change_hi'])}]"
                     if smoother != "raw" else "0",
                     _cell(s["min_clearance"]), _cell(s["mean_clearance"]),
                     _cell(s["max_curvature"]), _cell(s["curvature_sign_changes"], 1),
                     _cell(s["time_ms"], 1), f"{s['valid']:.0f} %"])
    return table(rows, HEAD)


def plot(summary: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from improved_astar.plotting import save_figure

    families = sorted({k[0] for k in summary})
    colours = dict(zip(SMOOTHERS, plt.get_cmap("tab10").colors, strict=False))
    markers = {"basic A*": "o", "improved A*": "s"}
    fig, axes = plt.subplots(1, len(families), figsize=(7.5 * len(families), 6.5),
                             squeeze=False)
    for ax, family in zip(axes[0], families, strict=True):
        for (fam, planner, smoother), s in summary.items():
            if fam != family:
                continue
            lo, hi = s["min_clearance_ci"][1:]
            few = s["n"] < 10  # the paper's four maps: no interval worth drawing
            yerr = None if few or not math.isfinite(lo) else [[s["min_clearance"] - lo],
                                                              [hi - s["min_clearance"]]]
            xerr = None if few or not math.isfinite(s["change_lo"]) else [
                [s["change"] - s["change_lo"]], [s["change_hi"] - s["change"]]]
            ax.errorbar(s["change"], s["min_clearance"], xerr=xerr, yerr=yerr,
                        marker=markers[planner], color=colours[smoother], markersize=8,
                        linestyle="none", capsize=3,
                        label=smoother if planner == "basic A*" else None)
        n = max(s["n"] for k, s in summary.items() if k[0] == family)
        what = "means" if n >= 10 else "means, no interval"
        ax.set_title(f"{family} ({n} maps, {what}; circle basic A*, square improved A*)",
                     fontsize=12)
        ax.set_xlabel("length change against the input path (%, mean, 95 % interval)",
                      fontsize=11)
        ax.set_ylabel("minimum clearance (cells, mean, 95 % interval)", fontsize=11)
        ax.axhline(0.5, color="grey", linewidth=0.8, linestyle=":")
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=10)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=11, frameon=False)
    fig.suptitle("What each smoother trades: length against minimum clearance", fontsize=14)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return save_figure(fig, path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", type=int, default=50,
                        help="random 20 x 20 maps per density (500: the full run)")
    parser.add_argument("--paper-maps", type=Path, default=MAPS, help="folder with paper.scen")
    parser.add_argument("--seed", type=int, default=1, help="OMPL RNG seed (positive)")
    parser.add_argument("--plot", type=Path, default=Path("compare_smoothers.png"),
                        help="figure file")
    args = parser.parse_args(argv)
    if args.maps < 0:
        parser.error("--maps must be >= 0")
    from ompl import util as ou
    from tqdm import tqdm

    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    ou.RNG.setSeed(max(args.seed, 1))
    paper = []
    for sc in load_scenarios(args.paper_maps / "paper.scen"):
        grid = load_map(args.paper_maps / sc.map_name)
        paper += measure(grid, sc.start, sc.goal)
    print("The paper's maps\n")
    print(paper_table(paper))
    records = []
    jobs = [(d, s) for d in (0.2, 0.3) for s in range(1, args.maps + 1)]
    for d, s in tqdm(jobs, desc="random maps", file=sys.stderr, disable=not jobs):
        grid = random_map(20, 20, d, s)
        for r in measure(grid, (0, 0), (19, 19)):
            records.append({**r, "family": f"random 20x20 {d:.0%}"})
    for r in paper:
        r["family"] = "paper maps"
    summary = summarise(paper + records)
    if records:
        print(f"\nRandom 20 x 20 maps, {args.maps} per density (means over the maps)\n")
        print(random_table({k: v for k, v in summary.items() if k[0] != "paper maps"}))
    written = plot(summary, args.plot)
    print(f"\nchange = length against the input path; clearance: map border not counted; "
          f"valid = exact check against the closed obstacle squares.\nfigure: {written}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
