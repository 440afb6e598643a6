"""The reproduction's tables, on reproduce's handful of maps: every length, node count and
inflection count of Table 1 and Table 2 is the search on the map."""

import json

import pytest

from improved_astar.bench.configs import load_planners
from improved_astar.bench.paper_experiments import BASELINES, KS, PAPER_TABLE1, PAPER_TABLE2
from improved_astar.bench.problems import load_problem
from improved_astar.metrics import inflection_points
from improved_astar.search.plan import plan
from tests.bench.conftest import PLANNERS


def _cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip().strip("|").split("|")]


def test_table1_is_the_searches_on_the_map(reproduction):
    """Every length, node count and inflection count of Table 1 is plan() on paper:random30
    with the planner's own configuration; nodes in the paper's convention (without start and
    goal) and ours (with both)."""
    _, text = reproduction
    p = load_problem("paper:random30")
    configs = {c.name: c.params for c in load_planners(PLANNERS)}

    def ours(name):
        r = plan(p.grid, p.start, p.goal, **configs[name])
        return f"{r.length:.2f}", len(r.cells) - 2, len(r.cells), inflection_points(r.path)

    section = text.split("## Table 1")[1].split("## Table 2")[0]
    table = next(b for b in section.split("\n\n") if b.startswith("| k | length"))
    rows = {_cells(line)[0]: _cells(line) for line in table.splitlines()[2:]}
    assert "the first of 20000 seeds tried" in section and "k > 0 were not used" in section
    for k in KS:
        cells = rows[f"{k:g}"]
        pp, ee = ours(f"improved_k{k:g}_paper"), ours(f"improved_k{k:g}_exact")
        assert cells[2] == f"{pp[0]} / {ee[0]}"
        assert cells[4] == f"{pp[1]} / {ee[1]} [{pp[2]} / {ee[2]}]"
        assert cells[6] == f"{pp[3]} / {ee[3]}"
    for name, label in BASELINES.items():
        cells = rows[label]
        b = ours(name)
        assert cells[2] == b[0] and cells[4] == f"{b[1]} [{b[2]}]" and cells[6] == str(b[3])


def test_the_map_gives_the_papers_k0_row_in_table1(reproduction):
    """The seed rule, seen through the reproduction: every k = 0 entry is the paper's."""
    _, text = reproduction
    numbers = json.loads((reproduction[0] / "numbers.json").read_text())
    length, nodes, infl, _ = PAPER_TABLE1[0]
    for name in (*BASELINES, "improved_k0_paper", "improved_k0_exact"):
        row = numbers["table1"]["ours"][name]
        assert (round(row["length"], 2), row["nodes_paper"], row["inflection_points"]) == (
            length, nodes, infl)
        assert row["nodes"] == nodes + 2
    assert numbers["run"]["random30_seed"] is not None



def test_table2_basic_lengths_are_the_basic_astar_lengths(reproduction):
    _, text = reproduction
    for name in PAPER_TABLE2:
        p = load_problem(f"paper:{name}")
        ref = plan(p.grid, p.start, p.goal, method="astar", heuristic="euclidean")
        row = next(line for line in text.splitlines() if line.startswith(f"| {name} |"))
        ours_before = float(row.split("|")[3])
        assert ours_before == pytest.approx(ref.length, abs=0.005)
        nodes_before = int(row.split("|")[9])
        assert nodes_before == len(ref.path)
