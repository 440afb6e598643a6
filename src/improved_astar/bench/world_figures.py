"""Path figures of user problems without a grid (the grid problems' figures are
:mod:`.report`'s): the obstacles are where the problem's clearance function is <= 0, sampled
over the space's bounds, with the first run of each planner per pipeline drawn over them in
the problem's own coordinates.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from .report import path_panels, safe_name

__all__ = ["write_world_figures"]

#: Samples per side of the clearance raster behind the paths.
RASTER = 300


def _figure(problem, recs: list[dict[str, Any]], pipelines: list[str], path: Path) -> Path:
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
    return path_panels(problem.spec, recs, pipelines, path, extent=(x0, x1, y0, y1),
                       blocked=blocked)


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
        written.append(_figure(problem, recs, pipelines, out / f"paths_{safe_name(spec)}.png"))
    return written
