"""improved-astar pareto: the families read from the planner files, the goal check on known
numbers, and a one-map run end to end."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from improved_astar import ParameterError
from improved_astar.bench.configs import load_planners
from improved_astar.bench.engines import make_engine
from improved_astar.bench.pareto import families, goal_table, pareto
from improved_astar.cli import build_parser

PLANNERS = Path(__file__).resolve().parents[2] / "planners"


def test_families_come_from_the_planner_files_in_order_of_k():
    fams = {f.label: f for f in families(load_planners(PLANNERS))}
    assert fams["basic A*"].planners == ("astar",)
    assert fams["Theta*"].planners == ("thetastar",)
    paper = fams["improved A*, paper mode (k sweep)"]
    assert paper.ks == (0, 0.1, 1, 2, 5, 10)
    assert paper.planners[3] == "improved_k2_paper"
    assert fams["improved A*, exact mode (k sweep)"].planners[-1] == "improved_k10_exact"
    theta = fams["improved Theta* (k sweep)"]
    assert theta.ks == (0, 0.1, 0.25, 0.5, 1, 2, 5, 10)
    assert theta.planners[0] == "improved_thetastar_k0"
    assert fams["improved visibility, optimal (k sweep)"].ks == (0, 0.1, 0.25, 0.5, 1, 2)
    # a grid method this module does not name (another issue's) still gets its family
    from improved_astar.bench.configs import PlannerConfig

    extra = [PlannerConfig(f"new_k{k}", "grid", {"method": "astar", "k": k}) for k in (1, 0)]
    assert fams["textbook A*"].planners == ("textbook",)
    new = families([*load_planners(PLANNERS), PlannerConfig("tb", "grid",
                                                            {"method": "textbook"}),
                    PlannerConfig("fs", "grid", {"method": "future-search"})])
    assert fams["textbook A*"] == {f.label: f for f in new}["textbook A*"]  # default only
    assert [f.planners for f in new if f.label == "future-search"] == [("fs",)]
    assert families(extra) == []  # basic A*: only its default configuration


def _rows(planner, pipeline, values, field):
    return [{"family": "random:20x20:0.2", "planner": planner, "pipeline": pipeline,
             "problem": f"random:20x20:0.2:{i}", field: v} for i, v in enumerate(values)]


def test_goal_table_pairs_maps_and_applies_the_three_thresholds():
    fams = [f for f in families(load_planners(PLANNERS)) if "Theta" in f.label]
    rows = []
    for planner, turns, length, smooth in (
            ("thetastar", [10, 10, 10, 10], [30.0, 30.0, 31.0, 31.0], [29.0] * 4),
            ("improved_thetastar_k0.5", [8, 7, 8, 7], [30.1, 30.2, 31.1, 31.2], [28.9] * 4),
            ("improved_thetastar_k1", [7, 7, 7, 7], [31.0, 31.0, 32.0, 32.0], [28.9] * 4),
            ("improved_thetastar_k2", [7, 7, 7, 7], [30.0, 30.0, 31.0, 31.0], [29.5] * 4)):
        for r in _rows(planner, "none", turns, "inflection_points"):
            r["length"] = length[int(r["problem"].rsplit(":", 1)[1])]
            rows.append(r)
        rows += _rows(planner, "rk4", smooth, "length")
    lines, verdict = goal_table(rows, fams)
    table = {line.split(" | ")[1]: line for line in lines if line.startswith("| 20% |")}
    # k = 0.5: -25 % turns, +0.5 % length, -0.3 % after RK4: meets
    assert "-25.0 [" in table["0.5"] and "0.49 [" in table["0.5"] and table["0.5"].endswith(
        "| yes |")
    assert table["1"].endswith("| no |")  # +3.3 % length
    assert table["2"].endswith("| no |")  # longer after RK4
    assert verdict[0.2] == 0.5 and verdict[0.3] is None


def test_one_map_end_to_end(tmp_path):
    config = tmp_path / "planners"
    (config / "pipelines").mkdir(parents=True)
    shutil.copy(PLANNERS / "thetastar.toml", config)
    text = (PLANNERS / "improved_thetastar.toml").read_text()
    (config / "improved_thetastar.toml").write_text(  # the shipped file, two of its k
        text[:text.index("k = [")] + "k = [0.0, 1.0]\n")
    for name in ("none", "rk4"):
        shutil.copy(PLANNERS / "pipelines" / f"{name}.toml", config / "pipelines")
    text = pareto(tmp_path / "out", make_engine(0), maps=1, sampling_maps=0, progress=False,
                  config_dir=config)
    for name in ("pareto.png", "pareto_any_angle.png"):
        png = tmp_path / "out" / name
        assert png.stat().st_size > 50_000 and png.read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "out" / "pareto.md").read_text() == text
    for d in ("20%", "30%"):  # Theta* and improved Theta* at k = 0 are the same path
        goal = [line for line in text.splitlines() if line.startswith(f"| {d} | 0 | 1 |")]
        assert goal and "| 0.0 | 0.00 | 0.00 | no |" in goal[0]
    with pytest.raises(ParameterError, match="maps"):
        pareto(tmp_path / "bad", make_engine(0), maps=0)


def test_the_cli_has_the_subcommand():
    args = build_parser().parse_args(["pareto", "--maps", "3", "--sampling-maps", "1"])
    assert (args.maps, args.sampling_maps, args.out) == (3, 1, Path("pareto-results"))
