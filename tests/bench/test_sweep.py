"""A small sweep end to end; resume; failures; worker processes vs a Dask LocalCluster."""

import csv
import math
import sqlite3
import subprocess
import sys

import pytest

from improved_astar.bench.configs import PlannerConfig, load_pipelines, load_planners
from improved_astar.bench.engines import InProcessEngine, ProcessEngine
from improved_astar.bench.jobs import make_jobs
from improved_astar.bench.ompl_log import read_table
from improved_astar.bench.problems import load_problem
from improved_astar.bench.sweep import load_records, run_sweep
from improved_astar.metrics import METRICS
from improved_astar.search.plan import plan
from tests.bench.conftest import PLANNERS

PROBLEMS = ["random:12x12:0.25:1", "random:12x12:0.25:2"]
PIPES = ["none", "reduceVertices"]


def small_jobs(planners=("astar", "improved_k2_exact", "thetastar", "rrtconnect"), runs=1):
    return make_jobs(PROBLEMS, load_planners(PLANNERS, list(planners)),
                     load_pipelines(PLANNERS, PIPES), runs=runs, time_limit=0.1)


def comparable(db):
    """Runs joined to their job, minus what legitimately changes between two sweeps
    (timings, memory, row ids)."""
    rows = read_table(db, "SELECT experiments.name AS problem, plannerConfigs.name AS planner, "
                          "runs.* FROM runs JOIN experiments ON runs.experimentid = experiments.id "
                          "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
                          "ORDER BY runs.id")
    drop = {"id", "experimentid", "plannerid", "time", "memory"}
    return [{k: v for k, v in r.items() if k not in drop and not k.endswith("_time")}
            for r in rows]


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    jobs = small_jobs()
    result = run_sweep(jobs, out, InProcessEngine(), progress=False)
    return jobs, out, result


def test_database_loads_with_ompl_tools_and_has_our_properties(swept, tmp_path):
    jobs, out, result = swept
    assert (result.total, result.ran, result.failed) == (8, 8, 0)
    db = result.database
    # one experiment per problem, in job order, with every planner's runs side by side
    exps = read_table(db, "SELECT id, name FROM experiments ORDER BY id")
    assert [e["name"] for e in exps] == PROBLEMS
    per_exp = read_table(db, "SELECT experimentid, COUNT(DISTINCT plannerid) AS planners, "
                             "COUNT(*) AS runs FROM runs GROUP BY experimentid")
    assert [(r["planners"], r["runs"]) for r in per_exp] == [(4, 4), (4, 4)]
    runs = read_table(db, "SELECT * FROM runs")
    assert len(runs) == 8
    assert sorted(r["run_seed"] for r in runs) == sorted(j.seed for j in jobs)
    for run in runs:
        assert run["solved"] == 1
        for pipe in PIPES:
            for m in (*(m.name for m in METRICS), "time", "valid", "exact_free"):
                assert run[f"{pipe}_{m}"] is not None, (pipe, m)
    # Planner Arena's views exist
    assert read_table(db, "SELECT * FROM bestPlannerConfigs")
    # OMPL's own command-line tool builds the same runs from our experiment logs
    logs = sorted((out / "experiments").glob("*.log"))
    assert len(logs) == len(PROBLEMS)
    script = [sys.executable, "-m", "ompl.ompl_benchmark_statistics"]
    proc = subprocess.run([*script, *map(str, logs), "-d", str(tmp_path / "cli.db")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    con = sqlite3.connect(str(tmp_path / "cli.db"))
    n, total = con.execute("SELECT COUNT(*), SUM(none_length) FROM runs").fetchone()
    con.close()
    assert n == 8
    assert total == pytest.approx(sum(r["none_length"] for r in runs), rel=1e-12)


def test_csv_agrees_with_the_database(swept):
    jobs, out, result = swept
    with open(out / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 8 * len(PIPES)
    db_rows = read_table(result.database,
                         "SELECT experiments.name AS problem, plannerConfigs.name AS planner, "
                         "runs.* FROM runs JOIN experiments ON runs.experimentid = experiments.id "
                         "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id")
    by_run = {(r["problem"], r["planner"], r["run_seed"]): r for r in db_rows}
    assert len(by_run) == len(db_rows)
    for row in rows:
        run = by_run[(row["problem"], f"geometric_{row['planner']}", int(row["seed"]))]
        key = row["pipeline"]
        for m in (m.name for m in METRICS):
            assert float(row[m]) == pytest.approx(run[f"{key}_{m}"], rel=1e-12, abs=1e-12), m
        assert int(row["valid"]) == run[f"{key}_valid"]
        assert float(row["plan_time"]) == pytest.approx(run["time"], rel=1e-9)
        assert int(row["solved"]) == run["solved"]


def test_grid_lengths_match_an_independent_search(swept):
    jobs, out, result = swept
    with open(out / "runs.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["pipeline"] == "none"]
    for row in rows:
        if row["planner"] == "astar":
            p = load_problem(row["problem"])
            ref = plan(p.grid, p.start, p.goal, method="astar", heuristic="euclidean")
            assert float(row["length"]) == pytest.approx(ref.length, rel=1e-12)
        if row["planner"] == "improved_k2_exact":
            p = load_problem(row["problem"])
            ref = plan(p.grid, p.start, p.goal, method="improved", k=2.0, mode="exact")
            assert float(row["length"]) == pytest.approx(ref.length, rel=1e-12)


def test_summary_and_figures_are_written(swept):
    jobs, out, result = swept
    summary = (out / "summary.md").read_text()
    for name in ("astar", "improved_k2_exact", "thetastar", "rrtconnect", "reduceVertices"):
        assert f"| {name} |" in summary or f"| {name} | " in summary
    assert "## random:12x12:0.25" in summary
    figs = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert figs == ["box_random_12x12_0.25.png", "paths_random_12x12_0.25_1.png",
                    "paths_random_12x12_0.25_2.png"]
    for f in (out / "figures").glob("*.png"):
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 5000


class Interrupt(Exception):
    pass


def test_interrupted_sweep_resumes_to_the_same_database(swept, tmp_path):
    jobs, _, uninterrupted = swept
    seen = []

    def stop_after_three(record):
        seen.append(record["job_id"])
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(jobs, tmp_path, InProcessEngine(), progress=False, on_result=stop_after_three)
    assert set(load_records(tmp_path)) == set(seen)
    assert not (tmp_path / "results.db").exists()
    ran_again = []
    resumed = run_sweep(jobs, tmp_path, InProcessEngine(), progress=False,
                        on_result=lambda r: ran_again.append(r["job_id"]))
    assert (resumed.ran, resumed.skipped) == (5, 3)
    assert not set(ran_again) & set(seen)  # finished runs were not redone
    assert comparable(resumed.database) == comparable(uninterrupted.database)
    # a third call has nothing to do
    again = run_sweep(jobs, tmp_path, InProcessEngine(), progress=False, finish=False)
    assert (again.ran, again.skipped) == (0, 8)


def test_a_truncated_results_line_is_ignored_on_resume(swept, tmp_path):
    jobs, _, _ = swept
    run_sweep(jobs[:2], tmp_path, InProcessEngine(), progress=False, finish=False)
    with open(tmp_path / "results.jsonl", "a") as fh:
        fh.write('{"job_id": "cut-of')  # a sweep killed in the middle of a write
    assert len(load_records(tmp_path)) == 2


def test_failing_runs_are_recorded_and_the_sweep_goes_on(tmp_path):
    pipes = load_pipelines(PLANNERS, ["none"])
    good = load_planners(PLANNERS, ["astar"])
    crash = [PlannerConfig("bad_k", "grid", {"method": "improved", "k": -1.0})]
    jobs = (make_jobs(["random:10x10:0.2:1"], good + crash, pipes, time_limit=0.1)
            + make_jobs(["movingai:no-such-map:0"], good, pipes, time_limit=0.1,
                        data_dir=str(tmp_path)))
    result = run_sweep(jobs, tmp_path, InProcessEngine(), progress=False)
    assert (result.ran, result.failed) == (3, 1)
    runs = read_table(result.database, "SELECT plannerConfigs.name AS planner, status FROM runs "
                                       "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id")
    assert sorted((r["planner"], r["status"]) for r in runs) == [
        ("geometric_astar", 6), ("geometric_bad_k", 7)]  # exact solution, crash
    [err] = read_table(result.database, "SELECT * FROM bench_errors")
    assert err["problem"] == "movingai:no-such-map:0" and "not found" in err["error"]
    with open(tmp_path / "runs.csv", newline="") as fh:
        status = sorted(r["status"] for r in csv.DictReader(fh))
    assert status == ["crash", "error", "exact solution"]
    assert "Failed jobs" in (tmp_path / "summary.md").read_text()
    # failed jobs are done for resume; --retry-failed runs them again
    assert run_sweep(jobs, tmp_path, InProcessEngine(), progress=False, finish=False).ran == 0
    retry = run_sweep(jobs, tmp_path, InProcessEngine(), progress=False, finish=False,
                      retry_failed=True)
    assert retry.ran == 1


def metrics_of(db):
    rows = comparable(db)
    return sorted((r["problem"], r["planner"], tuple(v for k, v in sorted(r.items())
                                                    if not isinstance(v, float) or
                                                    math.isfinite(v))) for r in rows)


@pytest.mark.slow
def test_worker_processes_and_dask_give_identical_metrics(tmp_path):
    distributed = pytest.importorskip("distributed")
    from improved_astar.bench.engines import DaskEngine

    jobs = small_jobs(planners=("astar", "improved_k2_paper", "thetastar"))
    local = run_sweep(jobs, tmp_path / "local", ProcessEngine(2), progress=False,
                      report_options={"figures": False})
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            dask = run_sweep(jobs, tmp_path / "dask", DaskEngine(client), progress=False,
                             report_options={"figures": False})
    assert local.ran == dask.ran == len(jobs)
    assert metrics_of(local.database) == metrics_of(dask.database)
    assert comparable(local.database) == comparable(dask.database)  # also the same order


def test_a_user_problem_benchmarks_end_to_end(tmp_path):
    """examples/own_problem.py (analytic obstacles, no grid) with ImprovedAStar, RRTConnect,
    RRT*, PRM, raw and with the smoothing pipelines: OMPL's database, summary, figures."""
    from tests.bench.conftest import REPO

    spec = f"{REPO / 'examples' / 'own_problem.py'}:problem"
    pipes = ["none", "rk4", "reduceVertices+rk4"]
    jobs = make_jobs([spec], load_planners(PLANNERS, ["improved_lattice_k2", "rrtconnect",
                                                      "rrtstar", "prm"]),
                     load_pipelines(PLANNERS, pipes), time_limit=0.2)
    result = run_sweep(jobs, tmp_path, InProcessEngine(), progress=False)
    assert (result.ran, result.failed) == (4, 0)
    # OMPL checks a motion at states spaced by the checking resolution, so between two valid
    # ones it may cut into an obstacle grown by the disc's radius r, by at most the sagitta of
    # the sharpest curve of that grown boundary over half a spacing: a box corner, radius r.
    # (RRT* and PRM within 0.2 s find different paths on a loaded machine: 0.296 was seen.)
    own = load_problem(spec)
    si = own.setup.getSpaceInformation()
    spacing = si.getStateValidityCheckingResolution() * si.getMaximumExtent()
    r = 0.3  # the disc robot's radius
    assert spacing / 2 < r
    clearance_floor = math.sqrt(r * r - (spacing / 2) ** 2)
    runs = read_table(result.database, "SELECT plannerConfigs.name AS planner, runs.* FROM runs "
                                       "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id")
    assert sorted(r["planner"] for r in runs) == ["geometric_improved_lattice_k2", "geometric_prm",
                                                  "geometric_rrtconnect", "geometric_rrtstar"]
    for run in runs:
        assert run["solved"] == 1, run["planner"]
        for pipe in (p.replace("+", "_") for p in pipes):
            assert run[f"{pipe}_valid"] == 1 and run[f"{pipe}_exact_free"] == 1
            assert run[f"{pipe}_min_clearance"] > clearance_floor
            assert run[f"{pipe}_optimality_gap"] is None  # no published length: NULL
        assert run["reference_length"] is None
    [exp] = read_table(result.database, "SELECT * FROM experiments")
    assert exp["robot"] == "own checker"
    # OMPL's own tool reads the experiment log
    logs = sorted((tmp_path / "experiments").glob("*.log"))
    proc = subprocess.run([sys.executable, "-m", "ompl.ompl_benchmark_statistics",
                           *map(str, logs), "-d", str(tmp_path / "cli.db")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    con = sqlite3.connect(str(tmp_path / "cli.db"))
    assert con.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 4
    con.close()
    summary = (tmp_path / "summary.md").read_text()
    assert "| improved_lattice_k2 | reduceVertices+rk4 | 1 | 1 | 1 | 1 |" in summary
    assert "Optimality gap" not in summary
    figs = sorted(p.name for p in (tmp_path / "figures").glob("*.png"))
    assert len(figs) == 2 and figs[1].startswith("paths_") and figs[0].startswith("box_")
