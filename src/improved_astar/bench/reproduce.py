"""``improved-astar reproduce``: the paper's experiments with one command, our numbers next to
the paper's, plus what the paper cannot give (hundreds of random maps with confidence
intervals, both A* baselines, and the sampling planners and Theta* with every smoother).

Everything runs as ordinary bench sweeps (``<out>/<stage>/``: OMPL logs, Planner Arena
database, CSV, figures), so an interrupted ``reproduce`` resumes, and ``report.md``,
``numbers.json`` and ``readme_section.md`` are rebuilt from the records: no number in them is
typed by hand.

The stages, the paper's tables and the planner names are declared in
:mod:`improved_astar.bench.paper_experiments`; the tables and claims are computed by
:mod:`improved_astar.bench.paper_tables`, the k sweep over many maps by
:mod:`improved_astar.bench.ksweep`, the README's section rendered by
:mod:`improved_astar.bench.readme_section`. This module runs the stages, draws the paper's
figures again (Figures 3 to 6) and writes the report; every name of those modules that was
defined here before is importable from here too.

The maps are ours (the paper's are not published), so what can be compared is the direction
and rough size of each effect; the report says, claim by claim, whether ours agree.
``timing.json`` keeps each stage's running time, summed over the invocations that ran some of
its jobs (a resume adds its own, a rebuild nothing): the section's duration.
``readme_section.md`` is the README's "Where we agree with the paper", rendered by
:func:`readme_section` from ``numbers.json``; ``improved-astar reproduce --update-readme``
writes both into the repository (``docs/reproduction.json`` and the README block between
the ``reproduce`` markers), and a test checks the README block is the rendering of that file.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from .ksweep import KSWEEP_METRICS, draw_ksweep, ksweep_figure, ksweep_statistics, ksweep_table
from .paper_experiments import BASELINES as BASELINES
from .paper_experiments import COMPARATOR_PIPES as COMPARATOR_PIPES
from .paper_experiments import DENSITIES as DENSITIES
from .paper_experiments import KS, PAPER_TABLE2, RK4_PIPE, Stage, k_label, stages
from .paper_experiments import PAPER_TABLE1 as PAPER_TABLE1
from .paper_experiments import TABLE1_NODES_OMITTED as TABLE1_NODES_OMITTED
from .paper_tables import comparators, random_maps, table1, table2
from .readme_section import README_BEGIN, README_END, readme_block, readme_section, update_readme

# A name imported as itself (``X as X``) is only re-exported: importable from here, as
# before the split.
__all__ = ["BASELINES", "COMPARATOR_PIPES", "DENSITIES", "KS", "KSWEEP_METRICS", "PAPER_TABLE1",
           "PAPER_TABLE2", "README_BEGIN", "README_END", "RK4_PIPE", "TABLE1_NODES_OMITTED",
           "Stage", "draw_ksweep", "ksweep_figure", "ksweep_statistics", "readme_block",
           "readme_section", "reproduce", "stages", "update_readme"]


def _rows(out: Path, stage: Stage, jobs) -> list[dict[str, Any]]:
    from .report import csv_rows
    from .sweep import load_records

    records = load_records(out / stage.name)
    return csv_rows(records[j.job_id] for j in jobs if j.job_id in records)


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

    from ..metrics import inflection_points, path_length
    from ..plotting import plot_paths, save_figure
    from .problems import load_problem

    written = []
    recs = _records(out, st["table1"])
    p = load_problem("paper:random30")
    fig, axes = plt.subplots(2, 6, figsize=(26, 9.4))
    for row, mode in enumerate(("paper", "exact")):
        for col, k in enumerate(KS):
            path = _first(recs, p.spec, f"improved_k{k_label(k)}_{mode}")
            ax = axes[row][col]
            title = f"{mode} mode, k = {k_label(k)}"
            if path is not None:
                title += (f"\nlength {path_length(path):.2f}, "
                          f"{inflection_points(path)} inflection points")
            plot_paths(p.grid, {} if path is None else {f"k = {k_label(k)}": path}, start=p.start,
                       goal=p.goal, title=title, ax=ax)
            if ax.get_legend() is not None:  # the title says it all; legends would overlap
                ax.get_legend().remove()
    fig.suptitle("Figure 3 analogue: improved A* on the random 30 % map", fontsize=14)
    fig.tight_layout()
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


def _random30_choice(paper_dir) -> dict[str, int | None]:
    """The seed and the number of seeds tried, from the comment make_paper_maps.py wrote into
    the random30 map's YAML."""
    import re

    from ..data import paper_maps_dir

    d = Path(paper_dir) if paper_dir is not None else paper_maps_dir()
    text = (d / "random30.yaml").read_text(encoding="utf-8")
    seed, tried = re.search(r"seed (\d+)", text), re.search(r"first of (\d+) tried", text)
    return {"random30_seed": int(seed[1]) if seed else None,
            "random30_seeds_tried": int(tried[1]) if tried else None}


# -- driver ---------------------------------------------------------------------------------
def reproduce(out_dir: str | Path, engine, *, maps: int = 500, comparator_maps: int = 100,
              runs: int = 10, time_limit: float = 0.2, progress: bool = True,
              config_dir=None, paper_dir=None) -> str:
    """Run (or resume) every stage, write ``report.md``, ``numbers.json``,
    ``readme_section.md`` and the figures into ``out_dir``; returns the report's markdown.

    Examples
    --------
    >>> from improved_astar.bench.engines import InProcessEngine
    >>> text = reproduce("out/repro", InProcessEngine(), maps=2, comparator_maps=1,
    ...                  runs=1, progress=False)  # doctest: +SKIP
    """
    from .configs import load_pipelines, load_planners
    from .jobs import make_jobs
    from .problems import expand_specs
    from .sweep import run_sweep

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plan = {s.name: s for s in stages(maps, comparator_maps, runs, time_limit)}
    rows = {}
    # the seconds each stage's jobs took, summed over the invocations that ran some (a resume
    # adds its own; rebuilding the report from finished records adds nothing)
    timing_file = out / "timing.json"
    timing = json.loads(timing_file.read_text(encoding="utf-8")) if timing_file.is_file() \
        else {}
    for s in plan.values():
        if progress:
            print(f"reproduce: stage {s.name}", file=sys.stderr)
        t_stage = time.perf_counter()
        jobs = make_jobs(expand_specs(s.problems, paper_dir=paper_dir),
                         load_planners(config_dir, list(s.planners)),
                         load_pipelines(config_dir, list(s.pipelines)), runs=s.runs,
                         time_limit=s.time_limit,
                         paper_dir=None if paper_dir is None else str(paper_dir))
        result = run_sweep(jobs, out / s.name, engine, progress=progress,
                           report_options={"figures": s.path_figures is not None,
                                           "max_path_figures": s.path_figures or 0})
        if result.ran:
            timing[s.name] = timing.get(s.name, 0.0) + time.perf_counter() - t_stage
            timing_file.write_text(json.dumps(timing, indent=1) + "\n", encoding="utf-8")
        rows[s.name] = _rows(out, s, jobs)
    choice = _random30_choice(paper_dir)
    t1, c1, n1 = table1(rows["table1"], choice)
    t2, c2, n2 = table2(rows["table2"])
    tr, cr, nr = random_maps(rows["random"])
    tc, nc = comparators(rows["comparators"])
    stats = ksweep_statistics(rows["random"] + rows["ksweep"])
    tk = ksweep_table(stats)
    figs = _figures(out, plan)
    figs.append(ksweep_figure(stats, out / "ksweep_random.png",
                              note="improved-astar reproduce: every map of the random stages"))
    numbers = {"run": {"maps": maps, "comparator_maps": comparator_maps, "runs": runs,
                       "time_limit": time_limit, "workers": getattr(engine, "workers", None),
                       "elapsed_s": sum(timing.values()), "stage_s": timing, **choice},
               "table1": n1, "table2": n2, "random": nr, "ksweep": stats, "comparators": nc}
    (out / "numbers.json").write_text(json.dumps(numbers, indent=1, sort_keys=True) + "\n",
                                      encoding="utf-8")
    (out / "readme_section.md").write_text(readme_section(numbers), encoding="utf-8")
    text = "\n".join(
        ["# Reproduction of the paper's experiments", "",
         "Our maps are redrawn after the paper's description (its maps are not published), so "
         "the numbers cannot match; what is checked is the direction of each effect.", "",
         *t1, "", *t2, "", *tr, "", *tk, "", *tc, "", "## Claims", "", *c1, *c2, *cr, "",
         "Figures: " + ", ".join(f.name for f in figs), "",
         f"Per-stage OMPL databases, CSVs and figures: {', '.join(plan)} under {out}; the "
         "numbers of this report in numbers.json, the README's section in readme_section.md.",
         ""])
    (out / "report.md").write_text(text, encoding="utf-8")
    return text
