"""The improved-astar console script."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from improved_astar.cli import main
from tests.conftest import PAPER_MAPS
from tests.reference import dense_free


def test_cli_plan_smooth_option(capsys, tmp_path):
    import json

    from improved_astar.cli import main

    maps = Path(__file__).resolve().parents[1] / "examples" / "maps"
    args = ["plan", str(maps / "random20.yaml"), "--start", "0", "0", "--goal", "19", "19"]
    assert main(args + ["--smooth", "reduceVertices,rk4", "--json",
                        "--plot", str(tmp_path / "p.png")]) == 0
    payload = json.loads(capsys.readouterr().out)
    (entry,) = payload["smoothed"]
    assert entry["label"].endswith("+ reduceVertices+rk4")
    pts = np.array(entry["points"])
    from improved_astar.maps import load_map

    assert len(pts) > 2 and dense_free(pts, load_map(maps / "random20.yaml"))
    assert entry["length"] <= payload["results"][0]["length"]
    assert (tmp_path / "p.png").stat().st_size > 0
    with pytest.raises(SystemExit):
        main(args + ["--smooth", "rk4,nope"])
    assert "valid: reduceVertices" in capsys.readouterr().err


MAP = str(PAPER_MAPS / "random20.yaml")


def test_plan_prints_metrics_and_plots(tmp_path, capsys):
    out = tmp_path / "fig.png"
    rc = main(["plan", MAP, "--start", "0", "0", "--goal", "19", "19",
               "--method", "astar", "improved", "--plot", str(out)])
    text = capsys.readouterr().out
    assert rc == 0
    assert "basic A*" in text and "improved (exact, k=2)" in text and "inflect" in text
    assert out.stat().st_size > 5000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_json(capsys):
    rc = main(["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--method", "astar",
               "--json"])
    data = json.loads(capsys.readouterr().out)
    assert rc == 0
    (res,) = data["results"]
    assert res["found"] and abs(res["length"] - 29.2132) < 1e-3
    assert res["cells"][0] == [0, 0] and res["cells"][-1] == [19, 19]


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "improved_astar.cli", *args],
                          capture_output=True, text=True, timeout=120)


@pytest.mark.slow
def test_errors_are_one_line_without_traceback(tmp_path):
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 1\nwidth 2\nmap\n.x\n")
    cases = [
        ["plan", str(bad), "--start", "0", "0", "--goal", "1", "0"],
        ["plan", str(tmp_path / "missing.map"), "--start", "0", "0", "--goal", "1", "0"],
        ["plan", MAP, "--start", "0", "0", "--goal", "25", "3"],
        ["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--k", "-2"],
        ["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--k", "nan"],
    ]
    for args in cases:
        r = run_cli(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert "Traceback" not in r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("improved-astar: error: ")
        assert r.stdout == ""
    assert "bad.map:5:" in run_cli(*cases[0]).stderr


def test_unreachable_goal_exits_1(tmp_path):
    m = tmp_path / "split.map"
    m.write_text("type octile\nheight 2\nwidth 3\nmap\n.@.\n.@.\n")
    r = run_cli("plan", str(m), "--start", "0", "0", "--goal", "2", "1")
    assert r.returncode == 1 and "no path" in r.stdout and r.stderr == ""


def test_demo_runs_on_the_paper_maps(tmp_path):
    r = run_cli("demo", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    for name in ("single_obstacle", "narrow_channel", "random20", "random30"):
        assert name in r.stdout and (tmp_path / f"{name}.png").is_file()


def test_only_the_users_errors_are_one_line(monkeypatch, capsys):
    # The user's input: one line, exit 2 (a PlanningError from the search here) ...
    assert main(["plan", MAP, "--start", "0", "0", "--goal", "6", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "goal (6, 0) is on an obstacle" in err
    # ... while a bug inside the library is not dressed up as a user error: it propagates.
    from improved_astar import cli

    def broken(*args, **kwargs):
        raise ValueError("an internal bug")

    monkeypatch.setattr(cli, "plan", broken)
    with pytest.raises(ValueError, match="an internal bug"):
        main(["plan", MAP, "--start", "0", "0", "--goal", "19", "19"])


def test_the_options_offered_are_the_searchs_own():
    from improved_astar.cli import build_parser
    from improved_astar.search.options import Diagonal, Heuristic, Method, Mode, SearchOptions

    plan_parser = build_parser()._subparsers._group_actions[0].choices["plan"]
    actions = {a.dest: a for a in plan_parser._actions}
    for dest, kind in (("method", Method), ("mode", Mode), ("diagonal", Diagonal),
                       ("heuristic", Heuristic)):
        assert tuple(actions[dest].choices) == kind.values()
    assert actions["k"].default == SearchOptions().k == 2.0


def test_plan_epsilon_bounds_exact_mode(capsys):
    args = ["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--json"]
    assert main(args) == 0
    (optimal,) = json.loads(capsys.readouterr().out)["results"]
    assert main(args + ["--method", "astar", "improved", "--epsilon", "1.5"]) == 0
    basic, bounded = json.loads(capsys.readouterr().out)["results"]
    assert bounded["label"] == "improved (exact, k=2, epsilon=1.5)"
    assert optimal["cost"] <= bounded["cost"] <= 1.5 * optimal["cost"] + 1e-9
    assert basic["label"] == "basic A*"  # optimal methods ignore the bound
    assert main(args + ["--epsilon", "0.5"]) == 2
    assert "epsilon must be in [1, 1000], got 0.5" in capsys.readouterr().err


def test_plan_anytime_reports_its_rounds(capsys):
    args = ["plan", MAP, "--start", "0", "0", "--goal", "19", "19", "--json"]
    assert main(args) == 0
    (optimal,) = json.loads(capsys.readouterr().out)["results"]
    assert main(args + ["--anytime", "30"]) == 0
    data = json.loads(capsys.readouterr().out)
    (best,) = data["results"]
    bounds = [r["bound"] for r in data["anytime"]]
    assert bounds == sorted(bounds, reverse=True) and bounds[0] == 3.0 and bounds[-1] == 1.0
    assert all(r["cost"] <= r["bound"] * optimal["cost"] + 1e-9 for r in data["anytime"])
    assert best["cost"] == pytest.approx(optimal["cost"])
    assert best["label"] == "improved (exact, k=2, anytime 30 s: bound 1)"
    assert main(args + ["--anytime", "-1"]) == 2
    assert "--anytime must be seconds >= 0, got -1" in capsys.readouterr().err
