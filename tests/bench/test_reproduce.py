"""reproduce on a handful of maps: every table, claim and figure is produced, and the numbers
that can be checked independently are right."""

import pytest

from improved_astar.bench.engines import InProcessEngine
from improved_astar.bench.problems import load_problem
from improved_astar.bench.reproduce import PAPER_TABLE1, PAPER_TABLE2, reproduce
from improved_astar.search.plan import plan
from tests.bench.conftest import PLANNERS


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    text = reproduce(out, InProcessEngine(), maps=2, comparator_maps=1, runs=1,
                     time_limit=0.05, progress=False, config_dir=PLANNERS)
    return out, text


@pytest.mark.slow
def test_report_has_every_table_and_claim(report):
    out, text = report
    assert (out / "report.md").read_text() == text
    for heading in ("## Table 1", "## Table 2", "## Random 20 x 20 maps", "## Theta*, RRT*, PRM",
                    "## Claims"):
        assert heading in text
    for k, (length, _nodes, _infl, ms) in PAPER_TABLE1.items():
        assert f"| {k:g} | {length:.2f} |" in text and f"| {ms:.3f} |" in text
    assert text.count("direction agrees") + text.count("**direction differs**") >= 10
    for stage in ("table1", "table2", "random", "comparators"):
        assert (out / stage / "results.db").is_file()
    for name in ("figure3_k_sweep.png", "figure4_single_obstacle.png",
                 "figure5_narrow_channel.png", "figure6_random20.png"):
        assert (out / name).stat().st_size > 10_000


def test_table2_basic_lengths_are_the_basic_astar_lengths(report):
    _, text = report
    for name in PAPER_TABLE2:
        p = load_problem(f"paper:{name}")
        ref = plan(p.grid, p.start, p.goal, method="astar", heuristic="euclidean")
        row = next(line for line in text.splitlines() if line.startswith(f"| {name} |"))
        ours_before = float(row.split("|")[3])
        assert ours_before == pytest.approx(ref.length, abs=0.005)
        nodes_before = int(row.split("|")[9])
        assert nodes_before == len(ref.path)
