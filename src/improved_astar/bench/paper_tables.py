"""The reproduction's tables and claims: from the rows of the sweeps
(:func:`~improved_astar.bench.report.csv_rows`) to Table 1 (:func:`table1`), Table 2
(:func:`table2`), the random maps with both baselines (:func:`random_maps`) and the sampling
planners with every smoother (:func:`comparators`). Each returns the markdown lines of its
table, the claims it checks against the paper (what the paper says, what ours say, and whether
the direction agrees: the maps differ, so sizes are not expected to match) and the numbers that
go into ``numbers.json``.
"""

from __future__ import annotations

import math
from collections import defaultdict
from typing import Any

import numpy as np

from ..metrics import metric
from .paper_experiments import (
    BASELINES,
    DENSITIES,
    KS,
    PAPER_TABLE1,
    PAPER_TABLE2,
    RK4_PIPE,
    TABLE1_NODES_OMITTED,
    improved_planner,
    k_label,
)
from .report import TIME_COLUMNS, mean_ci

__all__ = ["comparators", "group_rows", "random_maps", "table1", "table2"]


def group_rows(rows: list[dict[str, Any]], *keys: str) -> dict[tuple, list[dict[str, Any]]]:
    """``rows`` grouped by the values of ``keys``, in the order they first appear."""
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
def _direction(change: float, words=("fewer", "same", "more"), tol: float = 1e-6) -> str:
    if not math.isfinite(change):
        return "-"
    return words[0] if change < -tol else words[2] if change > tol else words[1]


_LENGTH_WORDS = ("shorter", "same", "longer")


def _row_of(rows) -> dict[str, float]:
    """The median Table 1 entries of one planner's runs (deterministic searches: every run
    gives the same path; the time varies)."""
    nodes = _median(rows, "nodes")
    return {"length": _median(rows, "length"), "nodes": nodes,
            "nodes_paper": nodes - TABLE1_NODES_OMITTED,
            "inflection_points": _median(rows, "inflection_points"),
            "time_ms": _median(rows, "plan_time", 1e3)}


def table1(rows, choice: dict) -> tuple[list[str], list[str], dict]:
    """Table 1 (the k sweep on the random 30 % map) from the ``table1`` stage's rows;
    ``choice``: the map's seed and the seeds tried (``random30_seed``,
    ``random30_seeds_tried``). Returns (lines, claims, numbers)."""
    g = group_rows([r for r in rows if r["pipeline"] == "none"], "planner")
    ours = {name: _row_of(g.get((name,), [])) for name in
            (*BASELINES, *(improved_planner(k, m) for m in ("paper", "exact") for k in KS))}
    seed, tried = choice.get("random30_seed"), choice.get("random30_seeds_tried")
    lines = ["## Table 1: the k sweep on the random 30 % map", "",
             f"The map: seed {seed}, the first of {tried} seeds tried whose four k = 0 "
             "searches (basic A*, textbook A*, paper and exact mode at k = 0) all give the "
             "paper's whole k = 0 row (examples/maps/make_paper_maps.py); the paper's rows for "
             "k > 0 were not used to choose.", "",
             "Ours: paper mode (eq. 3-5 literally) / exact mode (optimal for length + k x turn "
             "penalty), no corner cutting. Nodes: the paper's convention, the path's cells "
             "without start and goal (ours with both ends in brackets). Search time: median "
             "over the runs of OMPL's measured solve time; the paper's is MATLAB.", "",
             "| k | length paper | ours paper / exact | nodes paper | ours paper / exact "
             "[with ends] | inflections paper | ours paper / exact | time ms paper | ours |",
             "|---|---|---|---|---|---|---|---|---|"]
    for k in KS:
        pl, pn, pi, pt = PAPER_TABLE1[k]
        p, e = ours[improved_planner(k, "paper")], ours[improved_planner(k, "exact")]
        lines.append(
            f"| {k_label(k)} | {pl:.2f} | {_f(p['length'])} / {_f(e['length'])} | {pn} | "
            f"{_f(p['nodes_paper'], 0)} / {_f(e['nodes_paper'], 0)} [{_f(p['nodes'], 0)} / "
            f"{_f(e['nodes'], 0)}] | {pi} | {_f(p['inflection_points'], 0)} / "
            f"{_f(e['inflection_points'], 0)} | {pt:.3f} | {_f(p['time_ms'], 3)} / "
            f"{_f(e['time_ms'], 3)} |")
    pl, pn, pi, pt = PAPER_TABLE1[0]
    for name, label in BASELINES.items():
        b = ours[name]
        lines.append(f"| {label} | {pl:.2f} | {_f(b['length'])} | {pn} | "
                     f"{_f(b['nodes_paper'], 0)} [{_f(b['nodes'], 0)}] | {pi} | "
                     f"{_f(b['inflection_points'], 0)} | {pt:.3f} | {_f(b['time_ms'], 3)} |")
    # the direction of every claim: each k > 0 against k = 0, the paper's and ours
    lines += ["", "Each k > 0 against k = 0, the paper's direction beside ours "
              "(inflection points: fewer / same / more; length: shorter / same / longer):", "",
              "| k | inflections paper | paper mode | exact mode | length paper | paper mode |"
              " exact mode |", "|---|---|---|---|---|---|---|"]
    directions = {}
    for k in KS[1:]:
        paper_i = _direction(PAPER_TABLE1[k][2] - PAPER_TABLE1[0][2])
        paper_l = _direction(PAPER_TABLE1[k][0] - PAPER_TABLE1[0][0], _LENGTH_WORDS, 0.005)
        cells = []
        for field, words, paper_dir in (("inflection_points", ("fewer", "same", "more"),
                                         paper_i), ("length", _LENGTH_WORDS, paper_l)):
            cells.append(paper_dir)
            for mode in ("paper", "exact"):
                o0 = ours[improved_planner(0, mode)][field]
                ok = ours[improved_planner(k, mode)][field]
                d = _direction(ok - o0, words, 0.005)
                directions[(k_label(k), mode, field)] = (paper_dir, d)
                mark = "agrees" if d == paper_dir else "**differs**"
                cells.append(f"{_f(o0, 2 if field == 'length' else 0)} -> "
                             f"{_f(ok, 2 if field == 'length' else 0)}: {d} ({mark})")
        lines.append(f"| {k_label(k)} | " + " | ".join(cells) + " |")
    claims = []
    for mode in ("paper", "exact"):
        agree = sum(1 for (_, m, _), (pd, d) in directions.items() if m == mode and pd == d)
        total = sum(1 for (_, m, _) in directions if m == mode)
        i0 = ours[improved_planner(0, mode)]["inflection_points"]
        i10 = ours[improved_planner(10, mode)]["inflection_points"]
        l0 = ours[improved_planner(0, mode)]["length"]
        l10 = ours[improved_planner(10, mode)]["length"]
        claims.append(f"- Table 1, {mode} mode: {agree} of {total} directions (each k > 0 "
                      f"against k = 0, inflections and length) agree with the paper's.")
        claims.append(f"- Inflection points fall as k grows (paper {PAPER_TABLE1[0][2]} -> "
                      f"{PAPER_TABLE1[10][2]}), {mode} mode "
                      f"{_f(i0, 0)} -> {_f(i10, 0)}: {_verdict(i10 < i0)}.")
        claims.append(f"- Length grows for large k (paper {PAPER_TABLE1[0][0]:.2f} -> "
                      f"{PAPER_TABLE1[10][0]:.2f}), {mode} mode "
                      f"{_f(l0)} -> {_f(l10)}: {_verdict(l10 > l0 + 1e-9)}.")
    t = [ours[improved_planner(k, "paper")]["time_ms"] for k in KS]
    claims.append(f"- Search time grows with k (paper {PAPER_TABLE1[0][3]:.0f} -> "
                  f"{PAPER_TABLE1[10][3]:.0f} ms), paper mode "
                  f"{_f(t[0], 3)} -> {_f(t[-1], 3)} ms: {_verdict(t[-1] > t[0])}.")
    numbers = {"ours": ours, "directions": {"|".join(key): list(v)
                                            for key, v in directions.items()}}
    return lines, claims, numbers


def table2(rows) -> tuple[list[str], list[str], dict]:
    """Table 2 (basic A* against improved A* k = 2 + RK4 on the paper's three maps) from the
    ``table2`` stage's rows. Returns (lines, claims, numbers)."""
    g = group_rows(rows, "problem", "planner", "pipeline")
    lines = ["## Table 2: basic A* vs improved A* (k = 2) + RK4", "",
             "Length after = the improved A* path after the RK4 smoother (paper mode / exact "
             "mode). Nodes: basic = the cells of the basic A* path, start and goal included "
             "(Table 2's convention, which is ours: 29.21 = 15 sqrt(2) + 8 is 23 steps, 24 "
             "cells); after = the key waypoints of the improved A* path (a 20 x 20 grid path "
             "cannot have 13 cells, so the paper's 'after' nodes must count turning points).",
             "",
             "| map | length before paper | ours | after paper | ours paper / exact | rate paper"
             " | ours | nodes before paper | ours | after paper | ours | rate paper | ours |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    claims = []
    numbers = {}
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
        numbers[name] = {"basic_length": ob, "after_paper": oa_p, "after_exact": oa_e,
                         "basic_nodes": onb, "after_key_waypoints": ona,
                         "length_rate": rate_l, "nodes_rate": rate_n,
                         "paper_length_rate": 100 * (lb - la) / lb,
                         "paper_nodes_rate": 100 * (nb - na) / nb}
    return lines, claims, numbers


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
    for (fam, planner, pipe), rs in group_rows(rows, "family", "planner", "pipeline").items():
        ok = [r for r in rs if r.get("length") is not None]
        cells = [fam.rsplit(":", 1)[-1], planner, pipe, str(len(rs)),
                 str(sum(r["status"] == "exact solution" for r in rs)),
                 str(sum(1 for r in rs if r.get("exact_free")))]
        cells += [_mci([float(r[f]) for r in ok if r.get(f) is not None], d, s)
                  for f, _, d, s in _RANDOM_COLS]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


#: The paired comparisons of the random maps: (base, other) as (planner, pipeline).
_PAIRS = tuple((base, other) for base in (("astar", "none"), ("textbook", "none")) for other in (
    ("improved_k2_paper", "none"), ("improved_k2_paper", RK4_PIPE), ("improved_k2_exact", "none"),
    ("improved_k2_exact", RK4_PIPE))) + (
    (("astar", "none"), ("textbook", "none")), (("astar", "none"), ("astar", RK4_PIPE)),
    (("astar", RK4_PIPE), ("improved_k2_paper", RK4_PIPE)),
    (("astar", RK4_PIPE), ("improved_k2_exact", RK4_PIPE)))


def _pair_key(base, other) -> str:
    return f"{'+'.join(other)} vs {'+'.join(base)}"


def random_maps(rows) -> tuple[list[str], list[str], dict]:
    """The random maps of the ``random`` stage: means per density, planner and pipeline,
    and the paired changes per map (:data:`_PAIRS`). Returns (lines, claims, numbers)."""
    lines = _stat_table(rows, "## Random 20 x 20 maps: both baselines vs improved A*",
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
    numbers: dict[str, dict] = {}
    for d in DENSITIES:
        fam = f"random:20x20:{d:g}"
        rs = [r for r in rows if r["family"] == fam]
        numbers[f"{d:g}"] = paired = {}
        for base, other in _PAIRS:
            ch = {f: _paired(rs, base, other, f)
                  for f in ("length", "key_waypoints", "inflection_points")}
            raw = other[1] == "none"
            paired[_pair_key(base, other)] = {
                f: list(mean_ci(v)) for f, v in ch.items() if raw or f == "length"}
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
        for base in BASELINES:
            mi, lo, hi = mean_ci(_paired(rs, (base, "none"), ("improved_k2_exact", "none"),
                                         "inflection_points"))
            verdict = _verdict(True) if hi < 0 else _verdict(False) if lo > 0 else \
                "the interval contains 0: not resolved"
            claims.append(f"- {d:.0%} random maps, exact mode k = 2 against {BASELINES[base]}: "
                          f"inflection points {_f(mi)} % [{_f(lo)}, {_f(hi)}] (paper: fewer): "
                          f"{verdict}.")
    return lines, claims, numbers


def comparators(rows) -> tuple[list[str], dict]:
    """Theta*, RRT* and PRM with every smoother, from the ``comparators`` stage's rows.
    Returns (lines, numbers)."""
    numbers: dict[str, dict] = defaultdict(dict)
    for (fam, planner, pipe), rs in group_rows(rows, "family", "planner", "pipeline").items():
        numbers[fam.rsplit(":", 1)[-1]][f"{planner}+{pipe}"] = {
            "runs": len(rs), "free": sum(1 for r in rs if r.get("exact_free")),
            "length": list(mean_ci([float(r["length"]) for r in rs
                                    if r.get("length") is not None]))}
    return _stat_table(rows, "## Theta*, RRT*, PRM with each smoother (same random maps)",
                       "Mean [95 % t-interval]; RRT* and PRM ran to their time limit per map, "
                       "one seeded run each.", ), dict(numbers)
