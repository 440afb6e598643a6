"""One job through ompl.tools.Benchmark: grid planners, OMPL planners, failures."""

import numpy as np
import pytest

from improved_astar.bench.configs import PlannerConfig, load_pipelines
from improved_astar.bench.jobs import Job, make_jobs
from improved_astar.bench.ompl_log import build_database, read_table
from improved_astar.bench.problems import load_problem
from improved_astar.bench.runner import run_job
from improved_astar.search.plan import plan
from improved_astar.smoothing.distance import DistanceField
from tests.bench.conftest import PLANNERS

PROBLEM = "random:14x14:0.25:3"


def job(planner: PlannerConfig, pipelines=("none",), seed=1, problem=PROBLEM, robot="point",
        time_limit=0.2) -> Job:
    pipes = load_pipelines(PLANNERS, list(pipelines))
    return make_jobs([problem], [planner], pipes, seed=seed, time_limit=time_limit,
                     robot=robot)[0]


def test_grid_job_returns_the_search_path_and_a_parsable_log(tmp_path):
    cfg = PlannerConfig("astar", "grid", {"method": "astar", "heuristic": "euclidean"})
    rec = run_job(job(cfg))
    assert rec["status"] == "ok" and rec["error"] is None
    p = load_problem(PROBLEM)
    ref = plan(p.grid, p.start, p.goal, method="astar", heuristic="euclidean")
    raw = rec["pipelines"]["none"]
    assert np.allclose(raw["path"], ref.path, atol=1e-6)
    assert raw["length"] == pytest.approx(ref.length, rel=1e-12)
    assert raw["nodes"] == len(ref.path)
    assert raw["valid"] and raw["exact_free"]
    assert rec["ompl"]["correct solution BOOLEAN"] == "1"
    assert float(rec["ompl"]["solution length REAL"]) == pytest.approx(ref.length, rel=1e-5)
    (tmp_path / "a.log").write_text(rec["log"])
    db = build_database(tmp_path / "a.db", [tmp_path / "a.log"])
    [run] = read_table(db, "SELECT * FROM runs")
    assert run["none_length"] == pytest.approx(ref.length, rel=1e-12)
    assert run["none_inflection_points"] == raw["inflection_points"]
    [exp] = read_table(db, "SELECT * FROM experiments")
    assert exp["job_id"] == rec["job_id"] and exp["planner_config"] == "astar"
    assert exp["problem"] == PROBLEM and exp["run_seed"] == 1


def test_pipelines_run_on_the_solution_path():
    cfg = PlannerConfig("astar", "grid", {"method": "astar"})
    rec = run_job(job(cfg, ("none", "reduceVertices", "reduceVertices+rk4")))
    raw, rv, rk = (rec["pipelines"][n] for n in ("none", "reduceVertices", "reduceVertices+rk4"))
    assert rv["nodes"] < raw["nodes"]
    assert rv["length"] <= raw["length"] + 1e-9  # shortcuts never lengthen a path
    assert rv["time"] > 0 and rk["time"] > 0
    for res in (rv, rk):
        assert res["valid"] and res["error"] is None
        assert res["path"][0] == raw["path"][0] and res["path"][-1] == raw["path"][-1]
    # OMPL's shortcuts may graze an obstacle corner (valid at OMPL's check resolution, zero
    # clearance); the RK4 stage guarantees an exactly collision-free curve
    assert rk["exact_free"]


def test_ompl_planner_is_repeatable_per_seed():
    cfg = PlannerConfig("rrtconnect", "ompl", {"range": 3.0}, "RRTConnect")
    a, b = run_job(job(cfg, seed=5)), run_job(job(cfg, seed=5))
    c = run_job(job(cfg, seed=6))
    assert a["status"] == b["status"] == c["status"] == "ok"
    assert a["pipelines"]["none"]["path"] == b["pipelines"]["none"]["path"]
    assert a["pipelines"]["none"]["path"] != c["pipelines"]["none"]["path"]
    assert a["ompl"]["correct solution BOOLEAN"] == "1"


def test_planner_exception_is_a_crash_status_not_a_failed_sweep():
    # k = -1 would be rejected by the config file check; a hand-made job reaches the planner
    rec = run_job(job(PlannerConfig("bad_k", "grid", {"method": "improved", "k": -1.0})))
    assert rec["status"] == "ok"
    assert rec["ompl"]["status ENUM"] == "7"  # OMPL's CRASH
    assert "k" in rec["error"]
    assert rec["log"] is not None and rec["pipelines"]["none"]["length"] is None


def test_harness_errors_become_error_records():
    cfg = PlannerConfig("astar", "grid", {"method": "astar"})
    rec = run_job(job(cfg, problem="movingai:no-such-map:0"))
    assert rec["status"] == "error" and "ProblemError" in rec["error"]
    assert rec["log"] is None
    rec = run_job(job(cfg, robot="circle:0.3"))
    assert rec["status"] == "error" and "point robot" in rec["error"]
    rec = run_job(job(cfg, robot="triangle"))
    assert rec["status"] == "error" and "unknown robot" in rec["error"]


def test_fcl_circle_robot_with_an_ompl_planner():
    cfg = PlannerConfig("rrtconnect", "ompl", {"range": 3.0}, "RRTConnect")
    rec = run_job(job(cfg, robot="circle:0.2", problem="random:14x14:0.1:2"))
    assert rec["status"] == "ok"
    raw = rec["pipelines"]["none"]
    assert raw["valid"]
    # the FCL checker reports real clearance, so OMPL's log does too. OMPL's "solution
    # clearance" is PathGeometric::clearance(), the mean over the path's states of the disc's
    # distance to the obstacles (map border included) = exact centre distance - radius
    field = DistanceField.of(load_problem("random:14x14:0.1:2").grid, border_is_obstacle=True)
    expected = field.distance(np.asarray(raw["path"])).mean() - 0.2
    assert expected > 0
    assert float(rec["ompl"]["solution clearance REAL"]) == pytest.approx(expected, abs=1e-4)


def test_lattice_planner_runs_through_the_benchmark():
    from improved_astar.bench.configs import load_planner

    cfg = load_planner(PLANNERS / "improved_lattice_k2.toml")
    rec = run_job(job(cfg))
    assert rec["status"] == "ok" and rec["ompl"]["status ENUM"] == "6", rec["error"]
    raw = rec["pipelines"]["none"]
    assert raw["valid"] and rec["ompl"]["correct solution BOOLEAN"] == "1"
    p = load_problem(PROBLEM)
    assert np.allclose(raw["path"][0], np.add(p.start, 0.5))
    assert np.allclose(raw["path"][-1], np.add(p.goal, 0.5))
