"""``improved-astar reproduce``: the paper's experiments with one command, our numbers next to
the paper's, plus what the paper cannot give (hundreds of random maps with confidence
intervals, and the sampling planners and Theta* with every smoother).

Everything runs as ordinary bench sweeps (``<out>/<stage>/``: OMPL logs, Planner Arena
database, CSV, figures), so an interrupted ``reproduce`` resumes, and ``report.md`` is
rebuilt from the records.

Stages:

* ``table1``: the paper's random 30 % map, improved A* at k = 0, 0.1, 1, 2, 5, 10 in paper
  and exact mode, ``runs`` timed runs each;
* ``table2``: single obstacle, narrow channel, random 20 %: basic A* against improved A*
  (k = 2) with the RK4 smoother;
* ``random``: ``maps`` random 20 x 20 maps per density (20 %, 30 %): basic A*, improved A*
  (k = 2, both modes), raw and with RK4;
* ``comparators``: the first ``comparator_maps`` of those maps: Theta*, RRT*, PRM with every
  smoother.

The maps are ours (the paper's are not published), so what can be compared is the direction
and rough size of each effect; the report says, claim by claim, whether ours agree.
"""

from __future__ import annotations

import math
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..metrics import metric
from .report import TIME_COLUMNS, mean_ci

__all__ = ["PAPER_TABLE1", "PAPER_TABLE2", "reproduce"]

KS = (0, 0.1, 1, 2, 5, 10)
#: Table 1 of the paper, k -> (path length, path nodes, inflection points, search time ms)
PAPER_TABLE1 = {0: (30.38, 24, 13, 28.169), 0.1: (30.38, 24, 11, 29.641),
                1: (30.38, 24, 11, 43.452), 2: (30.97, 25, 8, 44.801),
                5: (30.97, 25, 8, 54.925), 10: (33.31, 29, 8, 55.870)}
#: Table 2 of the paper, map -> (length before, after, nodes before, after)
PAPER_TABLE2 = {"single_obstacle": (29.21, 28.08, 24, 13),
                "narrow_channel": (37.56, 35.57, 34, 32),
                "random20": (29.21, 28.14, 24, 15)}
DENSITIES = (0.2, 0.3)
#: The smoother of the paper's experiments (table2, random): the ``paper`` preset, eq. 6-9
#: literally (no clearance constraint), so the reproduction runs the paper's method.
RK4_PIPE = "rk4_paper"
COMPARATOR_PIPES = ("none", "rk4", "reduceVertices", "smoothBSpline", "reduceVertices+rk4")


@dataclass(frozen=True)
class Stage:
    name: str
    problems: tuple[str, ...]
    planners: tuple[str, ...]
    pipelines: tuple[str, ...]
    runs: int
    time_limit: float
    figures: bool


def _k(k) -> str:
    return f"{k:g}"


def stages(maps: int, comparator_maps: int, runs: int, time_limit: float) -> list[Stage]:
    improved = tuple(f"improved_k{_k(k)}_{m}" for m in ("paper", "exact") for k in KS)
    rand = tuple(f"random:20x20:{d:g}:1-{maps}" for d in DENSITIES)
    comp = tuple(f"random:20x20:{d:g}:1-{comparator_maps}" for d in DENSITIES)
    return [
        Stage("table1", ("paper:random30",), improved, ("none",), runs, 1.0, True),
        Stage("table2", tuple(f"paper:{m}" for m in PAPER_TABLE2),
              ("astar", "improved_k2_paper", "improved_k2_exact"), ("none", RK4_PIPE), runs, 1.0,
              True),
        Stage("random", rand, ("astar", "improved_k2_paper", "improved_k2_exact"),
              ("none", RK4_PIPE), 1, 1.0, False),
        Stage("comparators", comp, ("thetastar", "rrtstar", "prm"), COMPARATOR_PIPES, 1,
              time_limit, False),
    ]


# -- statistics helpers ---------------------------------------------------------------------
def _rows(out: Path, stage: Stage, jobs) -> list[dict[str, Any]]:
    from .report import csv_rows
    from .sweep import load_records

    records = load_records(out / stage.name)
    return csv_rows(records[j.job_id] for j in jobs if j.job_id in records)


def _by(rows, *keys):
    out = defaultdict(list)
    for r in rows:
        out[tuple(r[k] for k in keys)].append(r)
    return out


def _median(rows, field, scale=1.0) -> float:
    vals = [float(r[field]) * scale for r in rows if r.get(field) is not None]
    return float(np.median(vals)) if vals else math.nan


def _f(v, digits=2) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else \
        f"{v:.{digits}f}"


def _mci(vals, digits=2, scale=1.0) -> str:
    m, lo, hi = mean_ci([v * scale for v in vals if v is not None])
    if not math.isfinite(m):
        return "-"
    if not math.isfinite(lo):
        return _f(m, digits)
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _verdict(ok: bool) -> str:
    """The direction of an effect (the maps differ, so sizes are not expected to match)."""
    return "direction agrees" if ok else "**direction differs**"


# -- tables ---------------------------------------------------------------------------------
def _table1(rows) -> tuple[list[str], list[str]]:
    g = _by([r for r in rows if r["pipeline"] == "none"], "planner")
    lines = ["## Table 1: the k sweep on the random 30 % map", "",
             "Ours: paper mode (eq. 3-5 literally) / exact mode (optimal for length + k x turn "
             "penalty). Search time: median over the runs of OMPL's measured solve time; the "
             "paper's is MATLAB.", "",
             "| k | length paper | ours paper / exact | nodes paper | ours | inflections paper |"
             " ours | time ms paper | ours |",
             "|---|---|---|---|---|---|---|---|---|"]
    ours = {}
    for k in KS:
        p, e = g.get((f"improved_k{_k(k)}_paper",), []), g.get((f"improved_k{_k(k)}_exact",), [])
        ours[k] = {m: (_median(p, f), _median(e, f)) for m, f in
                   (("length", "length"), ("nodes", "nodes"), ("infl", "inflection_points"))}
        ours[k]["time"] = (_median(p, "plan_time", 1e3), _median(e, "plan_time", 1e3))
        pl, pn, pi, pt = PAPER_TABLE1[k]
        o = ours[k]
        lines.append(f"| {_k(k)} | {pl:.2f} | {_f(o['length'][0])} / {_f(o['length'][1])} | "
                     f"{pn} | {_f(o['nodes'][0], 0)} / {_f(o['nodes'][1], 0)} | {pi} | "
                     f"{_f(o['infl'][0], 0)} / {_f(o['infl'][1], 0)} | {pt:.3f} | "
                     f"{_f(o['time'][0], 3)} / {_f(o['time'][1], 3)} |")
    claims = []
    for mode, i in (("paper", 0), ("exact", 1)):
        infl = [ours[k]["infl"][i] for k in KS]
        length = [ours[k]["length"][i] for k in KS]
        claims.append(f"- Inflection points fall as k grows (paper 13 -> 8), {mode} mode "
                      f"{_f(infl[0], 0)} -> {_f(infl[-1], 0)}: "
                      f"{_verdict(infl[-1] < infl[0])}.")
        claims.append(f"- Length grows for large k (paper 30.38 -> 33.31), {mode} mode "
                      f"{_f(length[0])} -> {_f(length[-1])}: "
                      f"{_verdict(length[-1] > length[0] + 1e-9)}.")
    t = [ours[k]["time"][0] for k in KS]
    claims.append(f"- Search time grows with k (paper 28 -> 56 ms), paper mode "
                  f"{_f(t[0], 3)} -> {_f(t[-1], 3)} ms: {_verdict(t[-1] > t[0])}.")
    return lines, claims


def _table2(rows) -> tuple[list[str], list[str]]:
    g = _by(rows, "problem", "planner", "pipeline")
    lines = ["## Table 2: basic A* vs improved A* (k = 2) + RK4", "",
             "Length after = the improved A* path after the RK4 smoother (paper mode / exact "
             "mode). Nodes: basic = the cells of the basic A* path; after = the key waypoints "
             "of the improved A* path (a 20 x 20 grid path cannot have 13 cells, so the "
             "paper's 'after' nodes must count turning points).", "",
             "| map | length before paper | ours | after paper | ours paper / exact | rate paper"
             " | ours | nodes before paper | ours | after paper | ours | rate paper | ours |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    claims = []
    for name, (lb, la, nb, na) in PAPER_TABLE2.items():
        spec = f"paper:{name}"
        basic = g.get((spec, "astar", "none"), [])
        imp_p = g.get((spec, "improved_k2_paper", RK4_PIPE), [])
        imp_e = g.get((spec, "improved_k2_exact", RK4_PIPE), [])
        imp_raw = g.get((spec, "improved_k2_paper", "none"), [])
        ob, oa_p, oa_e = (_median(basic, "length"), _median(imp_p, "length"),
                          _median(imp_e, "length"))
        onb, ona = _median(basic, "nodes"), _median(imp_raw, "key_waypoints")
        rate_l = 100 * (ob - oa_p) / ob if ob else math.nan
        rate_n = 100 * (onb - ona) / onb if onb else math.nan
        lines.append(f"| {name} | {lb:.2f} | {_f(ob)} | {la:.2f} | {_f(oa_p)} / {_f(oa_e)} | "
                     f"{100 * (lb - la) / lb:.2f} % | {_f(rate_l)} % | {nb} | {_f(onb, 0)} | "
                     f"{na} | {_f(ona, 0)} | {100 * (nb - na) / nb:.2f} % | {_f(rate_n)} % |")
        claims.append(f"- {name}: improved + RK4 shorter than basic A* (paper "
                      f"{100 * (lb - la) / lb:.2f} %, ours {_f(rate_l)} %): "
                      f"{_verdict(rate_l > 0)}; fewer nodes (paper "
                      f"{100 * (nb - na) / nb:.2f} %, ours {_f(rate_n)} %): "
                      f"{_verdict(rate_n > 0)}.")
    return lines, claims


def _paired(rows, base, other, field):
    """Per-map relative change (%) of ``other`` against ``base`` (matched by problem)."""
    b = {r["problem"]: r for r in rows if (r["planner"], r["pipeline"]) == base}
    out = []
    for r in rows:
        if (r["planner"], r["pipeline"]) == other and r["problem"] in b:
            x, y = b[r["problem"]].get(field), r.get(field)
            if x not in (None, 0) and y is not None:
                out.append(100.0 * (float(y) - float(x)) / float(x))
    return out


# (field, heading, digits, scale): path metrics from the registry (means of counts with one
# decimal), then the times
_RANDOM_COLS = [(m.name, m.heading, max(m.digits, 1), 1) for m in map(metric, (
    "length", "nodes", "key_waypoints", "inflection_points", "total_turning", "max_curvature",
    "min_clearance"))] + [(f, h, d, s) for (f, h, s), d in zip(TIME_COLUMNS, (3, 1), strict=True)]


def _stat_table(rows, title: str, note: str) -> list[str]:
    lines = [title, "", note, "",
             "| density | planner | pipeline | maps | solved | free | "
             + " | ".join(h for _, h, _, _ in _RANDOM_COLS) + " |",
             "|" + "---|" * (6 + len(_RANDOM_COLS))]
    for (fam, planner, pipe), rs in _by(rows, "family", "planner", "pipeline").items():
        ok = [r for r in rs if r.get("length") is not None]
        cells = [fam.rsplit(":", 1)[-1], planner, pipe, str(len(rs)),
                 str(sum(r["status"] == "exact solution" for r in rs)),
                 str(sum(1 for r in rs if r.get("exact_free")))]
        cells += [_mci([float(r[f]) for r in ok if r.get(f) is not None], d, s)
                  for f, _, d, s in _RANDOM_COLS]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _random(rows) -> tuple[list[str], list[str]]:
    lines = _stat_table(rows, "## Random 20 x 20 maps: basic vs improved A*",
                        "Mean [95 % t-interval] over the maps (one run each; the grid "
                        "searches are deterministic). `free`: paths exactly collision-free as "
                        "continuous curves.")
    lines += ["", "Paired change per map, mean % [95 % interval]:", "",
              "| density | path | against | length % | key waypoints % | inflections % |",
              "|---|---|---|---|---|---|"]
    lines.append("")
    lines.append("(A smoothed curve has no discrete turns: its waypoint counts are its sample "
                 "points, so they are compared only for raw paths.)")
    claims = []
    for d in DENSITIES:
        fam = f"random:20x20:{d:g}"
        rs = [r for r in rows if r["family"] == fam]
        for base, other in ((("astar", "none"), ("improved_k2_paper", "none")),
                            (("astar", "none"), ("improved_k2_paper", RK4_PIPE)),
                            (("astar", "none"), ("improved_k2_exact", "none")),
                            (("astar", "none"), ("improved_k2_exact", RK4_PIPE)),
                            (("astar", "none"), ("astar", RK4_PIPE)),
                            (("astar", RK4_PIPE), ("improved_k2_paper", RK4_PIPE)),
                            (("astar", RK4_PIPE), ("improved_k2_exact", RK4_PIPE))):
            ch = {f: _paired(rs, base, other, f)
                  for f in ("length", "key_waypoints", "inflection_points")}
            raw = other[1] == "none"
            lines.insert(-2, f"| {d:.0%} | {' + '.join(other)} | {' + '.join(base)} | "
                             f"{_mci(ch['length'])} | "
                             f"{_mci(ch['key_waypoints']) if raw else 'n/a'} | "
                             f"{_mci(ch['inflection_points']) if raw else 'n/a'} |")
        for mode in ("paper", "exact"):
            ml, _, hl = mean_ci(_paired(rs, ("astar", "none"), (f"improved_k2_{mode}", RK4_PIPE),
                                        "length"))
            mk, _, hk = mean_ci(_paired(rs, ("astar", "none"), (f"improved_k2_{mode}", "none"),
                                        "key_waypoints"))
            claims.append(f"- {d:.0%} random maps, improved ({mode} mode) + RK4 against "
                          f"basic A*: length {_f(ml)} % (paper: -3.68 % on its one 20 % map): "
                          f"{_verdict(hl < 0)}; key waypoints of the improved path "
                          f"{_f(mk)} % (paper: -37.50 % nodes): {_verdict(hk < 0)}.")
            # what the paper does not separate: the smoother alone shortens basic A* too
            fair = mean_ci(_paired(rs, ("astar", RK4_PIPE), (f"improved_k2_{mode}", RK4_PIPE),
                                   "length"))
            if fair[1] > 0:
                reading = ("longer, so the shortening is the smoother's, not the penalty's")
            elif fair[2] < 0:
                reading = "shorter: the penalty adds to the smoother's shortening"
            else:
                reading = "no clear difference: the shortening is the smoother's"
            claims.append(f"  - not in the paper: against basic A* *also smoothed with RK4*, "
                          f"the improved ({mode}) + RK4 length changes by {_f(fair[0])} % "
                          f"[{_f(fair[1])}, {_f(fair[2])}]: {reading}.")
    return lines, claims


def _comparators(rows) -> list[str]:
    return _stat_table(rows, "## Theta*, RRT*, PRM with each smoother (same random maps)",
                       "Mean [95 % t-interval]; RRT* and PRM ran to their time limit per map, "
                       "one seeded run each.")


# -- figures --------------------------------------------------------------------------------
def _records(out: Path, stage: Stage) -> dict[str, dict]:
    from .sweep import load_records

    return load_records(out / stage.name)


def _first(records, problem, planner, pipeline="none"):
    for r in records.values():
        if (r["problem"], r["planner"], r.get("status")) == (problem, planner, "ok"):
            path = r["pipelines"].get(pipeline, {}).get("path")
            if path:
                return np.asarray(path)
    return None


def _figures(out: Path, st: dict[str, Stage]) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from ..plotting import plot_paths, save_figure
    from .problems import load_problem

    written = []
    recs = _records(out, st["table1"])
    p = load_problem("paper:random30")
    fig, axes = plt.subplots(2, 6, figsize=(26, 9.4))
    for row, mode in enumerate(("paper", "exact")):
        for col, k in enumerate(KS):
            path = _first(recs, p.spec, f"improved_k{_k(k)}_{mode}")
            ax = axes[row][col]
            plot_paths(p.grid, {} if path is None else {f"k = {_k(k)}": path}, start=p.start,
                       goal=p.goal, title=f"{mode} mode, k = {_k(k)}", ax=ax)
            if ax.get_legend() is not None:  # the title says it all; legends would overlap
                ax.get_legend().remove()
    fig.suptitle("Figure 3 analogue: improved A* on the random 30 % map")
    written.append(save_figure(fig, out / "figure3_k_sweep.png"))
    recs = _records(out, st["table2"])
    for n, name in enumerate(PAPER_TABLE2, start=4):
        p = load_problem(f"paper:{name}")
        fig, axes = plt.subplots(1, 2, figsize=(12, 6))
        before = _first(recs, p.spec, "astar")
        after = _first(recs, p.spec, "improved_k2_paper", RK4_PIPE)
        plot_paths(p.grid, {} if before is None else {"basic A*": before}, start=p.start,
                   goal=p.goal, title="(a) before: basic A*", ax=axes[0])
        plot_paths(p.grid, {} if after is None else {"improved A* (k=2) + RK4": after},
                   start=p.start, goal=p.goal, title="(b) after: improved A* + RK4",
                   ax=axes[1], styles={"improved A* (k=2) + RK4": {"color": "tab:red"}})
        fig.suptitle(f"Figure {n} analogue: {name}")
        written.append(save_figure(fig, out / f"figure{n}_{name}.png"))
    return written


# -- driver ---------------------------------------------------------------------------------
def reproduce(out_dir: str | Path, engine, *, maps: int = 500, comparator_maps: int = 100,
              runs: int = 10, time_limit: float = 0.2, progress: bool = True,
              config_dir=None, paper_dir=None) -> str:
    """Run (or resume) every stage, write ``report.md`` and the figure analogues into
    ``out_dir``; returns the report's markdown."""
    from .configs import load_pipelines, load_planners
    from .jobs import make_jobs
    from .problems import expand_specs
    from .sweep import run_sweep

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plan = {s.name: s for s in stages(maps, comparator_maps, runs, time_limit)}
    rows = {}
    for s in plan.values():
        if progress:
            print(f"reproduce: stage {s.name}", file=sys.stderr)
        jobs = make_jobs(expand_specs(s.problems, paper_dir=paper_dir),
                         load_planners(config_dir, list(s.planners)),
                         load_pipelines(config_dir, list(s.pipelines)), runs=s.runs,
                         time_limit=s.time_limit,
                         paper_dir=None if paper_dir is None else str(paper_dir))
        run_sweep(jobs, out / s.name, engine, progress=progress,
                  report_options={"figures": s.figures})
        rows[s.name] = _rows(out, s, jobs)
    t1, c1 = _table1(rows["table1"])
    t2, c2 = _table2(rows["table2"])
    tr, cr = _random(rows["random"])
    tc = _comparators(rows["comparators"])
    figs = _figures(out, plan)
    text = "\n".join(
        ["# Reproduction of the paper's experiments", "",
         "Our maps are redrawn after the paper's description (its maps are not published), so "
         "the numbers cannot match; what is checked is the direction of each effect.", "",
         *t1, "", *t2, "", *tr, "", *tc, "", "## Claims", "", *c1, *c2, *cr, "",
         "Figures: " + ", ".join(f.name for f in figs), "",
         f"Per-stage OMPL databases, CSVs and figures: {', '.join(plan)} under {out}.", ""])
    (out / "report.md").write_text(text, encoding="utf-8")
    return text
