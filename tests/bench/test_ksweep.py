"""The k sweep over many maps: its statistics against their definition on hand-made rows, and
on reproduce's handful of maps every planner of both densities."""

import json
import math

import numpy as np
from scipy import stats

from improved_astar.bench.ksweep import ksweep_statistics, ksweep_table
from improved_astar.bench.paper_experiments import BASELINES, KS


def test_ksweep_statistics_are_means_and_t_intervals_of_the_raw_paths():
    rows = [{"family": "random:20x20:0.3", "planner": "astar", "pipeline": "none",
             "length": length, "inflection_points": turns}
            for length, turns in ((10.0, 4), (12.0, 6), (14.0, 2))]
    rows += [{"family": "random:20x20:0.3", "planner": "astar", "pipeline": "rk4",
              "length": 1.0, "inflection_points": 0},  # smoothed: not a raw path
             {"family": "random:20x20:0.3", "planner": "astar", "pipeline": "none",
              "length": None, "inflection_points": None},  # not solved: not counted
             {"family": "paper:random30", "planner": "astar", "pipeline": "none",
              "length": 5.0, "inflection_points": 1}]  # not a random map
    got = ksweep_statistics(rows)
    assert set(got) == {"0.3"} and set(got["0.3"]) == {"astar"}
    entry = got["0.3"]["astar"]
    assert entry["maps"] == 3
    for field, values in (("length", [10.0, 12.0, 14.0]), ("inflection_points", [4, 6, 2])):
        lo, hi = stats.t.interval(0.95, len(values) - 1, loc=np.mean(values),
                                  scale=stats.sem(values))
        np.testing.assert_allclose(entry[field], [np.mean(values), lo, hi], rtol=1e-12)
    table = ksweep_table(got)
    assert "| 30 % | basic A* (jump points) | - | 3 | 4.00 [-0.97, 8.97] | 12.00 [7.03, " \
           "16.97] |" in table


def test_the_sweep_covers_every_planner_of_both_densities(reproduction):
    numbers = json.loads((reproduction[0] / "numbers.json").read_text())
    for dens, planners in numbers["ksweep"].items():
        assert set(planners) == {*BASELINES, *(f"improved_k{k:g}_{m}" for k in KS
                                               for m in ("paper", "exact"))}
        assert all(e["maps"] == 2 for e in planners.values()), dens
    assert set(numbers["ksweep"]) == {"0.2", "0.3"}
    assert all(math.isfinite(e["length"][0]) for p in numbers["ksweep"].values()
               for e in p.values())
