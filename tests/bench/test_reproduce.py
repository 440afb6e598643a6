"""reproduce on a handful of maps: every table, claim and figure is produced, and numbers.json
and the README's section are what the report says (the tables themselves: test_paper_tables.py,
the k sweep: test_ksweep.py, the README's block: test_readme_section.py)."""

import json

import pytest

from improved_astar.bench.readme_section import readme_section
from improved_astar.bench.reproduce import PAPER_TABLE1


@pytest.mark.slow
def test_report_has_every_table_and_claim(reproduction):
    out, text = reproduction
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


def test_the_numbers_and_the_readme_section_are_the_report(reproduction):
    out, text = reproduction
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


def test_every_name_of_the_reproduction_stays_importable_from_reproduce():
    # The experiments, the tables, the k sweep and the README's section have modules of
    # their own; what was importable from reproduce before still is, and is the same object.
    from improved_astar.bench import ksweep, paper_experiments, reproduce
    from improved_astar.bench import readme_section as readme_module

    homes = {paper_experiments: ("BASELINES", "COMPARATOR_PIPES", "DENSITIES", "KS",
                                 "PAPER_TABLE1", "PAPER_TABLE2", "RK4_PIPE",
                                 "TABLE1_NODES_OMITTED", "Stage", "stages"),
             ksweep: ("KSWEEP_METRICS", "draw_ksweep", "ksweep_figure", "ksweep_statistics"),
             readme_module: ("README_BEGIN", "README_END", "readme_block", "readme_section",
                             "update_readme")}
    for home, names in homes.items():
        for name in names:
            assert getattr(reproduce, name) is getattr(home, name), name
    assert set(reproduce.__all__) == {n for names in homes.values() for n in names} | {
        "reproduce"}
