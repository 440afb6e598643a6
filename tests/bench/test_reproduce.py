"""reproduce on a handful of maps: every table, claim and figure is produced, and every number
of Table 1, of numbers.json and of the README's section comes from the runs."""

import json
import math

import pytest

from improved_astar.bench.configs import load_planners
from improved_astar.bench.engines import InProcessEngine
from improved_astar.bench.problems import load_problem
from improved_astar.bench.reproduce import (
    BASELINES,
    KS,
    PAPER_TABLE1,
    PAPER_TABLE2,
    README_BEGIN,
    README_END,
    readme_block,
    readme_section,
    reproduce,
    update_readme,
)
from improved_astar.metrics import inflection_points
from improved_astar.search.plan import plan
from tests.bench.conftest import PLANNERS, REPO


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
    for heading in ("## Table 1", "## Table 2", "## Random 20 x 20 maps", "## The k sweep",
                    "## Theta*, RRT*, PRM", "## Claims"):
        assert heading in text
    for k, (length, _nodes, _infl, ms) in PAPER_TABLE1.items():
        assert f"| {k:g} | {length:.2f} |" in text and f"| {ms:.3f} |" in text
    assert text.count("direction agrees") + text.count("**direction differs**") >= 10
    for stage in ("table1", "table2", "random", "ksweep", "comparators"):
        assert (out / stage / "results.db").is_file()
    for name in ("figure3_k_sweep.png", "figure4_single_obstacle.png",
                 "figure5_narrow_channel.png", "figure6_random20.png", "ksweep_random.png"):
        assert (out / name).stat().st_size > 10_000


def _cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip().strip("|").split("|")]


def test_table1_is_the_searches_on_the_map(report):
    """Every length, node count and inflection count of Table 1 is plan() on paper:random30
    with the planner's own configuration; nodes in the paper's convention (without start and
    goal) and ours (with both)."""
    _, text = report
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


def test_the_map_gives_the_papers_k0_row_in_table1(report):
    """The seed rule, seen through the reproduction: every k = 0 entry is the paper's."""
    _, text = report
    numbers = json.loads((report[0] / "numbers.json").read_text())
    length, nodes, infl, _ = PAPER_TABLE1[0]
    for name in (*BASELINES, "improved_k0_paper", "improved_k0_exact"):
        row = numbers["table1"]["ours"][name]
        assert (round(row["length"], 2), row["nodes_paper"], row["inflection_points"]) == (
            length, nodes, infl)
        assert row["nodes"] == nodes + 2
    assert numbers["run"]["random30_seed"] is not None


def test_the_numbers_and_the_readme_section_are_the_report(report):
    out, text = report
    numbers = json.loads((out / "numbers.json").read_text())
    assert (out / "readme_section.md").read_text() == readme_section(numbers)
    t1 = numbers["table1"]["ours"]
    e2 = t1["improved_k2_exact"]
    assert f"k = 2: {e2['length']:.2f} / {e2['inflection_points']:.0f};" in readme_section(numbers)
    # the direction table's words follow from the numbers
    for key, (paper_dir, ours_dir) in numbers["table1"]["directions"].items():
        k, mode, field = key.split("|")
        change = t1[f"improved_k{k}_{mode}"][field] - t1[f"improved_k0_{mode}"][field]
        words = ("fewer", "same", "more") if field == "inflection_points" else (
            "shorter", "same", "longer")
        assert ours_dir == words[0 if change < -0.005 else 2 if change > 0.005 else 1]
        paper_change = PAPER_TABLE1[float(k)][0 if field == "length" else 2] - PAPER_TABLE1[0][
            0 if field == "length" else 2]
        assert (paper_dir == words[1]) == (abs(paper_change) < 0.005)
    for dens, planners in numbers["ksweep"].items():
        assert set(planners) == {*BASELINES, *(f"improved_k{k:g}_{m}" for k in KS
                                               for m in ("paper", "exact"))}
        assert all(e["maps"] == 2 for e in planners.values()), dens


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


def test_update_readme_replaces_only_the_marked_block(report, tmp_path):
    out, _ = report
    numbers = json.loads((out / "numbers.json").read_text())
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\nbefore\n{README_BEGIN}\nold text\n{README_END}\nafter\n")
    update_readme(readme, numbers, tmp_path / "numbers.json")
    text = readme.read_text()
    assert text.startswith("# x\n\nbefore\n") and text.endswith(f"{README_END}\nafter\n")
    assert "old text" not in text and readme_block(readme) == readme_section(numbers)
    assert json.loads((tmp_path / "numbers.json").read_text()) == json.loads(
        json.dumps(numbers))
    readme.write_text("no markers\n")
    with pytest.raises(ValueError, match="reproduce:begin"):
        update_readme(readme, numbers, tmp_path / "numbers.json")


def test_the_readme_section_is_the_last_runs_rendering():
    """README.md's "Where we agree with the paper" is readme_section() of
    docs/reproduction.json, which `improved-astar reproduce --update-readme` wrote."""
    numbers = json.loads((REPO / "docs" / "reproduction.json").read_text(encoding="utf-8"))
    assert readme_block(REPO / "README.md") == readme_section(numbers)
    assert numbers["run"]["maps"] >= 500 and math.isfinite(numbers["run"]["elapsed_s"])
