"""A clean interpreter exit: no nanobind "leaked instances" report from the package's objects,
and no side effects on the user's own objects (no exit hook touches their globals)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"
MAPS = Path(__file__).resolve().parents[2] / "examples" / "maps"


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=120, env={"PYTHONPATH": str(SRC), "PATH": ""})


def test_the_packages_objects_in_user_globals_exit_clean_and_untouched():
    # Every kind of object the package makes, kept in __main__'s globals until exit, and the
    # user's own exit handler, registered before the package is imported, still sees them.
    done = _run(f"""
        import atexit

        def users_own_handler():
            print("handler sees", type(ss).__name__, type(planner).__name__, len(report.stages))

        atexit.register(users_own_handler)

        import numpy as np
        from ompl import base as ob, geometric as og, tools as ot, util as ou
        import improved_astar as ia
        from improved_astar.ompl import GridSearchPlanner

        ou.setLogLevel(ou.LOG_NONE)
        grid = ia.load_map({str(MAPS / "random20.yaml")!r})
        world = ia.CollisionWorld.from_grid(grid)
        si = ia.make_space_information(
            grid, lambda si: ia.FCLValidityChecker(si, world, ia.Footprint.circle(0.3)))
        ss = og.SimpleSetup(si)
        planner = ia.ImprovedAStar(si)
        ss.setPlanner(planner)
        start, goal = si.allocState(), si.allocState()
        start.setXY(0.5, 0.5); goal.setXY(19.5, 19.5)
        ss.setStartAndGoalStates(start, goal)
        assert ss.solve(5.0)
        path = og.PathGeometric(ss.getSolutionPath())
        data = planner.lattice_planner_data()
        smoother = ia.RK4Smoother(si, grid=grid)
        report = ia.simplify_path(path, si, ["reduceVertices", "rk4"], rk4=smoother)
        grid_si = ia.make_space_information(grid)
        bench_setup = og.SimpleSetup(grid_si)
        bench_setup.setStartAndGoalStates(ia.ompl.make_state(grid_si, 0.5, 0.5),
                                          ia.ompl.make_state(grid_si, 19.5, 19.5))
        bench = ot.Benchmark(bench_setup, "exit")
        bench.addPlannerAllocator(lambda si_: GridSearchPlanner(si_, grid, "astar",
                                                                method="astar"))
        bench.benchmark(ot.Request(1.0, 1000.0, 2, 0.05, False, False, False))
        print("ran")
    """)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:2] == ["ran", "handler sees SimpleSetup ImprovedAStar 2"]
    assert "leak" not in done.stderr, done.stderr


def test_the_leak_report_is_seen_where_it_happens():
    # The control: the wheel does report leaks, for a user's own Python subclasses left in
    # __main__ (their methods' globals hold the objects that hold them). That is the user's
    # program and the package leaves it alone: the check above could fail.
    done = _run("""
        from ompl import base as ob, geometric as og

        class Checker(ob.StateValidityChecker):
            def isValid(self, state):
                return True

        class Planner(ob.Planner):
            def __init__(self, si):
                super().__init__(si, "Planner")
            def solve(self, ptc):
                return ob.PlannerStatus(False, False)

        space = ob.SE2StateSpace()
        bounds = ob.RealVectorBounds(2); bounds.setLow(0); bounds.setHigh(10)
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        ss.setStateValidityChecker(Checker(ss.getSpaceInformation()))
        start, goal = space.allocState(), space.allocState()
        start.setXY(1, 1); goal.setXY(9, 9)
        ss.setStartAndGoalStates(start, goal)
        ss.setPlanner(Planner(ss.getSpaceInformation()))
        status = ss.solve(0.01)
        import improved_astar.ompl  # importing the package changes nothing of this
        print("ran")
    """)
    assert done.returncode == 0 and "ran" in done.stdout, done.stderr
    assert "nanobind: leaked" in done.stderr
