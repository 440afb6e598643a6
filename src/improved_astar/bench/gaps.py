"""The optimality gap against a published length (MovingAI scenarios): the section of
``summary.md`` that says how far each planner and pipeline ends from the published optimum.

The gap of one run is ``length / reference - 1`` (:func:`.runner.optimality_gap`; database
column ``<pipeline>_optimality_gap``). A published MovingAI length is the 8-connected,
no-corner-cutting optimum printed with 2 to 8 decimals, so a path within
:data:`LENGTH_TOLERANCE` cells of it counts as at the optimum, and an any-angle or smoothed
path may end below it (a negative gap).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from typing import Any

__all__ = ["LENGTH_TOLERANCE", "gap_section"]

#: Cells: the printing precision of published lengths (MovingAI's README: 0.005 covers all).
LENGTH_TOLERANCE = 0.005


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:+.2f} %"


def gap_section(records: Iterable[dict[str, Any]]) -> list[str]:
    """Markdown lines: per family, one row per planner x pipeline over the runs whose problem
    has a published length and whose pipeline has a path; no lines when there is none."""
    from .report import median_ci

    groups: dict[str, dict[tuple[str, str], list[tuple[float, float]]]] = defaultdict(
        lambda: defaultdict(list))
    for rec in records:
        ref = rec.get("reference_length")
        if rec.get("status") != "ok" or ref is None:
            continue
        for pipe, res in rec.get("pipelines", {}).items():
            if res.get("optimality_gap") is not None and res.get("length") is not None:
                groups[rec["family"]][(rec["planner"], pipe)].append(
                    (res["optimality_gap"], res["length"] - ref))
    if not groups:
        return []
    lines = ["## Optimality gap against the published length", "",
             "Gap = path length / published optimum - 1 (8-connected, no corner cutting). "
             f"At the optimum: within {LENGTH_TOLERANCE} cells of it; below: shorter "
             "(any-angle or smoothed paths can be). Median [95 % confidence interval].", ""]
    head = ["family", "planner", "pipeline", "scenarios", "at the optimum", "below",
            "median gap", "mean gap", "max gap"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for family, by_config in groups.items():
        for (planner, pipe), values in by_config.items():
            gaps = [g for g, _ in values]
            diffs = [d for _, d in values]
            med, lo, hi = median_ci(gaps)
            median = _pct(med) + (f" [{_pct(lo)}, {_pct(hi)}]" if lo is not None else " (n<6)")
            lines.append("| " + " | ".join([
                family, planner, pipe, str(len(values)),
                str(sum(abs(d) <= LENGTH_TOLERANCE for d in diffs)),
                str(sum(d < -LENGTH_TOLERANCE for d in diffs)), median,
                _pct(sum(gaps) / len(gaps)), _pct(max(gaps))]) + " |")
    lines.append("")
    return lines
