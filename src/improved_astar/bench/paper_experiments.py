"""The paper's experiments as data: its published Table 1 and Table 2, what the reproduction
compares (the k values, the two A* baselines, the densities, the smoothers) and the stages that
run them (:func:`stages`), each named once; the planner names follow the shipped
``planners/*.toml`` (:func:`improved_planner`). :mod:`improved_astar.bench.reproduce` runs the
stages, :mod:`improved_astar.bench.paper_tables` compares their rows with the tables.

The stages (bench sweeps, ``<out>/<stage>/``):

* ``table1``: the paper's random 30 % map (``examples/maps/make_paper_maps.py``: the first
  seed whose k = 0 searches give the paper's whole k = 0 row), improved A* at k = 0, 0.1, 1,
  2, 5, 10 in paper and exact mode and both baselines (basic A* by jump point search,
  textbook A* over every cell), ``runs`` timed runs each;
* ``table2``: single obstacle, narrow channel, random 20 %: basic A* against improved A*
  (k = 2) with the RK4 smoother;
* ``random``: ``maps`` random 20 x 20 maps per density (20 %, 30 %): both baselines and
  improved A* (k = 2, both modes), raw and with RK4;
* ``ksweep``: the same maps, improved A* at the other k of Table 1, both modes, raw: with
  ``random`` the k sweep over hundreds of maps (:mod:`improved_astar.bench.ksweep`);
* ``comparators``: the first ``comparator_maps`` of those maps: Theta*, RRT*, PRM with every
  smoother.

Node counts: our ``nodes`` metric counts every point of the path, start and goal included.
The paper's Table 1 counts the cells without start and goal (its k = 0 row: length 30.38 =
13 sqrt(2) + 12 is 25 steps, 26 cells, "24 nodes"); its Table 2 counts both ends (29.21 =
15 sqrt(2) + 8: 23 steps, "24 nodes"). The tables show the paper's convention beside ours.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["BASELINES", "COMPARATOR_PIPES", "DENSITIES", "KS", "PAPER_TABLE1", "PAPER_TABLE2",
           "RK4_PIPE", "TABLE1_NODES_OMITTED", "Stage", "density_label", "improved_planner",
           "k_label", "stages"]

KS = (0, 0.1, 1, 2, 5, 10)
#: Table 1 of the paper, k -> (path length, path nodes without start and goal, inflection
#: points, search time ms)
PAPER_TABLE1 = {0: (30.38, 24, 13, 28.169), 0.1: (30.38, 24, 11, 29.641),
                1: (30.38, 24, 11, 43.452), 2: (30.97, 25, 8, 44.801),
                5: (30.97, 25, 8, 54.925), 10: (33.31, 29, 8, 55.870)}
#: Table 2 of the paper, map -> (length before, after, nodes before, after)
PAPER_TABLE2 = {"single_obstacle": (29.21, 28.08, 24, 13),
                "narrow_channel": (37.56, 35.57, 34, 32),
                "random20": (29.21, 28.14, 24, 15)}
#: The two k = 0 baselines, planner configuration -> what the tables call it.
BASELINES = {"astar": "basic A* (jump points)", "textbook": "textbook A* (cells)"}
#: Table 1 counts the nodes without start and goal, Table 2 with both (module docstring).
TABLE1_NODES_OMITTED = 2
DENSITIES = (0.2, 0.3)
#: The smoother of the paper's experiments (table2, random): the ``paper`` preset, eq. 6-9
#: literally (no clearance constraint), so the reproduction runs the paper's method.
RK4_PIPE = "rk4_paper"
COMPARATOR_PIPES = ("none", "rk4", "reduceVertices", "smoothBSpline", "reduceVertices+rk4")


@dataclass(frozen=True)
class Stage:
    """One bench sweep of the reproduction: problems x planners x pipelines, ``runs`` runs
    each with ``time_limit`` seconds."""

    name: str
    problems: tuple[str, ...]
    planners: tuple[str, ...]
    pipelines: tuple[str, ...]
    runs: int
    time_limit: float
    #: paths figures the stage's sweep draws (besides its box plots); None: no figures
    path_figures: int | None


def k_label(k: float) -> str:
    """``k`` as the tables and the planner names write it: ``0.1``, ``2``."""
    return f"{k:g}"


def improved_planner(k: float, mode: str) -> str:
    """The shipped planner configuration of improved A* at ``k`` in ``mode`` (``paper`` or
    ``exact``): ``improved_planner(2, "exact") == "improved_k2_exact"``."""
    return f"improved_k{k_label(k)}_{mode}"


def density_label(density: str | float) -> str:
    """An obstacle density as the report writes it: ``"0.3"`` -> ``"30 %"``."""
    return f"{100 * float(density):.0f} %"


def stages(maps: int, comparator_maps: int, runs: int, time_limit: float) -> list[Stage]:
    """The five stages (module documentation) for ``maps`` random maps per density, the
    first ``comparator_maps`` of them for the sampling planners, ``runs`` timed runs of the
    paper's maps and ``time_limit`` seconds for RRT* and PRM."""
    improved = tuple(improved_planner(k, m) for m in ("paper", "exact") for k in KS)
    rand = tuple(f"random:20x20:{d:g}:1-{maps}" for d in DENSITIES)
    comp = tuple(f"random:20x20:{d:g}:1-{comparator_maps}" for d in DENSITIES)
    k2 = (improved_planner(2, "paper"), improved_planner(2, "exact"))
    return [
        Stage("table1", ("paper:random30",), (*BASELINES, *improved), ("none",), runs, 1.0,
              12),
        Stage("table2", tuple(f"paper:{m}" for m in PAPER_TABLE2),
              ("astar", "improved_k2_paper", "improved_k2_exact"), ("none", RK4_PIPE), runs, 1.0,
              12),
        Stage("random", rand, (*BASELINES, *k2), ("none", RK4_PIPE), 1, 1.0, 0),
        Stage("ksweep", rand, tuple(p for p in improved if p not in k2), ("none",), 1, 1.0,
              None),
        Stage("comparators", comp, ("thetastar", "rrtstar", "prm"), COMPARATOR_PIPES, 1,
              time_limit, 0),
    ]
