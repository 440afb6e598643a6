"""Outputs beside the database: the CSV of every run, the markdown summary, the figures.

Intervals: the summary gives each median with a distribution-free 95 % confidence interval
from order statistics (the interval ``[x_(l), x_(n+1-l)]`` whose binomial coverage is at least
95 %); it needs n >= 6 runs and is shown as ``n<6`` below that. Means with t-intervals are in
:func:`mean_ci` for the reproduction tables.
"""

from __future__ import annotations

import csv
import math
import re
import sqlite3
from collections import defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..metrics import METRICS, metric

__all__ = ["add_error_table", "box_figure", "csv_rows", "mean_ci", "median_ci", "write_csv",
           "write_figures", "write_summary"]

_STATUS = ("unknown", "invalid start", "invalid goal", "unrecognized goal type", "timeout",
           "approximate solution", "exact solution", "crash", "abort", "infeasible")
CSV_FIELDS = ["job_id", "problem", "family", "planner", "planner_type", "seed", "pipeline",
              "status", "solved", "plan_time", "ompl_length", "pipeline_time", "valid",
              "exact_free", *(m.name for m in METRICS), "error"]
#: The run's times beside the path metrics: (CSV field, heading, scale to milliseconds).
TIME_COLUMNS = [("plan_time", "plan time (ms)", 1e3), ("pipeline_time", "smoothing (ms)", 1e3)]
#: The summary's columns: (CSV field, heading, scale): the times, then every path metric.
SUMMARY_COLUMNS = TIME_COLUMNS + [(m.name, m.heading, 1) for m in METRICS]


def ompl_status(record: dict[str, Any]) -> str:
    """The run's OMPL status name, or ``error`` when the harness itself failed."""
    if record.get("status") != "ok":
        return "error"
    try:
        return _STATUS[int(record["ompl"]["status ENUM"])]
    except (KeyError, ValueError, IndexError):
        return "unknown"


def _float(value) -> float | None:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def csv_rows(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per run and pipeline (a failed job gives one row per requested pipeline)."""
    rows = []
    for rec in records:
        ompl = rec.get("ompl", {})
        base = {k: rec.get(k) for k in ("job_id", "problem", "family", "planner",
                                        "planner_type", "seed")}
        base.update(status=ompl_status(rec),
                    solved=int(ompl["solved BOOLEAN"]) if "solved BOOLEAN" in ompl else None,
                    plan_time=_float(ompl.get("time REAL")),
                    ompl_length=_float(ompl.get("solution length REAL")))
        for name in rec.get("pipeline_names", []):
            res = rec.get("pipelines", {}).get(name, {})
            row = dict(base, pipeline=name, pipeline_time=res.get("time"),
                       valid=None if not res else int(bool(res.get("valid"))),
                       exact_free=None if res.get("exact_free") is None
                       else int(bool(res["exact_free"])),
                       error=res.get("error") or rec.get("error"))
            row.update({m.name: res.get(m.name) for m in METRICS})
            rows.append(row)
    return rows


def write_csv(records: Iterable[dict[str, Any]], path: str | Path) -> Path:
    p = Path(path)
    with p.open("w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, CSV_FIELDS)
        w.writeheader()
        for row in csv_rows(records):
            w.writerow({k: ("" if row.get(k) is None else row[k]) for k in CSV_FIELDS})
    return p


def add_error_table(db_path: str | Path, failed: Sequence[dict[str, Any]]) -> None:
    """Jobs that failed outside OMPL's run (no log) go into table ``bench_errors``."""
    con = sqlite3.connect(str(db_path))
    try:
        con.execute("DROP TABLE IF EXISTS bench_errors")
        con.execute("CREATE TABLE bench_errors (job_id VARCHAR(16) PRIMARY KEY, problem TEXT, "
                    "planner TEXT, seed INTEGER, error TEXT)")
        con.executemany("INSERT INTO bench_errors VALUES (?,?,?,?,?)",
                        [(r["job_id"], r["problem"], r["planner"], r["seed"], r.get("error"))
                         for r in failed])
        con.commit()
    finally:
        con.close()


# -- statistics ----------------------------------------------------------------------------
def median_ci(values: Sequence[float], level: float = 0.95
              ) -> tuple[float, float | None, float | None]:
    """Median and a distribution-free confidence interval for it (order statistics; None
    when n is too small for the level)."""
    from scipy.stats import binom

    x = np.sort(np.asarray([v for v in values if v is not None and math.isfinite(v)], float))
    n = len(x)
    if n == 0:
        return math.nan, None, None
    med = float(np.median(x))
    alpha = 1.0 - level
    # the largest rank r with P(B <= r - 1) <= alpha / 2, B ~ Binomial(n, 1/2): then
    # [x_(r), x_(n+1-r)] covers the median with probability 1 - 2 P(B <= r - 1) >= level
    rank = 0
    while rank + 1 <= n // 2 and binom.cdf(rank, n, 0.5) <= alpha / 2:
        rank += 1
    if rank == 0:
        return med, None, None
    return med, float(x[rank - 1]), float(x[n - rank])


def mean_ci(values: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """Mean and its Student-t confidence interval (NaN bounds for n < 2)."""
    from scipy.stats import t

    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], float)
    n = len(x)
    if n == 0:
        return math.nan, math.nan, math.nan
    m = float(x.mean())
    if n < 2:
        return m, math.nan, math.nan
    half = float(t.ppf(0.5 + level / 2, n - 1) * x.std(ddof=1) / math.sqrt(n))
    return m, m - half, m + half


def _fmt(v: float) -> str:
    if v is None or not math.isfinite(v):
        return "-"
    a = abs(v)
    if a != 0 and (a >= 1e5 or a < 1e-3):
        return f"{v:.3g}"
    return f"{v:.4g}" if a >= 100 else f"{v:.3g}" if a < 1 else f"{v:.2f}"


def _cell(values: Sequence[float], scale: float) -> str:
    vals = [v * scale for v in values if v is not None]
    if not vals:
        return "-"
    med, lo, hi = median_ci(vals)
    return f"{_fmt(med)} [{_fmt(lo)}, {_fmt(hi)}]" if lo is not None else f"{_fmt(med)} (n<6)"


def _groups(rows: list[dict[str, Any]]):
    fam: dict[str, dict[tuple[str, str], list[dict]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        fam[r["family"]][(r["planner"], r["pipeline"])].append(r)
    return fam


def write_summary(records: Iterable[dict[str, Any]], path: str | Path) -> Path:
    """Markdown: per problem family, one row per planner x pipeline, one column per metric,
    each ``median [95 % CI]`` over the runs where the pipeline's path exists."""
    rows = csv_rows(records)
    lines = ["# Benchmark summary", "",
             "Each cell: median [95 % confidence interval of the median] over the runs with a "
             "path; lengths, clearances and curvatures in cells. `solved` counts exact "
             "solutions; `valid` counts paths passing OMPL's `check()` after the pipeline, "
             "`free` paths exactly collision-free as continuous curves.", ""]
    for family, groups in _groups(rows).items():
        lines += [f"## {family}", ""]
        head = ["planner", "pipeline", "runs", "solved", "valid", "free"]
        head += [h for _, h, _ in SUMMARY_COLUMNS]
        lines.append("| " + " | ".join(head) + " |")
        lines.append("|" + "---|" * len(head))
        for (planner, pipeline), rs in groups.items():
            with_path = [r for r in rs if r.get("length") is not None]
            cells = [planner, pipeline, str(len(rs)),
                     str(sum(1 for r in rs if r["status"] == "exact solution")),
                     str(sum(1 for r in rs if r.get("valid"))),
                     str(sum(1 for r in rs if r.get("exact_free")))]
            cells += [_cell([_float(r.get(f)) for r in with_path], s)
                      for f, _, s in SUMMARY_COLUMNS]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    failed = [r for r in rows if r["status"] == "error"]
    if failed:
        lines += ["## Failed jobs", ""]
        seen = set()
        for r in failed:
            if r["job_id"] not in seen:
                seen.add(r["job_id"])
                lines.append(f"- `{r['job_id']}` {r['problem']} / {r['planner']} seed "
                             f"{r['seed']}: {r['error']}")
        lines.append("")
    p = Path(path)
    p.write_text("\n".join(lines), encoding="utf-8")
    return p


# -- figures -------------------------------------------------------------------------------
def safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]+", "_", name).strip("_")


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=110, bbox_inches="tight")
    return path


def _path_figure(problem, recs: list[dict[str, Any]], pipelines: list[str], path: Path) -> Path:
    """A grid problem's paths over its occupancy, from its start cell to its goal cell."""
    grid = problem.grid
    ends = np.array([problem.start, problem.goal], float) + 0.5
    return path_panels(problem.spec, recs, pipelines, path, extent=(0, grid.width, 0, grid.height),
                       blocked=grid.occupancy, ends=ends,
                       size=4.2 if grid.width <= 64 else 5.5)


def path_panels(title: str, recs: list[dict[str, Any]], pipelines: list[str], path: Path, *,
                extent: tuple[float, float, float, float], blocked: np.ndarray | None = None,
                ends: np.ndarray | None = None, size: float = 4.2) -> Path:
    """One panel per pipeline with the path of each record's planner (one colour each, one
    legend) over ``blocked`` (a boolean raster, True = obstacle, spanning ``extent`` =
    ``(x0, x1, y0, y1)``; none drawn if None), and the start and goal ``ends`` ((2, 2); if
    None, the ends of the first path drawn). Writes and returns ``path``."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    x0, x1, y0, y1 = extent
    n = len(pipelines)
    cols = min(n, 3)
    rows_ = math.ceil(n / cols)
    fig = Figure(figsize=(size * cols, size * rows_ * (y1 - y0) / (x1 - x0) + 0.4))
    planners = list(dict.fromkeys(r["planner"] for r in recs))
    colours = {p: f"C{i % 10}" for i, p in enumerate(planners)}
    for i, pipe in enumerate(pipelines):
        ax = fig.add_subplot(rows_, cols, i + 1)
        if blocked is not None:
            ax.imshow(blocked, cmap="Greys", origin="lower", interpolation="nearest",
                      extent=extent, vmin=0, vmax=1.4)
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
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def _log_axis(ax) -> None:
    """A log y axis labelled in plain numbers (0.5, 2, 10), and its minor ticks 2 and 5 too
    when the axis spans less than about two and a half decades."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    lo, hi = ax.get_ylim()

    def two_and_five(v, _):
        lead = round(v / 10 ** math.floor(math.log10(v))) if v > 0 else 0
        return f"{v:g}" if lead in (2, 5) else ""

    ax.yaxis.set_minor_formatter(FuncFormatter(two_and_five) if hi / lo < 300
                                 else NullFormatter())


def _clip_far_outliers(ax, groups: list[list[float]]) -> None:
    """A few values far beyond every box's whiskers (a curvature of 1000 at one sharp corner)
    would squash the boxes: limit the axis to the whiskers' span (plus half of it) and say
    how many values are off it. Boxes and whiskers are never cut."""
    tops, bottoms = [], []
    for vals in groups:
        q1, q3 = np.percentile(vals, [25, 75])
        reach = 1.5 * (q3 - q1)
        tops.append(max(v for v in vals if v <= q3 + reach))
        bottoms.append(min(v for v in vals if v >= q1 - reach))
    top, bottom = max(tops), min(bottoms)
    span = top - bottom
    hi, lo = top + 0.5 * span, bottom - 0.5 * span
    out = sum(1 for vals in groups for v in vals if not lo <= v <= hi)
    if span > 0 and out:
        ax.set_ylim(max(lo, min(min(g) for g in groups)) - 0.03 * span,
                    min(hi, max(max(g) for g in groups)) + 0.03 * span)
        ax.text(0.99, 0.97, f"{out} values off the axis", transform=ax.transAxes,
                ha="right", va="top", fontsize=8, color="0.3")


#: The box plots' panels after the two times: path metrics from the registry.
BOX_METRICS = ("length", "inflection_points", "total_turning", "max_curvature", "min_clearance")


def _box_figure(family: str, groups, path: Path) -> Path:
    return _save(box_figure(family, groups), path)


def box_figure(family: str, groups):
    """The box plots of one problem family: one panel per metric, planners along x, one box
    per pipeline in its colour. The planning time (the same run whatever the pipeline) is one
    box per planner, each run counted once; times are on a log axis; the smoothing time
    leaves out the pipeline ``none``.

    ``groups``: ``{(planner, pipeline): [csv rows]}`` (:func:`csv_rows`). Returns the
    matplotlib Figure (no pyplot state).
    """
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    planners = list(dict.fromkeys(p for p, _ in groups))
    pipelines = list(dict.fromkeys(q for _, q in groups))
    colours = {q: f"C{i % 10}" for i, q in enumerate(pipelines)}
    smoothing = [q for q in pipelines if q != "none"]
    panels = [(TIME_COLUMNS[0], None, True)]  # (column, pipelines or None = per planner, log)
    if smoothing:
        panels.append((TIME_COLUMNS[1], smoothing, True))
    panels += [((m.name, m.heading, 1), pipelines, False) for m in map(metric, BOX_METRICS)]
    ncols = 2 if len(planners) * len(pipelines) <= 12 else 1
    nrows = math.ceil(len(panels) / ncols)
    width = max(6.0, min(26.0, 0.45 * len(planners) * max(len(pipelines), 2) + 2.0))
    fig = Figure(figsize=(width * ncols, 3.3 * nrows + 0.8))
    for i, ((field, title, scale), pipes, log) in enumerate(panels):
        ax = fig.add_subplot(nrows, ncols, i + 1)
        boxes, face = [], []
        for j, planner in enumerate(planners):
            if pipes is None:  # one run, one planning time: each job once
                seen, vals = set(), []
                for (p, _), rs in groups.items():
                    for r in rs if p == planner else ():
                        if r["job_id"] not in seen and r.get("plan_time") is not None:
                            seen.add(r["job_id"])
                            vals.append(float(r["plan_time"]) * scale)
                series = [(vals, "0.6", 0.0, 0.6)]
            else:
                w = 0.8 / len(pipes)
                series = []
                for n, q in enumerate(pipes):
                    rs = groups.get((planner, q), [])
                    vals = [_float(r.get(field)) for r in rs if r.get("length") is not None]
                    series.append(([v * scale for v in vals if v is not None], colours[q],
                                   (n - (len(pipes) - 1) / 2) * w, w * 0.9))
            for vals, colour, offset, w in series:
                if log:
                    vals = [v for v in vals if v > 0]
                if vals:
                    boxes.append((vals, j + offset, w))
                    face.append(colour)
        for (vals, x, w), colour in zip(boxes, face, strict=True):
            bp = ax.boxplot([vals], positions=[x], widths=[w], patch_artist=True,
                            showfliers=True, flierprops={"markersize": 2.5, "alpha": 0.5},
                            medianprops={"color": "black", "gid": "median"})
            bp["boxes"][0].set_facecolor(colour)
            if np.percentile(vals, 25) == np.percentile(vals, 75):  # no box: show it as a line
                bp["medians"][0].set(color=colour, linewidth=4)
        if log:
            _log_axis(ax)
        elif boxes:
            _clip_far_outliers(ax, [vals for vals, _, _ in boxes])
        ax.set_xlim(-0.6, len(planners) - 0.4)
        long = max((len(p) for p in planners), default=0) * len(planners) > 9 * width
        ax.set_xticks(range(len(planners)), planners, fontsize=9,
                      rotation=30 if long else 0, ha="right" if long else "center")
        ax.set_title(title + (" (each run once)" if pipes is None else ""), fontsize=10)
        ax.tick_params(axis="y", labelsize=9)
        ax.grid(axis="y", alpha=0.3)
    fig.legend(handles=[Patch(facecolor=colours[q], label=q) for q in pipelines],
               title="pipeline", loc="upper right", ncol=min(len(pipelines), 5), fontsize=9,
               title_fontsize=9)
    fig.suptitle(family, fontsize=12, x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / (3.3 * nrows + 0.8)))
    return fig


def _k_sweep_figure(family: str, rows: list[dict[str, Any]], params: dict[str, dict],
                    path: Path) -> Path | None:
    """Medians against k for the improved grid planners, one line per mode x pipeline."""
    from matplotlib.figure import Figure

    lines: dict[tuple[str, str], dict[float, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        prm = params.get(r["planner"], {})
        if r["planner_type"] == "grid" and prm.get("method", "improved") == "improved" \
                and r.get("length") is not None:
            lines[(prm.get("mode", "exact"), r["pipeline"])][float(prm.get("k", 2.0))].append(r)
    lines = {key: ks for key, ks in lines.items() if len(ks) >= 2}
    if not lines:
        return None
    metrics = [(m.name, m.heading, 1) for m in map(metric, ("length", "inflection_points"))]
    metrics.append(TIME_COLUMNS[0])
    fig = Figure(figsize=(13, 3.8))
    for i, (field, title, scale) in enumerate(metrics):
        ax = fig.add_subplot(1, 3, i + 1)
        for (mode, pipe), ks in sorted(lines.items()):
            xs = sorted(ks)
            ys = [float(np.median([_float(r[field]) * scale for r in ks[k]
                                   if _float(r[field]) is not None] or [math.nan])) for k in xs]
            ax.plot(xs, ys, "o-", label=f"{mode} / {pipe}", ms=4)
        ax.set_xscale("symlog", linthresh=0.1)
        ax.set_xlabel("k")
        ax.set_title(title, fontsize=9)
        ax.tick_params(labelsize=7)
        if i == 0:
            ax.legend(fontsize=7)
    fig.suptitle(f"k sweep: {family}", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def write_figures(records: Iterable[dict[str, Any]], out_dir: str | Path, *, jobs=None,
                  max_path_figures: int = 12) -> list[Path]:
    """Write ``paths_<problem>.png`` (first ``max_path_figures`` problems, first run of each
    planner), ``box_<family>.png`` and ``k_sweep_<family>.png``; returns the files."""
    from .problems import ProblemError, load_problem

    records = list(records)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    dirs = {}
    if jobs is not None:
        dirs = {j.problem: (j.data_dir, j.paper_dir) for j in jobs}
    by_problem: dict[str, list[dict]] = defaultdict(list)
    for rec in records:
        if rec.get("status") == "ok":
            first = by_problem[rec["problem"]]
            if all(r["planner"] != rec["planner"] for r in first):
                first.append(rec)
    for spec in list(by_problem)[:max_path_figures]:
        recs = by_problem[spec]
        try:
            data_dir, paper_dir = dirs.get(spec, (None, None))
            problem = load_problem(spec, data_dir=data_dir, paper_dir=paper_dir)
        except ProblemError:
            continue
        if problem.grid is None or problem.start is None or problem.goal is None:
            continue  # a user problem without a grid (.world_figures) or a goal cell
        pipelines = list(dict.fromkeys(p for r in recs for p in r.get("pipeline_names", [])))
        written.append(_path_figure(problem, recs, pipelines, out / f"paths_{safe_name(spec)}.png"))
    rows = csv_rows(records)
    params = {r["planner"]: r.get("planner_params", {}) for r in records}
    for family, groups in _groups(rows).items():
        written.append(_box_figure(family, groups, out / f"box_{safe_name(family)}.png"))
        fam_rows = [r for rs in groups.values() for r in rs]
        k = _k_sweep_figure(family, fam_rows, params, out / f"k_sweep_{safe_name(family)}.png")
        if k is not None:
            written.append(k)
    return written
