"""``improved-astar pareto``: the turns-versus-length front of every grid search and its k
sweep over many random maps, raw and after the RK4 smoother, with RRT* and PRM after OMPL's
simplifiers as reference points (beyond the paper).

Everything runs as ordinary bench sweeps (``<out>/grid/`` and ``<out>/sampling/``: OMPL logs,
Planner Arena database, CSV), so an interrupted run resumes. The planner families are read
from the planner configurations (``planners/``) by their parameters, not listed here: basic
A* (``astar``), paper and exact mode of the improved A* (each configuration of
``improved.toml``), Theta* (``thetastar``), improved Theta* (``improved_thetastar.toml``) and
the exact visibility search (``improved_visibility.toml``). Then ``pareto.png`` (mean direction
changes against mean length, 95 % t-intervals on both, one panel per density, raw paths above
and RK4-smoothed below), ``pareto_any_angle.png`` (the any-angle searches alone, with the
goal's shortfall) and ``pareto.md`` (the same numbers, and the goal check of both penalised
any-angle searches against Theta*, paired per map).

A smoothed curve has no discrete turns (every sample point turns a little), so the lower
panels keep the *raw* path's direction changes on the y axis and move each point to its
length after RK4: what the planner's turns cost once smoothed.
"""

from __future__ import annotations

import math
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .report import mean_ci

__all__ = ["GOAL", "Family", "families", "pareto"]

DENSITIES = (0.2, 0.3)
RAW, RK4 = "none", "rk4"
#: The sampling planners and the OMPL simplifiers they are shown after (the last one then
#: smoothed with RK4 for the lower panels).
SAMPLING_PLANNERS = ("rrtstar", "prm")
SAMPLING_PIPELINES = ("reduceVertices", "partialShortcutPath", "reduceVertices+rk4")
#: Issue 14's goal for improved Theta* against Theta*: at least 20 % fewer direction changes
#: for at most +1 % length, and after RK4 no longer than Theta* + RK4.
GOAL = {"turns": -20.0, "length": 1.0, "rk4_length": 0.0}


@dataclass(frozen=True)
class Family:
    """A line of the figure: planner configurations in order of k (one for a single point)."""

    label: str
    planners: tuple[str, ...]
    ks: tuple[float, ...]
    color: str
    marker: str


_PLAIN = {"astar": "astar", "textbook": "textbook", "theta*": "thetastar"}  # method: config


def families(configs) -> list[Family]:
    """The figure's families from planner configurations (``configs``: PlannerConfig list):
    one per grid method (per mode for ``improved``), its configurations in order of k; basic
    A*, textbook A* and Theta* by their default configurations (``astar``, ``textbook``,
    ``thetastar``) only."""
    groups: dict[str, list] = defaultdict(list)
    for c in configs:
        if c.type != "grid":
            continue
        p = c.params
        method = p.get("method", "improved")
        if method == "improved":
            groups[f"improved A*, {p.get('mode', 'exact')} mode"].append(c)
        else:
            groups[method].append(c)
    style = {"astar": ("basic A*", "tab:blue", "s"),
             "textbook": ("textbook A*", "tab:cyan", "P"),
             "improved A*, paper mode": ("improved A*, paper mode (k sweep)", "tab:orange", "v"),
             "improved A*, exact mode": ("improved A*, exact mode (k sweep)", "tab:red", "^"),
             "theta*": ("Theta*", "tab:green", "D"),
             "improved-theta*": ("improved Theta* (k sweep)", "tab:purple", "o"),
             "improved-visibility": ("improved visibility, optimal (k sweep)", "tab:brown",
                                     "*")}
    spare = iter(zip(("tab:olive", "tab:pink", "tab:gray", "black"), "hp<>8"))
    for key in groups:  # a method of the configurations this module does not know yet
        if key not in style:
            color, marker = next(spare, ("black", "."))
            style[key] = (f"{key} (k sweep)" if len(groups[key]) > 1 else key, color, marker)
    out = []
    for key, (label, color, marker) in style.items():
        cs = groups.get(key, [])
        if key in _PLAIN:  # the plain searches: their one default configuration
            cs = [c for c in cs if c.name == _PLAIN[key]][:1]
        cs = sorted(cs, key=lambda c: float(c.params.get("k", 0.0)))
        if cs:
            out.append(Family(label, tuple(c.name for c in cs),
                              tuple(float(c.params.get("k", 0.0)) for c in cs), color, marker))
    return out


# -- statistics -----------------------------------------------------------------------------
def _values(rows, field) -> dict[str, float]:
    """problem -> value of ``field`` (rows of one planner and pipeline)."""
    return {r["problem"]: float(r[field]) for r in rows if r.get(field) is not None
            and math.isfinite(float(r[field]))}


def _point(rows_x, rows_y) -> dict[str, Any]:
    """Mean and 95 % interval of length (from ``rows_x``) and direction changes (``rows_y``),
    over the maps present in both."""
    x, y = _values(rows_x, "length"), _values(rows_y, "inflection_points")
    maps = sorted(set(x) & set(y))
    mx = mean_ci([x[m] for m in maps])
    my = mean_ci([y[m] for m in maps])
    return {"n": len(maps), "length": mx, "turns": my}


def _paired_change(base: dict[str, float], other: dict[str, float]) -> tuple[float, ...]:
    """Mean change of ``other`` against ``base`` over the maps of both, in % of the base mean,
    with its 95 % interval (the paired differences' t-interval)."""
    maps = sorted(set(base) & set(other))
    if not maps:
        return (math.nan,) * 3
    ref = float(np.mean([base[m] for m in maps]))
    m, lo, hi = mean_ci([other[m] - base[m] for m in maps])
    return tuple(100.0 * v / ref for v in (m, lo, hi))


def _rows_by(rows) -> dict[tuple, list]:
    out: dict[tuple, list] = defaultdict(list)
    for r in rows:
        out[(r["family"], r["planner"], r["pipeline"])].append(r)
    return out


def _f(v: float, digits: int = 2) -> str:
    return "-" if not math.isfinite(v) else f"{v:.{digits}f}"


def _ci(t: tuple[float, float, float], digits: int = 2) -> str:
    m, lo, hi = t
    if not math.isfinite(m):
        return "-"
    if not math.isfinite(lo):
        return _f(m, digits)
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def goal_table(rows, fams: list[Family], family: str = "improved Theta*"
               ) -> tuple[list[str], dict]:
    """The family whose label starts with ``family``, at each k, against Theta*, paired per
    map: the markdown lines and, per density, the best k that meets the goal (None when none
    does), with the mean changes in % per density and k under ``"changes"``."""
    by = _rows_by(rows)
    theta = next((f for f in fams if f.label == "Theta*"), None)
    imp = next((f for f in fams if f.label.startswith(family)), None)
    lines = [f"## Goal: {family} against Theta* (paired per map)", "",
             f"Goal: direction changes <= {GOAL['turns']:+g} %, length <= {GOAL['length']:+g} %,"
             f" length after RK4 <= {GOAL['rk4_length']:+g} % (each change in % of Theta*'s "
             "mean, 95 % interval of the paired differences; the goal counts the means).", "",
             "| density | k | maps | direction changes % | length % | after RK4 length % | "
             "meets |", "|---|---|---|---|---|---|---|"]
    changes: dict[float, dict] = {}
    verdict: dict[Any, Any] = {"changes": changes}
    if theta is None or imp is None:
        return lines + ["", f"(Theta* or {family} configurations missing.)"], verdict
    for d in DENSITIES:
        fam = f"random:20x20:{d:g}"
        base = {p: by.get((fam, theta.planners[0], p), []) for p in (RAW, RK4)}
        best = None
        for name, k in zip(imp.planners, imp.ks, strict=True):
            other = {p: by.get((fam, name, p), []) for p in (RAW, RK4)}
            turns = _paired_change(_values(base[RAW], "inflection_points"),
                                   _values(other[RAW], "inflection_points"))
            length = _paired_change(_values(base[RAW], "length"), _values(other[RAW], "length"))
            smooth = _paired_change(_values(base[RK4], "length"), _values(other[RK4], "length"))
            n = len(set(_values(base[RAW], "length")) & set(_values(other[RAW], "length")))
            ok = (turns[0] <= GOAL["turns"] and length[0] <= GOAL["length"]
                  and smooth[0] <= GOAL["rk4_length"])
            if ok and (best is None or turns[0] < best[1]):
                best = (k, turns[0])
            changes.setdefault(d, {})[k] = {"turns": turns[0], "length": length[0],
                                            "rk4_length": smooth[0]}
            lines.append(f"| {d:.0%} | {k:g} | {n} | {_ci(turns, 1)} | {_ci(length)} | "
                         f"{_ci(smooth)} | {'yes' if ok else 'no'} |")
        verdict[d] = None if best is None else best[0]
    return lines, verdict


def front_table(rows, fams: list[Family]) -> list[str]:
    """Every point of the figure as a markdown table."""
    by = _rows_by(rows)
    lines = ["## The points of the figure", "",
             "Mean [95 % t-interval] over the maps; direction changes of the raw path (of the "
             "OMPL-simplified path for RRT* and PRM).", "",
             "| density | planner | maps | length | direction changes | length after RK4 |",
             "|---|---|---|---|---|---|"]
    for d in DENSITIES:
        fam = f"random:20x20:{d:g}"
        for f in fams:
            for name in f.planners:
                raw = by.get((fam, name, RAW), [])
                a, b = _point(raw, raw), _point(by.get((fam, name, RK4), []), raw)
                lines.append(f"| {d:.0%} | {name} | {a['n']} | {_ci(a['length'])} | "
                             f"{_ci(a['turns'])} | {_ci(b['length'])} |")
        for name in SAMPLING_PLANNERS:
            for pipe in SAMPLING_PIPELINES[:2]:
                rs = by.get((fam, name, pipe), [])
                a = _point(rs, rs)
                b = _point(by.get((fam, name, SAMPLING_PIPELINES[2]), []), rs)
                after = _ci(b["length"]) if pipe == SAMPLING_PIPELINES[0] else "-"
                lines.append(f"| {d:.0%} | {name} + {pipe} | {a['n']} | {_ci(a['length'])} |"
                             f" {_ci(a['turns'])} | {after} |")
    return lines


# -- the figure -----------------------------------------------------------------------------
def _errorbar(ax, pts, **style):
    xs = [p["length"][0] for p in pts]
    ys = [p["turns"][0] for p in pts]
    xerr = [[max(p["length"][0] - p["length"][1], 0) for p in pts],
            [max(p["length"][2] - p["length"][0], 0) for p in pts]]
    yerr = [[max(p["turns"][0] - p["turns"][1], 0) for p in pts],
            [max(p["turns"][2] - p["turns"][0], 0) for p in pts]]
    style.setdefault("markersize", 6)
    ax.errorbar(xs, ys, xerr=np.nan_to_num(xerr), yerr=np.nan_to_num(yerr), capsize=2,
                linewidth=1.3, **style)
    return xs, ys


def _closest(goal_rows: dict, smoothed: bool) -> str:
    """The shortfall lines of a zoomed panel from one density's goal rows (family -> k ->
    changes against Theta*)."""
    lines = []
    for family, by_k in goal_rows.items():
        ks = [k for k in by_k if k > 0] if family.startswith("improved Theta") else list(by_k)
        if not ks:
            continue
        if smoothed:
            k = min(ks, key=lambda k: by_k[k]["rk4_length"])
            lines.append(f"{family}, shortest after RK4: k = {k:g}, "
                         f"{by_k[k]['rk4_length']:+.2f} % length")
            continue
        within = [k for k in ks if by_k[k]["length"] <= GOAL["length"]] or ks
        k = min(within, key=lambda k: by_k[k]["turns"])
        lines.append(f"{family}, fewest turns within {GOAL['length']:+g} % length: k = {k:g},"
                     f"\n    {by_k[k]['turns']:+.1f} % turns at {by_k[k]['length']:+.2f} % length")
    goal = (f"goal: after RK4 <= {GOAL['rk4_length']:+g} % (vs Theta* + RK4)" if smoothed else
            f"goal: {GOAL['turns']:+g} % turns at <= {GOAL['length']:+g} % length (vs Theta*)")
    return "\n".join(lines + [goal])


def figure(rows, fams: list[Family], path: Path, maps: int, sampling_maps: int, *,
           zoom: bool = False, goal_rows: dict | None = None) -> Path:
    """Draw the front (2 x 2 panels: raw / after RK4, one column per density); ``zoom``: only
    Theta* and improved Theta*, every k labelled, with the shortfall from ``goal_rows``."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from ..plotting import save_figure

    by = _rows_by(rows)
    if zoom:
        fams = [f for f in fams if "Theta" in f.label or "visibility" in f.label]
    fig, axes = plt.subplots(2, len(DENSITIES), figsize=(15, 15 if zoom else 12.5))
    for col, d in enumerate(DENSITIES):
        fam = f"random:20x20:{d:g}"
        for row, smoothed in enumerate((False, True)):
            ax = axes[row][col]
            theta_point = None
            for f in fams:
                pts = []
                for name in f.planners:
                    raw = by.get((fam, name, RAW), [])
                    pts.append(_point(by.get((fam, name, RK4), []) if smoothed else raw, raw))
                single = len(pts) == 1  # drawn on top: Theta* is improved Theta* at k = 0
                xs, ys = _errorbar(ax, pts, color=f.color, marker=f.marker, label=f.label,
                                   linestyle="none" if single else "-",
                                   zorder=4 if single else 3, markersize=9 if single else 6)
                if f.label == "Theta*":
                    theta_point = (xs[0], ys[0])
                if single:
                    continue
                # k = 0 is a point of its own only for the visibility search (it is Theta* for
                # improved Theta*, basic A* for the grid modes)
                labelled = f.ks if zoom else (f.ks[0], f.ks[1], f.ks[-1])
                for i, (x, y, k) in enumerate(zip(xs, ys, f.ks, strict=True)):
                    if k in labelled and (k > 0 or "visibility" in f.label):
                        ax.annotate(f"k={k:g}", (x, y), textcoords="offset points",
                                    xytext=(6, 6 if i % 2 else -12), fontsize=8,
                                    color=f.color)
            if not zoom:
                _sampling_points(ax, by, fam, smoothed)
            if theta_point is not None:  # the goal's region, anchored at Theta*
                tx, ty = theta_point
                gx = tx * (1 + GOAL["length"] / 100) if not smoothed else tx
                gy = ty * (1 + GOAL["turns"] / 100)
                (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
                y0 = max(min(y0, gy - 0.08 * (y1 - gy)), 0.0)
                ax.add_patch(Rectangle((x0, y0), gx - x0, gy - y0, color="tab:green",
                                       alpha=0.12, zorder=0, label="goal region (vs Theta*)"))
                ax.plot([x0, gx, gx], [gy, gy, y0], color="tab:green", linestyle=":",
                        linewidth=1.2)
                ax.set_xlim(x0, x1)
                ax.set_ylim(y0, y1)
            if zoom and goal_rows is not None and d in goal_rows:
                ax.text(0.0, -0.13, _closest(goal_rows[d], smoothed), transform=ax.transAxes,
                        ha="left", va="top", fontsize=9,
                        bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85})
            what = "after RK4 (x: smoothed length, y: raw path's turns)" if smoothed else \
                "raw paths"
            ax.set_title(f"random {d:.0%}, 20 x 20, corner to corner: {what}", fontsize=11)
            ax.set_xlabel("path length [cells] (mean, 95 % CI)")
            ax.set_ylabel("direction changes (mean, 95 % CI)")
            ax.grid(alpha=0.3)
    seen: dict = {}
    for ax in (axes[0][0], axes[1][0]):
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(lab, h)
    fig.legend(list(seen.values()), list(seen), loc="lower center", ncol=4, fontsize=9,
               frameon=False)
    what = "The any-angle searches" if zoom else "Turns against length"
    fig.suptitle(f"{what}: {maps} maps per density for the grid searches"
                 + ("" if zoom else f", {sampling_maps} for RRT* and PRM"), fontsize=13)
    fig.tight_layout(rect=(0, 0.08, 1, 0.97))
    return save_figure(fig, path)


def _sampling_points(ax, by, fam: str, smoothed: bool) -> None:
    """RRT* and PRM after OMPL's simplifiers (after reduceVertices + RK4 when smoothed)."""
    for name, color, marker in zip(SAMPLING_PLANNERS, ("0.35", "0.6"), ("P", "X"),
                                   strict=True):
        for pipe, fill in zip(SAMPLING_PIPELINES[:2], (True, False), strict=True):
            if smoothed and pipe != SAMPLING_PIPELINES[0]:
                continue
            rs = by.get((fam, name, pipe), [])
            src = by.get((fam, name, SAMPLING_PIPELINES[2]), []) if smoothed else rs
            label = (f"{name.upper().replace('STAR', '*')} + {pipe}"
                     + (" + rk4" if smoothed else ""))
            _errorbar(ax, [_point(src, rs)], color=color, marker=marker, linestyle="none",
                      label=label, markerfacecolor=color if fill else "white")


# -- driver ---------------------------------------------------------------------------------
def _run(out: Path, stage: str, problems, planners, pipelines, engine, *, time_limit: float,
         progress: bool, config_dir):
    from .configs import load_pipelines
    from .jobs import make_jobs
    from .problems import expand_specs
    from .report import csv_rows
    from .sweep import load_records, run_sweep

    jobs = make_jobs(expand_specs(problems), planners,
                     load_pipelines(config_dir, list(pipelines)), time_limit=time_limit)
    if progress:
        print(f"pareto: {stage}, {len(jobs)} runs", file=sys.stderr)
    run_sweep(jobs, out / stage, engine, progress=progress,
              report_options={"figures": False})
    records = load_records(out / stage)
    return csv_rows(records[j.job_id] for j in jobs if j.job_id in records)


def pareto(out_dir: str | Path, engine, *, maps: int = 500, sampling_maps: int = 50,
           time_limit: float = 0.2, progress: bool = True, config_dir=None) -> str:
    """Run (or resume) the sweeps, write ``pareto.png`` and ``pareto.md`` into ``out_dir``;
    returns the markdown.

    Parameters
    ----------
    out_dir
        Output folder (rerunning into it resumes).
    engine
        A bench engine (:func:`~improved_astar.bench.engines.make_engine`).
    maps
        Random 20 x 20 maps per density (20 % and 30 %) for the grid searches.
    sampling_maps
        The first maps of those for RRT* and PRM (one seeded run each, ``time_limit`` s).
    """
    from ..errors import ParameterError
    from .configs import load_planners

    if not (isinstance(maps, int) and maps >= 1):
        raise ParameterError(f"maps must be an integer >= 1, got {maps!r}")
    if not (isinstance(sampling_maps, int) and 0 <= sampling_maps <= maps):
        raise ParameterError(f"sampling_maps must be an integer in [0, maps], got "
                             f"{sampling_maps!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    configs = load_planners(config_dir)
    fams = families(configs)
    grid_names = [n for f in fams for n in f.planners]
    by_name = {c.name: c for c in configs}
    rows = _run(out, "grid", [f"random:20x20:{d:g}:1-{maps}" for d in DENSITIES],
                [by_name[n] for n in grid_names], (RAW, RK4), engine, time_limit=1.0,
                progress=progress, config_dir=config_dir)
    if sampling_maps:
        rows += _run(out, "sampling",
                     [f"random:20x20:{d:g}:1-{sampling_maps}" for d in DENSITIES],
                     [by_name[n] for n in SAMPLING_PLANNERS if n in by_name],
                     SAMPLING_PIPELINES, engine, time_limit=time_limit, progress=progress,
                     config_dir=config_dir)
    png = figure(rows, fams, out / "pareto.png", maps, sampling_maps)
    goal_lines, summary, changes = [], [], {}
    for family in ("improved Theta*", "improved visibility"):
        lines, verdict = goal_table(rows, fams, family)
        goal_lines += lines + [""]
        for d, by_k in verdict.pop("changes").items():
            changes.setdefault(d, {})[family] = by_k
        for d, k in verdict.items():
            summary.append(f"- {family}, {d:.0%}: " + (
                f"the goal is met, best at k = {k:g}." if k is not None else
                "no k of the sweep meets the goal (see the table for by how much each falls "
                "short)."))
    figure(rows, fams, out / "pareto_any_angle.png", maps, sampling_maps, zoom=True,
           goal_rows=changes)
    text = "\n".join(["# Turns against length (improved-astar pareto)", "",
                      f"{maps} random 20 x 20 maps per density (20 %, 30 %), corner to corner; "
                      f"RRT* and PRM on the first {sampling_maps}, {time_limit:g} s, one "
                      "seeded run each. Figures: pareto.png (every planner), "
                      "pareto_any_angle.png (the any-angle searches only, with the goal's "
                      "shortfall).", "", *summary, "",
                      *goal_lines, "", *front_table(rows, fams), ""])
    (out / "pareto.md").write_text(text, encoding="utf-8")
    if progress:
        print(f"pareto: {png}", file=sys.stderr)
    return text
