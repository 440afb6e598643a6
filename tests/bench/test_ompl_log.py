"""Splicing our run properties into OMPL's log, checked with OMPL's own log parser."""

import math
import sqlite3

import ompl.base as ob
import ompl.geometric as og
import ompl.tools as ot
import ompl.util as ou
import pytest

from improved_astar.bench.ompl_log import (
    LogFormatError,
    add_progress,
    add_run_properties,
    build_database,
    format_value,
    merge_logs,
)


@pytest.fixture(scope="module")
def two_planner_log(tmp_path_factory):
    """A real OMPL log: RRTConnect (2 runs) and RRT* (2 runs, with progress data)."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(10.0)
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    setup.setStateValidityChecker(lambda s: not (4 < s[0] < 6 and s[1] < 8))
    start, goal = space.allocState(), space.allocState()
    start[0], start[1], goal[0], goal[1] = 1.0, 1.0, 9.0, 1.0
    setup.setStartAndGoalStates(start, goal)
    bench = ot.Benchmark(setup, "splice")
    si = setup.getSpaceInformation()
    bench.addPlanner(og.RRTConnect(si))
    bench.addPlanner(og.RRTstar(si))
    old = ou.getLogLevel()
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    try:
        bench.benchmark(ot.Request(0.05, 1000.0, 2, 0.01, False, False, False))
        path = tmp_path_factory.mktemp("log") / "two.log"
        bench.saveResultsToFile(str(path))
    finally:
        ou.setLogLevel(old)
    text = path.read_text()
    del bench, setup, si, space, bounds, start, goal
    return text


def runs_of(db):
    con = sqlite3.connect(str(db))
    con.row_factory = sqlite3.Row
    rows = [dict(r) for r in con.execute(
        "SELECT runs.*, plannerConfigs.name AS planner FROM runs "
        "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id ORDER BY runs.id")]
    progress = con.execute("SELECT COUNT(*) FROM progress").fetchone()[0]
    con.close()
    return rows, progress


def test_spliced_properties_become_columns(two_planner_log, tmp_path):
    assert "progress properties for each run" in two_planner_log  # RRT* wrote progress data
    extra = {
        "geometric_RRTConnect": [
            {"rk4 length": ("REAL", 12.5), "rk4 inflection points": ("INTEGER", 3),
             "rk4 valid": ("BOOLEAN", True)},
            {"rk4 length": ("REAL", math.nan), "rk4 inflection points": ("INTEGER", None),
             "rk4 valid": ("BOOLEAN", False)}],
        "geometric_RRTstar": [
            {"rk4 length": ("REAL", 0.1 + 0.2), "rk4 inflection points": ("INTEGER", 0),
             "rk4 valid": ("BOOLEAN", True)},
            {"rk4 length": ("REAL", 7.0), "rk4 inflection points": ("INTEGER", 11),
             "rk4 valid": ("BOOLEAN", True)}],
    }
    text = add_run_properties(two_planner_log, extra)
    (tmp_path / "plain.log").write_text(two_planner_log)
    (tmp_path / "ours.log").write_text(text)
    plain, plain_progress = runs_of(build_database(tmp_path / "plain.db", [tmp_path / "plain.log"]))
    ours, ours_progress = runs_of(build_database(tmp_path / "ours.db", [tmp_path / "ours.log"]))
    assert len(ours) == len(plain) == 4
    assert ours_progress == plain_progress > 0  # the progress section still parses
    got = [(r["planner"], r["rk4_length"], r["rk4_inflection_points"], r["rk4_valid"])
           for r in ours]
    assert got == [("geometric_RRTConnect", 12.5, 3, 1), ("geometric_RRTConnect", None, None, 0),
                   ("geometric_RRTstar", 0.1 + 0.2, 0, 1), ("geometric_RRTstar", 7.0, 11, 1)]
    for a, b in zip(plain, ours, strict=True):  # OMPL's own columns are untouched
        assert {k: v for k, v in b.items() if not k.startswith("rk4")} == a


def test_untouched_when_nothing_to_add(two_planner_log):
    assert add_run_properties(two_planner_log, {}) == two_planner_log


def test_errors(two_planner_log):
    with pytest.raises(ValueError, match="extra properties for 1 runs, the log has 2"):
        add_run_properties(two_planner_log, {"geometric_RRTConnect": [{"a": ("REAL", 1)}]})
    with pytest.raises(ValueError, match="not in the log"):
        add_run_properties(two_planner_log, {"geometric_PRM": []})
    with pytest.raises(ValueError, match="type must be"):
        add_run_properties(two_planner_log,
                           {"geometric_RRTConnect": [{"a": ("TEXT", 1)}, {"a": ("TEXT", 2)}]})
    with pytest.raises(ValueError, match="property name"):
        add_run_properties(two_planner_log,
                           {"geometric_RRTConnect": [{"a;b": ("REAL", 1)}, {"a;b": ("REAL", 2)}]})
    with pytest.raises(LogFormatError):
        add_run_properties("not a log", {})


def test_format_value():
    assert format_value(0.1, "REAL") == "0.1" and float(format_value(1 / 3, "REAL")) == 1 / 3
    assert format_value(math.inf, "REAL") == "nan" and format_value(None, "INTEGER") == "nan"
    assert format_value(True, "BOOLEAN") == "1" and format_value(4.0, "INTEGER") == "4"


def _with_experiment_properties(log, seed, job):
    """The log as one harness job writes it: experiment properties first."""
    lines = log.split("\n")
    at = next(i for i, ln in enumerate(lines) if ln.startswith("Experiment "))
    old = next((i for i, ln in enumerate(lines) if ln.endswith(" experiment properties")), None)
    if old is not None:  # the wheel writes an (empty) list of its own
        del lines[old:old + 1 + int(lines[old].split()[0])]
    lines[at + 1:at + 1] = ["3 experiment properties", "job_id VARCHAR(16) = " + job,
                            "problem VARCHAR(64) = p", f"run_seed INTEGER = {seed}"]
    return "\n".join(lines)


def test_merged_jobs_are_one_experiment_with_planners_side_by_side(two_planner_log, tmp_path):
    jobs = [_with_experiment_properties(two_planner_log, seed, f"job{seed}") for seed in (3, 4)]
    merged = merge_logs(jobs)
    (tmp_path / "merged.log").write_text(merged)
    db = build_database(tmp_path / "merged.db", [tmp_path / "merged.log"])
    rows, progress = runs_of(db)
    single, single_progress = runs_of(build_database(tmp_path / "single.db",
                                                     [_write(tmp_path, jobs[0])]))
    assert len(rows) == 8 and progress == 2 * single_progress > 0  # RRT*'s, of both jobs
    by_planner = {}
    for r in rows:
        by_planner.setdefault(r["planner"], []).append(r["run_seed"])
    assert by_planner == {"geometric_RRTConnect": [3, 3, 4, 4], "geometric_RRTstar": [3, 3, 4, 4]}
    con = sqlite3.connect(str(db))
    [(n, problem)] = con.execute("SELECT COUNT(*), problem FROM experiments").fetchall()
    cols = [c[1] for c in con.execute("PRAGMA table_info(experiments)")]
    con.close()
    assert n == 1 and problem == "p" and "job_id" not in cols  # differing text: dropped
    # the runs of one job's log are unchanged
    assert [r["time"] for r in rows if r["run_seed"] == 3] == [r["time"] for r in single]


def _write(tmp_path, text):
    path = tmp_path / "single.log"
    path.write_text(text)
    return path


def test_merge_rejects_different_experiments(two_planner_log):
    other = two_planner_log.replace("Experiment splice", "Experiment other", 1)
    with pytest.raises(ValueError, match="different experiments"):
        merge_logs([two_planner_log, other])
    with pytest.raises(ValueError, match="no logs"):
        merge_logs([])
    assert merge_logs([two_planner_log]).count("geometric_RRTstar") == 1


PROGRESS = {"best cost": "REAL", "time": "REAL"}


def test_spliced_progress_reaches_the_progress_table_and_merges(two_planner_log, tmp_path):
    """Progress data for RRTConnect's two runs (which have none) is read by OMPL's parser
    into the progress table beside RRT*'s own, sample for sample; merged logs keep it."""
    runs = [[{"time": 0.0125, "best cost": 12.5}, {"time": 0.03, "best cost": 11.25}],
            [{"time": 0.02, "best cost": math.inf}]]
    text = add_progress(two_planner_log, PROGRESS, {"geometric_RRTConnect": runs})
    assert ("2 progress properties for each run\nbest cost REAL\ntime REAL\n2 runs\n"
            "12.5,0.0125,;11.25,0.03,;\nnan,0.02,;\n.") in text  # OMPL's layout, inf as nan
    for name, logs in (("one", [text]), ("merged", [text, text])):
        path = tmp_path / f"{name}.log"
        path.write_text(merge_logs(logs) if len(logs) > 1 else logs[0])
        db = build_database(tmp_path / f"{name}.db", [path])
        con = sqlite3.connect(str(db))
        rows = con.execute(
            "SELECT progress.time, progress.best_cost FROM progress JOIN runs ON "
            "progress.runid = runs.id JOIN plannerConfigs ON runs.plannerid = "
            "plannerConfigs.id WHERE plannerConfigs.name = 'geometric_RRTConnect' "
            "ORDER BY runs.id, progress.time").fetchall()
        rrtstar = con.execute(
            "SELECT COUNT(*) FROM progress JOIN runs ON progress.runid = runs.id JOIN "
            "plannerConfigs ON runs.plannerid = plannerConfigs.id WHERE "
            "plannerConfigs.name = 'geometric_RRTstar'").fetchone()[0]
        con.close()
        assert rows == [(0.0125, 12.5), (0.03, 11.25), (0.02, None)] * len(logs)
        assert rrtstar > 0


def test_progress_errors(two_planner_log):
    one = {"geometric_RRTConnect": [[], []]}
    with pytest.raises(ValueError, match="progress data already"):
        add_progress(two_planner_log, PROGRESS, {"geometric_RRTstar": [[], []]})
    with pytest.raises(ValueError, match="progress for 1 runs, the log has 2"):
        add_progress(two_planner_log, PROGRESS, {"geometric_RRTConnect": [[]]})
    with pytest.raises(ValueError, match="'time' REAL"):
        add_progress(two_planner_log, {"best cost": "REAL"}, one)
    with pytest.raises(ValueError, match="exactly"):
        add_progress(two_planner_log, PROGRESS,
                     {"geometric_RRTConnect": [[{"time": 0.1}], []]})
    with pytest.raises(ValueError, match="same time"):
        add_progress(two_planner_log, PROGRESS, {"geometric_RRTConnect": [
            [{"time": 0.1, "best cost": 1.0}, {"time": 0.1, "best cost": 0.5}], []]})
    with pytest.raises(ValueError, match="not in the log"):
        add_progress(two_planner_log, PROGRESS, {"geometric_PRM": [[]]})
    assert add_progress(two_planner_log, PROGRESS, {}) == two_planner_log
