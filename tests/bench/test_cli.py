"""The bench command as users run it: clean output, clear errors."""

import subprocess
import sys

import pytest

from tests.bench.conftest import PLANNERS, REPO


def bench(*args, cwd):
    env = {"PYTHONPATH": str(REPO / "src"), "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, "-m", "improved_astar.bench", "--config-dir",
                           str(PLANNERS), *args], capture_output=True, text=True, cwd=cwd,
                          env=env, timeout=120)


@pytest.mark.slow
def test_bench_runs_and_exits_cleanly(tmp_path):
    out = tmp_path / "res"
    proc = bench("--problems", "random:10x10:0.2:1-2", "--planners", "astar", "thetastar",
                 "--workers", "0", "--no-figures", "--out", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "4 runs: 4 ran, 0 already done, 0 failed" in proc.stdout
    assert "leaked" not in proc.stderr and "Info:" not in proc.stdout + proc.stderr
    assert "4/4" in proc.stderr  # the progress bar went to stderr
    assert (out / "results.db").is_file() and (out / "runs.csv").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]  # no .console litter
    again = bench("--problems", "random:10x10:0.2:1-2", "--planners", "astar", "thetastar",
                  "--workers", "0", "--no-figures", "--no-progress", "--out", str(out),
                  cwd=tmp_path)
    assert "4 runs: 0 ran, 4 already done" in again.stdout


def test_bad_arguments_get_clear_errors(tmp_path):
    proc = bench("--problems", "random:10x10:0.2:1", "--planners", "rrtstr", cwd=tmp_path)
    assert proc.returncode == 2
    assert "rrtstr.toml" in proc.stderr and "did you mean 'rrtstar'" in proc.stderr
    proc = bench("--problems", "randum:1", cwd=tmp_path)
    assert proc.returncode == 2 and "unknown problem kind 'randum'" in proc.stderr
    proc = bench("--problems", "random:10x10:0.2:1", "--robot", "blob", cwd=tmp_path)
    assert proc.returncode == 2 and "unknown robot 'blob'" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_list(tmp_path):
    proc = bench("--list", cwd=tmp_path)
    assert proc.returncode == 0
    assert "improved_k2_exact" in proc.stdout and "reduceVertices -> rk4" in proc.stdout


def test_bench_your_own_problem_module(tmp_path):
    import shutil

    shutil.copy(REPO / "examples" / "own_problem.py", tmp_path / "own_problem.py")
    out = tmp_path / "res"
    # module:function, importable from the directory the user stands in
    proc = bench("--problems", "own_problem:problem", "--planners", "astar", "rrtconnect",
                 "--pipelines", "none", "reduceVertices", "--time-limit", "0.2", "--workers",
                 "0", "--no-figures", "--no-progress", "--out", str(out), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "own_problem:problem gives no GridMap, so the grid planners (astar)" in proc.stderr
    assert "1 runs: 1 ran, 0 already done, 0 failed" in proc.stdout
    assert "leaked" not in proc.stderr and "Traceback" not in proc.stderr
    # the example also runs as a script, quietly
    env = {"PYTHONPATH": str(REPO / "src"), "PATH": "/usr/bin:/bin"}
    script = subprocess.run([sys.executable, "own_problem.py"], capture_output=True, text=True,
                            cwd=tmp_path, env=env, timeout=120)
    assert script.returncode == 0 and script.stdout.startswith("RRTConnect: ")
    assert script.stderr == "", script.stderr
    proc = bench("--problems", "own_problem:problem", "no_such_module:problem", "--robot",
                 "circle:0.3", "--out", str(out), cwd=tmp_path)
    assert proc.returncode == 2 and "brings its own validity checker" in proc.stderr
    assert "Traceback" not in proc.stderr
