"""Path figures of user problems without a grid (the grid problems' figures are
:mod:`.report`'s): the obstacles are where the problem's clearance function is <= 0, sampled
over the space's bounds, with the first run of each planner per pipeline drawn over them in
the problem's own coordinates.
"""

from __future__ import annotations

import math
import re
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_world_figures"]

#: Samples per side of the clearance raster behind the paths.
RASTER = 300


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]+", "_", name).strip("_")


def _figure(problem, recs: list[dict[str, Any]], pipelines: list[str], path: Path) -> Path:
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from ..ompl.spaces import space_bounds

    (x0, y0), (x1, y1) = space_bounds(problem.setup.getSpaceInformation())
    blocked = None
    if problem.clearance is not None:
        xs = np.linspace(x0, x1, RASTER)
        ys = np.linspace(y0, y1, RASTER)
        gx, gy = np.meshgrid(xs, ys)
        try:
            d = np.asarray(problem.clearance(np.column_stack([gx.ravel(), gy.ravel()])), float)
            blocked = d.reshape(gx.shape) <= 0
        except Exception:  # a clearance function that breaks the contract: paths only (its
            blocked = None  # runs' metrics already carry the error)
    n = len(pipelines)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    aspect = (y1 - y0) / (x1 - x0)
    fig = Figure(figsize=(4.2 * cols, 4.2 * rows * aspect + 0.4))
    planners = list(dict.fromkeys(r["planner"] for r in recs))
    colours = {p: f"C{i % 10}" for i, p in enumerate(planners)}
    ends = None
    for i, pipe in enumerate(pipelines):
        ax = fig.add_subplot(rows, cols, i + 1)
        if blocked is not None:
            ax.imshow(blocked, cmap="Greys", origin="lower", interpolation="nearest",
                      extent=(x0, x1, y0, y1), vmin=0, vmax=1.4)
        for rec in recs:
            pts = rec.get("pipelines", {}).get(pipe, {}).get("path")
            if pts:
                a = np.asarray(pts)
                ends = a[[0, -1]] if ends is None else ends
                ax.plot(a[:, 0], a[:, 1], "-", lw=1.4, color=colours[rec["planner"]])
        if ends is not None:
            ax.plot(*ends[0], "o", color="limegreen", ms=7, mec="k")
            ax.plot(*ends[1], "X", color="purple", ms=8, mec="k")
        ax.set_title(f"pipeline: {pipe}", fontsize=9)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    handles = [Line2D([], [], color=colours[p], lw=1.6, label=p) for p in planners]
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 4), fontsize=7,
               bbox_to_anchor=(0.5, -0.02 - 0.03 * math.ceil(len(handles) / 4)))
    fig.suptitle(problem.spec, fontsize=10)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    return path


def write_world_figures(records, out_dir: str | Path, *, max_figures: int = 12) -> list[Path]:
    """``paths_<problem>.png`` for each user problem without a grid among ``records`` (first
    ``max_figures`` problems); returns the files written."""
    from .problems import ProblemError, is_user_spec, load_problem

    out = Path(out_dir)
    by_problem: dict[str, list[dict]] = defaultdict(list)
    for rec in records:
        if rec.get("status") == "ok" and is_user_spec(rec["problem"]):
            first = by_problem[rec["problem"]]
            if all(r["planner"] != rec["planner"] for r in first):
                first.append(rec)
    written = []
    for spec in list(by_problem)[:max_figures]:
        try:
            problem = load_problem(spec)
        except ProblemError:
            continue
        if problem.grid is not None:  # drawn over its grid by report.write_figures
            continue
        recs = by_problem[spec]
        pipelines = list(dict.fromkeys(p for r in recs for p in r.get("pipeline_names", [])))
        out.mkdir(parents=True, exist_ok=True)
        written.append(_figure(problem, recs, pipelines, out / f"paths_{_safe(spec)}.png"))
    return written
