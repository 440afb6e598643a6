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
from tests.bench.conftest import PLANNERS, REPO

MOVINGAI = REPO.parent / "shared" / "data" / "movingai"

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


OWN_PROBLEM = f"{REPO / 'examples' / 'own_problem.py'}:problem"


def test_user_problem_without_a_grid_gets_metrics_from_its_clearance_function():
    from improved_astar.bench.problems import load_problem as load
    from improved_astar.metrics import path_length

    cfg = PlannerConfig("rrtconnect", "ompl", {}, "RRTConnect")
    rec = run_job(job(cfg, ("none", "rk4"), problem=OWN_PROBLEM, time_limit=0.5))
    assert rec["status"] == "ok" and rec["ompl"]["status ENUM"] == "6", rec["error"]
    clearance = load(OWN_PROBLEM).clearance
    for name in ("none", "rk4"):
        res = rec["pipelines"][name]
        pts = np.asarray(res["path"])  # the problem's own coordinates (metres)
        assert res["length"] == pytest.approx(path_length(pts), rel=1e-6)  # pts: 6 decimals
        # an independent dense sampling of the polyline (1 mm) bounds the reported minimum
        dense = np.concatenate([a + np.linspace(0, 1, 1 + int(np.ceil(
            np.linalg.norm(b - a) / 1e-3)))[:, None] * (b - a) for a, b in zip(pts[:-1], pts[1:])])
        exact = clearance(dense).min()
        assert exact - 1e-3 <= res["min_clearance"] <= exact + 0.01
        assert res["exact_free"] and res["valid"] and res["optimality_gap"] is None
    # the disc robot (0.3 m) keeps its centre that far from every obstacle
    assert rec["pipelines"]["none"]["min_clearance"] > 0.3
    # the RK4 stage moved the path and kept it valid
    assert rec["pipelines"]["rk4"]["path"] != rec["pipelines"]["none"]["path"]


def test_user_problem_errors_are_records_not_tracebacks():
    rec = run_job(job(PlannerConfig("astar", "grid", {"method": "astar"}), problem=OWN_PROBLEM))
    assert rec["status"] == "error" and "searches the cells of a GridMap" in rec["error"]
    cfg = PlannerConfig("rrtconnect", "ompl", {}, "RRTConnect")
    rec = run_job(job(cfg, problem=OWN_PROBLEM, robot="circle:0.2"))
    assert rec["status"] == "error" and "brings its own validity checker" in rec["error"]


def test_a_user_problem_with_a_grid_runs_the_grid_planners_like_the_builtin_one(tmp_path):
    # the same map as a built-in problem and as a user's SimpleSetup + GridMap
    (tmp_path / "mine.py").write_text(
        "from ompl import geometric as og\n"
        "from improved_astar.bench.problems import load_problem\n"
        "from improved_astar.ompl.space_information import make_space_information\n"
        "from improved_astar.ompl.spaces import make_state\n\n"
        "def problem():\n"
        f"    grid = load_problem({PROBLEM!r}).grid\n"
        "    si = make_space_information(grid, kind='r2')\n"
        "    ss = og.SimpleSetup(si)\n"
        "    ss.setStartAndGoalStates(make_state(si, 0.5, 0.5), make_state(si, 13.5, 13.5))\n"
        "    return ss, grid\n")
    cfg = PlannerConfig("improved_k2_exact", "grid", {"method": "improved", "k": 2.0})
    mine = run_job(job(cfg, ("none", "reduceVertices+rk4"),
                       problem=f"{tmp_path / 'mine.py'}:problem"))
    ours = run_job(job(cfg, ("none", "reduceVertices+rk4")))
    assert mine["status"] == ours["status"] == "ok", mine["error"]
    for name in ("none", "reduceVertices+rk4"):
        a, b = mine["pipelines"][name], ours["pipelines"][name]
        assert a["path"] == b["path"]  # in cells, like the built-in problem
        for m in ("length", "inflection_points", "min_clearance", "exact_free"):
            assert a[m] == pytest.approx(b[m], rel=1e-12), m


@pytest.mark.skipif(not MOVINGAI.is_dir(), reason="shared MovingAI data not present")
def test_optimality_gap_against_the_published_length():
    from improved_astar.maps import load_scenarios

    scen = load_scenarios(MOVINGAI / "den312d-random-1.scen")
    pipes = load_pipelines(PLANNERS, ["none", "rk4"])
    for i in (0, 1, 2):
        astar, theta = (run_job(j) for j in make_jobs(
            [f"movingai:den312d:{i}"], [PlannerConfig("astar", "grid", {"method": "astar"}),
                                        PlannerConfig("thetastar", "grid", {"method": "theta*"})],
            pipes, data_dir=str(MOVINGAI)))
        ref = scen[i].optimal_length
        assert astar["reference_length"] == ref
        raw = astar["pipelines"]["none"]
        # basic A* is the published 8-connected optimum (printed with 8 decimals)
        assert abs(raw["length"] - ref) < 1e-6
        assert raw["optimality_gap"] == pytest.approx(raw["length"] / ref - 1, abs=1e-15)
        # any-angle and smoothed paths may beat the 8-connected optimum: negative gaps
        assert theta["pipelines"]["none"]["optimality_gap"] <= 1e-9
        assert astar["pipelines"]["rk4"]["optimality_gap"] < 0


def test_first_runs_in_a_fresh_worker_are_not_outliers():
    """One-time costs (numba cache loading, first-call imports) are paid in the warm-up:
    in a new worker process the first timed run is of the same order of magnitude as the
    later ones. Without the warm-up the first RK4 call took about 10 ms of CPU against
    0.9 ms for the later ones, an order of magnitude more; with it, 1.0-1.5 times (compared on
    CPU time: wall time on a shared machine has preemption spikes of several ms)."""
    from improved_astar.bench.engines import ProcessEngine

    cfg = PlannerConfig("astar", "grid", {"method": "astar"})
    jobs = make_jobs(["random:5x5:0.1:1"], [cfg], load_pipelines(PLANNERS, ["rk4"]), runs=6,
                     time_limit=0.5)
    engine = ProcessEngine(1)
    try:
        records = sorted((r for _, r in engine.run(jobs)), key=lambda r: r["seed"])
    finally:
        engine.close()
    assert all(r["status"] == "ok" for r in records)
    cpu = [r["pipelines"]["rk4"]["cpu_time"] for r in records]
    # the same order of magnitude: log10 of the ratio rounds to 0 (ratio within 1/3.16-3.16)
    assert round(np.log10(cpu[0] / np.median(cpu[1:]))) == 0, cpu
    # the warm-up ran once, before the first run, and cost more than a run
    warm = [r["warm_up_time"] for r in records]
    assert warm[0] > cpu[0] and all(w < 0.01 for w in warm[1:])


def test_no_run_inherits_state_from_the_one_before():
    # ImprovedAStar would continue a search it was not cleared of; the problem's map caches
    # (distance fields, padded grids) would make a later run cheaper. Run the same lattice job
    # after other work in this process: the same search, call for call.
    from improved_astar.bench.configs import load_planner

    cfg = load_planner(PLANNERS / "improved_lattice_k2.toml")
    first = run_job(job(cfg, ("none", "rk4")))
    run_job(job(cfg, ("none", "rk4"), problem="random:14x14:0.1:2"))
    again = run_job(job(cfg, ("none", "rk4"), seed=2))
    assert first["status"] == again["status"] == "ok"
    a, b = first["planner_stats"], again["planner_stats"]
    assert a["expansions"] > 0 and a["state_checks"] > 0
    for key in ("expansions", "state_checks", "motion_checks", "repairs", "levels",
                "lattice_cost"):
        assert a[key] == b[key], key
    assert first["pipelines"]["rk4"]["path"] == again["pipelines"]["rk4"]["path"]
    assert first["pid"] == again["pid"]


def test_ompl_benchmark_clears_the_planner_before_every_run():
    """What the fairness rests on (checked on the ompl 2.0.1 wheel): ot.Benchmark allocates the
    planner once per benchmark() call and clears it before each run and after the last. The
    harness makes one Benchmark per job, so every job has a new planner, cleared as well."""
    import ompl.base as ob
    import ompl.geometric as og
    import ompl.tools as ot
    import ompl.util as ou

    calls = []

    class Spy(ob.Planner):
        def __init__(self, si):
            super().__init__(si, "Spy")

        def solve(self, ptc):
            calls.append("solve")
            return ob.PlannerStatus(ob.PlannerStatus.PlannerStatusType.TIMEOUT)

        def clear(self):
            calls.append("clear")
            super().clear()

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    setup.setStateValidityChecker(lambda s: True)
    start, goal = space.allocState(), space.allocState()
    start[0] = start[1] = 0.1
    goal[0] = goal[1] = 0.9
    setup.setStartAndGoalStates(start, goal)
    made = []
    bench = ot.Benchmark(setup, "spy")
    bench.addPlannerAllocator(lambda si: made.append(Spy(si)) or made[-1])
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    try:
        bench.benchmark(ot.Request(0.01, 100.0, 3, 0.05, False, False, False))
    finally:
        ou.setLogLevel(level)
    assert len(made) == 1
    assert calls == ["clear", "solve"] * 3 + ["clear"]


def test_anytime_lattice_planner_records_its_best_cost_as_ompl_progress(tmp_path):
    """ImprovedAStar's best cost at each better path, in the database's progress table as
    OMPL's anytime planners record theirs; it falls to the solution length OMPL records."""
    cfg = PlannerConfig("lattice-anytime", "lattice", {"k": 2.0, "headings": 8,
                                                       "anytime": True})
    rec = run_job(job(cfg, problem="random:40x40:0.25:3"))
    assert rec["status"] == "ok" and rec["error"] is None
    progress = rec["planner_stats"]["progress"]
    assert len(progress) >= 3  # first path, then better ones
    (tmp_path / "a.log").write_text(rec["log"])
    db = build_database(tmp_path / "a.db", [tmp_path / "a.log"])
    rows = read_table(db, "SELECT time, best_cost FROM progress ORDER BY time")
    assert [(r["time"], r["best_cost"]) for r in rows] == [tuple(p) for p in progress]
    times, costs = zip(*progress, strict=True)
    assert 0 < times[0] and all(b > a for a, b in zip(times, times[1:]))
    assert times[-1] <= float(rec["ompl"]["time REAL"])
    assert all(b <= a for a, b in zip(costs, costs[1:])) and costs[-1] < costs[0]
    assert costs[-1] == pytest.approx(float(rec["ompl"]["solution length REAL"]), rel=1e-5)
