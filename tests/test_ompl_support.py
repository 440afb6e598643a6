import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og

from improved_astar.maps import GridMap
from improved_astar.ompl_support import (
    array_to_path,
    make_space,
    make_space_information,
    make_state,
    path_to_array,
    space_kind,
)

SRC = Path(__file__).resolve().parents[1] / "src"


def test_make_space_bounds_are_the_world_extent():
    grid = GridMap(np.zeros((6, 10), bool), resolution=0.5, origin=(2.0, -1.0))
    for kind, cls in (("se2", ob.SE2StateSpace), ("r2", ob.RealVectorStateSpace)):
        space = make_space(grid, kind)
        assert isinstance(space, cls)
        b = space.getBounds()
        assert list(b.low) == [2.0, -1.0]
        assert list(b.high) == [7.0, 2.0]
    with pytest.raises(ValueError, match="kind"):
        make_space(grid, "se3")


def test_space_kind_rejects_other_spaces():
    assert space_kind(ob.SE2StateSpace()) == "se2"
    assert space_kind(ob.RealVectorStateSpace(2)) == "r2"
    with pytest.raises(ValueError, match="unsupported state space"):
        space_kind(ob.RealVectorStateSpace(3))


def test_check_resolution_sees_a_single_cell_wall():
    # A one-cell obstacle on a 200 x 200 map: OMPL's default resolution (1 % of the extent,
    # ~2.8 cells) steps over it on this motion; the explicit quarter-cell step does not.
    occ = np.zeros((200, 200), bool)
    occ[100, 100] = True
    grid = GridMap(occ)
    si = make_space_information(grid, kind="r2")
    step = si.getStateValidityCheckingResolution() * si.getStateSpace().getMaximumExtent()
    assert step == pytest.approx(0.25)
    a = make_state(si, 97.9, 100.5)
    b = make_state(si, 103.9, 100.5)
    assert si.isValid(a) and si.isValid(b)
    assert not si.checkMotion(a, b)
    si.setStateValidityCheckingResolution(0.01)
    si.getStateSpace().setup()  # the segment length is recomputed only in setup()
    assert si.checkMotion(a, b)  # the default-sized step misses the wall


def test_se2_checks_rotations_by_yaw_step_not_by_the_map_size():
    # One resolution fraction for all subspaces would check a 45-degree turn ~1400 times on
    # a 1000 x 1000 map (the fraction of pi); our SO2 subspace gets its own fraction.
    grid = GridMap(np.zeros((1000, 1000), bool))
    si = make_space_information(grid)
    space = si.getStateSpace()
    a = make_state(si, 10.5, 10.5, 0.0)
    assert space.validSegmentCount(a, make_state(si, 10.5, 10.5, math.pi / 4)) == 8
    assert space.validSegmentCount(a, make_state(si, 11.5, 11.5, 0.0)) == 6  # 1.41 / 0.25
    assert space.validSegmentCount(a, make_state(si, 11.5, 10.5, 0.3)) == 4  # 0.3 / (pi/32)
    with pytest.raises(ValueError, match="yaw_step"):
        make_space_information(grid, yaw_step=0.0)


def test_default_checker_is_the_grid_point_robot():
    occ = np.zeros((4, 5), bool)
    occ[1, 3] = True
    grid = GridMap(occ, resolution=2.0, origin=(-1.0, 0.0))
    si = make_space_information(grid)
    # cell (3, 1) spans world x in [5, 7), y in [2, 4)
    assert not si.isValid(make_state(si, 6.0, 3.0))
    assert si.isValid(make_state(si, 4.9, 3.0))
    assert si.isValid(make_state(si, -0.5, 0.5))


def test_path_round_trip_se2_yaw_along_motion():
    grid = GridMap(np.zeros((10, 10), bool))
    si = make_space_information(grid)
    pts = np.array([[1.0, 1.0], [1.0, 1.0], [4.0, 1.0], [4.0, 5.0], [1.0, 2.0]])
    path = array_to_path(si, pts)
    assert isinstance(path, og.PathGeometric)
    arr = path_to_array(path)
    assert arr.shape == (5, 3)
    np.testing.assert_allclose(arr[:, :2], pts)
    back = math.atan2(-3.0, -3.0)
    # repeated first point faces the first motion; the last state keeps the previous yaw
    expected_yaw = [0.0, 0.0, math.pi / 2, back, back]
    np.testing.assert_allclose(arr[:, 2], expected_yaw, atol=1e-12)
    assert path.check()
    # (N, 3) input keeps the given yaw, wrapped into [-pi, pi]
    arr3 = path_to_array(array_to_path(si, [[1, 1, 3 * math.pi / 2], [2, 2, 0.25]]))
    np.testing.assert_allclose(arr3[:, 2], [-math.pi / 2, 0.25], atol=1e-12)


def test_path_round_trip_r2_and_bad_input():
    grid = GridMap(np.zeros((10, 10), bool))
    si = make_space_information(grid, kind="r2")
    pts = np.array([[0.5, 0.5], [3.0, 7.25]])
    arr = path_to_array(array_to_path(si, pts))
    assert arr.shape == (2, 2)
    np.testing.assert_allclose(arr, pts)
    np.testing.assert_allclose(path_to_array(array_to_path(si, np.c_[pts, [1.0, 2.0]])), pts)
    assert path_to_array(og.PathGeometric(si)).shape == (0, 2)
    with pytest.raises(ValueError, match="shape"):
        array_to_path(si, np.zeros((3, 4)))
    with pytest.raises(ValueError, match="NaN"):
        array_to_path(si, [[0.0, np.nan]])


_EXIT_SCRIPT = """
import sys
{import_line}
from ompl import base as ob, geometric as og

space = ob.SE2StateSpace()
bounds = ob.RealVectorBounds(2); bounds.setLow(0); bounds.setHigh(10); space.setBounds(bounds)

class Checker(ob.StateValidityChecker):
    def isValid(self, state):
        return True
    def clearance(self, state):
        return 1.0

class Planner(ob.Planner):
    def __init__(self, si):
        super().__init__(si, "Planner")
    def solve(self, ptc):
        return ob.PlannerStatus(False, False)

ss = og.SimpleSetup(space)
ss.setStateValidityChecker(Checker(ss.getSpaceInformation()))
start, goal = space.allocState(), space.allocState()
start.setXY(1, 1); goal.setXY(9, 9)
ss.setStartAndGoalStates(start, goal)
planner = Planner(ss.getSpaceInformation())
ss.setPlanner(planner)
status = ss.solve(0.01)
pdef = ss.getProblemDefinition()
print("ran", status.asString())
"""


def _run_exit_script(import_line: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", _EXIT_SCRIPT.format(import_line=import_line)],
        capture_output=True,
        text=True,
        timeout=60,
        env={"PYTHONPATH": str(SRC), "PATH": ""},
    )


def test_exit_is_clean_with_python_subclasses_in_globals():
    done = _run_exit_script("import improved_astar.ompl_support")
    assert done.returncode == 0, done.stderr
    assert "ran" in done.stdout
    assert "leaked" not in done.stderr, done.stderr


def test_exit_script_leaks_without_the_hook():
    # The control: the same script without our import shows the wall, so the test above
    # can fail.
    done = _run_exit_script("")
    assert "nanobind: leaked" in done.stderr


def test_release_deletes_only_globals_holding_ompl_objects():
    code = textwrap.dedent(
        """
        import __main__
        import improved_astar.ompl_support as s
        from ompl import base as ob
        value = [1, 2, 3]
        space = ob.SE2StateSpace()
        holder = {"si": ob.SpaceInformation(space)}
        n = s.release_ompl_objects()
        print(n, hasattr(__main__, "value"), hasattr(__main__, "space"),
              hasattr(__main__, "holder"), hasattr(__main__, "ob"))
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
        env={"PYTHONPATH": str(SRC), "PATH": ""},
    )
    assert done.stdout.split() == ["2", "True", "False", "False", "True"], done.stderr
    assert done.stderr == ""
