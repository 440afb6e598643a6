"""The k sweep over many maps: improved A* at every k of Table 1 in both modes against both
A* baselines, as means with 95 % intervals per density (:func:`ksweep_statistics`), their
table (:func:`ksweep_table`) and figure (:func:`ksweep_figure`, one panel
:func:`draw_ksweep`). ``improved-astar reproduce`` computes it from its random stages,
``improved-astar demo`` from :func:`~improved_astar.search.plan` on the same maps.
"""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from .paper_experiments import BASELINES, KS, PAPER_TABLE1, density_label, improved_planner, k_label
from .paper_tables import group_rows
from .report import mean_ci

__all__ = ["KSWEEP_METRICS", "draw_ksweep", "ksweep_figure", "ksweep_statistics", "ksweep_table"]


#: What the k sweep over many maps shows, per planner: metric -> (mean, lo, hi).
KSWEEP_METRICS = ("inflection_points", "length")


def ksweep_statistics(rows) -> dict[str, dict[str, dict[str, Any]]]:
    """Means and 95 % t-intervals per density and planner of the raw paths (pipeline
    ``none``) of the random maps: ``{"0.3": {"improved_k2_exact": {"maps": n,
    "inflection_points": [mean, lo, hi], "length": [...]}, "astar": ..., ...}}``.

    ``rows`` are :func:`~improved_astar.bench.report.csv_rows` (or dicts with the same keys:
    ``family`` ``random:20x20:<density>``, ``planner``, ``pipeline``, and the metrics); the
    demo builds them with :func:`~improved_astar.search.plan` on the same maps.
    """
    out: dict[str, dict[str, dict[str, Any]]] = defaultdict(dict)
    groups = group_rows([r for r in rows if r.get("pipeline", "none") == "none"
                  and str(r.get("family", "")).startswith("random:")], "family", "planner")
    for (fam, planner), rs in sorted(groups.items()):
        ok = [r for r in rs if r.get("length") is not None]
        entry: dict[str, Any] = {"maps": len(ok)}
        for m in KSWEEP_METRICS:
            entry[m] = list(mean_ci([float(r[m]) for r in ok if r.get(m) is not None]))
        out[fam.rsplit(":", 1)[-1]][planner] = entry
    return dict(out)


def ksweep_table(stats) -> list[str]:
    """The markdown table of :func:`ksweep_statistics`: every planner of every density."""
    lines = ["## The k sweep over the random maps, with both baselines", "",
             "Mean [95 % t-interval] over the maps of each density (raw paths, no corner "
             "cutting). Basic A* is the jump point search (its canonical path runs diagonally "
             "first), textbook A* expands every cell; both are optimal in length, k = 0 of "
             "either mode too.", "",
             "| density | planner | k | maps | inflection points | length |",
             "|---|---|---|---|---|---|"]

    def cell(e, m, digits):
        mean, lo, hi = e[m]
        return "-" if not math.isfinite(mean) else f"{mean:.{digits}f} [{lo:.{digits}f}, " \
               f"{hi:.{digits}f}]"

    for dens, planners in stats.items():
        order = [(BASELINES[b], "-", planners.get(b)) for b in BASELINES]
        order += [(f"{mode} mode", k_label(k), planners.get(improved_planner(k, mode)))
                  for mode in ("paper", "exact") for k in KS]
        for label, k, e in order:
            if e is None:
                continue
            lines.append(f"| {density_label(dens)} | {label} | {k} | {e['maps']} | "
                         f"{cell(e, 'inflection_points', 2)} | {cell(e, 'length', 2)} |")
    return lines


def draw_ksweep(ax, planners: dict, field: str, density: str, *, legend: bool = True) -> None:
    """One panel of :func:`ksweep_figure` on ``ax``: ``field`` (``inflection_points`` or
    ``length``) against k for one density's ``planners`` (an entry of
    :func:`ksweep_statistics`)."""
    label = "inflection points" if field == "inflection_points" else "length (cells)"
    xs = np.array(KS, float)
    for b, colour in (("astar", "tab:blue"), ("textbook", "tab:green")):
        e = planners.get(b)
        if e is None:
            continue
        mean, lo, hi = e[field]
        ax.axhline(mean, color=colour, lw=1.2, ls="--", label=f"{BASELINES[b]}: {mean:.2f}")
        if math.isfinite(lo):
            ax.axhspan(lo, hi, color=colour, alpha=0.12, lw=0)
    for mode, colour, marker, side in (("paper", "tab:orange", "s", -1), ("exact", "tab:red",
                                                                          "o", 1)):
        es = [planners.get(improved_planner(k, mode)) for k in KS]
        if any(e is None for e in es):
            continue
        mean, lo, hi = (np.array([e[field][i] for e in es]) for i in range(3))
        # the two modes side by side at each k (the x axis is symlog: a relative shift,
        # plus a small one at k = 0)
        x = xs * (1 + 0.06 * side) + 0.008 * side
        ax.errorbar(x, mean, yerr=np.vstack([mean - lo, hi - mean]), color=colour,
                    marker=marker, ms=5, lw=1.5, capsize=3, label=f"{mode} mode")
    if float(density) == 0.3:
        paper = [PAPER_TABLE1[k][0 if field == "length" else 2] for k in KS]
        ax.plot(xs, paper, "kX", ms=8, ls=":", lw=1, label="paper Table 1 (its one map)")
    ax.set_xscale("symlog", linthresh=0.1)
    ax.set_xticks(xs, [k_label(k) for k in KS])
    ax.set_xlabel("k (angle penalty scale)", fontsize=10)
    ax.set_ylabel(label, fontsize=10)
    n = max((e["maps"] for e in planners.values()), default=0)
    ax.set_title(f"{density_label(density)} obstacles, {n} maps: {label}", fontsize=11)
    ax.tick_params(labelsize=9)
    ax.grid(alpha=0.3)
    if legend:  # lower left is free where inflection points fall with k
        ax.legend(fontsize=8, loc="lower left")


def ksweep_figure(stats, path: str | Path, *, note: str = "") -> Path:
    """Inflection points and length against k, per density (rows) and metric (columns):
    paper and exact mode with their 95 % intervals, both baselines as bands, and the
    paper's Table 1 (its one 30 % map) marked. Returns the file written."""
    from matplotlib.figure import Figure

    dens = sorted(stats, key=float)
    fig = Figure(figsize=(11, 3.6 * len(dens) + 0.6))
    for row, d in enumerate(dens):
        for col, field in enumerate(KSWEEP_METRICS):
            # one legend per row, on the inflection points (the length panel's curves would
            # sit under it; the colours are the same)
            draw_ksweep(fig.add_subplot(len(dens), 2, 2 * row + col + 1), stats[d], field, d,
                        legend=field == "inflection_points")
    fig.suptitle("Improved A* against k over random 20 x 20 maps (mean, 95 % interval)"
                 + (f"\n{note}" if note else ""), fontsize=12)
    fig.tight_layout()
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=100)
    return p
