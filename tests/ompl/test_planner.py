"""ImprovedAStar as an OMPL planner."""

import math
import sqlite3

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot

from improved_astar.maps.grid import GridMap
from improved_astar.ompl.collision import CollisionWorld, Footprint
from improved_astar.ompl.planner import ImprovedAStar, LatticeAStar
from improved_astar.ompl.space_information import make_space_information
from improved_astar.ompl.spaces import make_state, path_to_array
from improved_astar.ompl.validity import FCLValidityChecker
from improved_astar.search.plan import plan

S = ob.PlannerStatus


def _random_grid(seed, shape=(30, 40), ratio=0.25, corners=True):
    occ = np.random.default_rng(seed).random(shape) < ratio
    if corners:  # free 3 x 3 blocks around cells (1, 1) and (W - 2, H - 2)
        occ[:3, :3] = False
        occ[-3:, -3:] = False
    return GridMap(occ)


def _setup(si, planner, start, goal, threshold=None):
    ss = og.SimpleSetup(si)
    ss.setPlanner(planner)
    if threshold is None:
        ss.setStartAndGoalStates(start, goal)
    else:
        ss.setStartAndGoalStates(start, goal, threshold)
    return ss


def _fine_check(world, footprint, arr, step=0.01):
    """Every segment of an (N, 3) SE2 path, sampled every ``step`` metres / radians, is free."""
    for a, b in zip(arr[:-1], arr[1:], strict=True):
        dyaw = math.remainder(b[2] - a[2], 2 * math.pi)
        assert np.hypot(*(b[:2] - a[:2])) < 1e-9 or abs(dyaw) < 1e-9  # pure motions only
        n = int(max(np.hypot(*(b[:2] - a[:2])), abs(dyaw) * footprint.circumscribed_radius)
                / step) + 1
        for t in np.linspace(0.0, 1.0, n + 1):
            x, y = a[:2] + t * (b[:2] - a[:2])
            assert not world.collides(footprint, x, y, a[2] + t * dyaw), (a, b, t)


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("kind", ["r2", "se2"])
def test_same_cost_as_the_grid_core_exact_mode(seed, kind):
    grid = _random_grid(seed)
    si = make_space_information(grid, kind=kind)
    planner = ImprovedAStar(si, k=2.0, turn_from_start_yaw=False)
    ss = _setup(si, planner, make_state(si, 1.5, 1.5), make_state(si, 38.5, 28.5))
    ref = plan(grid, (1, 1), (38, 28), method="improved", k=2.0, mode="exact")
    assert ref.found  # the seeds give solvable maps
    assert ss.solve(10.0) == S.EXACT_SOLUTION
    assert planner.stats.lattice_cost == pytest.approx(ref.cost, rel=1e-12)
    assert planner.stats.lattice_length == pytest.approx(ref.length, rel=1e-12)
    path = ss.getSolutionPath()
    assert path.check()
    arr = path_to_array(path)
    np.testing.assert_allclose(arr[0, :2], [1.5, 1.5])
    np.testing.assert_allclose(arr[-1, :2], [38.5, 28.5])
    # the geometric length of the returned polyline is the lattice length
    assert np.sum(np.hypot(*np.diff(arr[:, :2], axis=0).T)) == pytest.approx(ref.length)


def test_k_zero_sibling_is_plain_astar_length():
    grid = _random_grid(3)
    si = make_space_information(grid, kind="r2")
    planner = LatticeAStar(si)
    ss = _setup(si, planner, make_state(si, 1.5, 1.5), make_state(si, 38.5, 28.5))
    ref = plan(grid, (1, 1), (38, 28), method="astar")
    assert ss.solve(10.0) == S.EXACT_SOLUTION
    assert planner.getName() == "LatticeAStar(headings=8,resolution=auto)"
    assert planner.stats.lattice_length == pytest.approx(ref.length)


def test_circle_robot_with_fcl_paths_pass_fine_checks():
    grid = _random_grid(4, shape=(40, 40), ratio=0.15)
    world = CollisionWorld.from_grid(grid)
    fp = Footprint.circle(0.45)
    si = make_space_information(grid, lambda si: FCLValidityChecker(si, world, fp))
    planner = ImprovedAStar(si)
    ss = _setup(si, planner, make_state(si, 1.5, 1.5, 0.3), make_state(si, 38.4, 38.6, -2.0))
    assert ss.solve(10.0) == S.EXACT_SOLUTION
    path = ss.getSolutionPath()
    assert path.check()
    arr = path_to_array(path)
    np.testing.assert_allclose(arr[0], [1.5, 1.5, 0.3])
    np.testing.assert_allclose(arr[-1], [38.4, 38.6, -2.0])
    _fine_check(world, fp, arr)
    # yaw along the motion on every translation
    for a, b in zip(arr[:-1], arr[1:], strict=True):
        d = b[:2] - a[:2]
        if np.hypot(*d) > 0.6:  # lattice moves (the end slides are shorter)
            assert math.remainder(math.atan2(d[1], d[0]) - a[2], 2 * math.pi) == \
                pytest.approx(0.0, abs=1e-9)


def _gap_world():
    occ = np.zeros((20, 20), bool)
    occ[:, 10] = True
    occ[10, 10] = False  # a one-cell (1 m) gap in a vertical wall
    grid = GridMap(occ)
    return grid, CollisionWorld.from_grid(grid)


def test_rectangle_goes_through_the_gap_aligned():
    grid, world = _gap_world()
    fp = Footprint.rectangle(2.4, 0.6)  # fits the 1 m gap only when its length is along x
    si = make_space_information(grid, lambda si: FCLValidityChecker(si, world, fp))
    planner = ImprovedAStar(si)
    ss = _setup(si, planner, make_state(si, 3.5, 4.5, math.pi / 2),
                make_state(si, 16.5, 15.5, 0.0))
    assert ss.solve(10.0) == S.EXACT_SOLUTION
    assert planner._levels[-1].validity.layers.shape[0] == 8  # per-heading validity
    path = ss.getSolutionPath()
    assert path.check()
    arr = path_to_array(path)
    _fine_check(world, fp, arr)
    crossing = [(a, b) for a, b in zip(arr[:-1], arr[1:], strict=True)
                if min(a[0], b[0]) <= 12.0 and max(a[0], b[0]) >= 9.0]
    assert crossing
    for a, b in crossing:  # no turning near the wall; aligned with x through the gap
        assert abs(math.sin(a[2])) < 1e-9 and abs(math.sin(b[2])) < 1e-9


def test_rectangle_too_wide_for_the_gap_gets_no_path():
    grid, world = _gap_world()
    fp = Footprint.rectangle(1.2, 1.1)
    si = make_space_information(grid, lambda si: FCLValidityChecker(si, world, fp))
    planner = ImprovedAStar(si)
    ss = _setup(si, planner, make_state(si, 3.5, 4.5), make_state(si, 16.5, 15.5))
    status = ss.solve(3.0)  # (it refines until the termination condition: no path exists)
    assert status in (S.APPROXIMATE_SOLUTION, S.INFEASIBLE)
    assert not ss.haveExactSolutionPath()
    if status == S.APPROXIMATE_SOLUTION:  # the approximate path is valid too
        path = ss.getSolutionPath()
        assert path.check()
        assert path_to_array(path)[:, 0].max() < 10.0


def test_termination_condition_bounds_the_work():
    occ = np.random.default_rng(7).random((1000, 1000)) < 0.2
    occ[2, 2] = occ[997, 997] = False
    grid = GridMap(occ)
    si = make_space_information(grid, kind="r2")
    planner = ImprovedAStar(si)
    ss = _setup(si, planner, make_state(si, 2.5, 2.5), make_state(si, 997.5, 997.5))
    polls = []

    def fires_at_the_fourth_poll():
        polls.append(1)
        return len(polls) >= 4

    # polls: at the start, before the precomputation, then before each chunk of the search
    # (the first two chunks: at most 2000 + 4000 expansions, the backward search's included)
    status = ss.solve(ob.PlannerTerminationCondition(fires_at_the_fourth_poll))
    assert status in (S.TIMEOUT, S.APPROXIMATE_SOLUTION)
    assert not ss.haveExactSolutionPath()
    search = planner._levels[-1].search
    assert 0 < search.expansions + search.backward_expansions <= 6000  # the full search: >1M
    if status == S.APPROXIMATE_SOLUTION:
        assert ss.getSolutionPath().check()


def test_bad_inputs_get_proper_statuses():
    occ = np.zeros((10, 10), bool)
    occ[5, 5] = True
    grid = GridMap(occ)
    si = make_space_information(grid)
    ok = make_state(si, 1.5, 1.5)
    blocked = make_state(si, 5.5, 5.5)
    out = make_state(si, 1.5, 1.5)
    out.setX(12.0)
    for start, goal, expected in [(blocked, ok, S.INVALID_START), (ok, blocked, S.INVALID_GOAL),
                                  (out, ok, S.INVALID_START), (ok, out, S.INVALID_GOAL)]:
        planner = ImprovedAStar(si)
        ss = _setup(si, planner, start, goal)
        assert ss.solve(1.0) == expected
    with pytest.raises(ValueError, match="unsupported state space"):
        ImprovedAStar(ob.SpaceInformation(ob.RealVectorStateSpace(3)))
    with pytest.raises(ValueError, match="k must be"):
        ImprovedAStar(si, k=-1.0)
    with pytest.raises(ValueError, match="headings"):
        ImprovedAStar(si, headings=12)


def test_several_starts_goal_states_and_threshold():
    occ = np.zeros((12, 12), bool)
    occ[0:4, 3] = True
    occ[3, 0:4] = True  # cell (1, 1) is enclosed
    grid = GridMap(occ)
    si = make_space_information(grid)
    planner = ImprovedAStar(si)
    ss = og.SimpleSetup(si)
    ss.setPlanner(planner)
    ss.addStartState(make_state(si, 1.5, 1.5))
    ss.addStartState(make_state(si, 8.5, 1.5))
    goals = ob.GoalStates(si)
    goals.addState(make_state(si, 1.5, 2.5))  # in the pocket: reachable from start 1 only
    goals.addState(make_state(si, 10.5, 10.5, 1.0))
    ss.setGoal(goals)
    assert ss.solve(5.0) == S.EXACT_SOLUTION
    arr = path_to_array(ss.getSolutionPath())
    np.testing.assert_allclose(arr[0, :2], [1.5, 1.5])  # the pocket pair is the cheapest
    np.testing.assert_allclose(arr[-1], [1.5, 2.5, 0.0])  # up one cell, then turn to yaw 0

    # a goal region with a threshold ends within it, at a cell centre
    ss2 = _setup(si, ImprovedAStar(si), make_state(si, 8.5, 1.5),
                 make_state(si, 10.2, 10.2, 0.5), threshold=1.5)
    assert ss2.solve(5.0) == S.EXACT_SOLUTION
    last = path_to_array(ss2.getSolutionPath())[-1]
    assert np.hypot(last[0] - 10.2, last[1] - 10.2) <= 1.5
    assert ss2.getSolutionPath().check()


def test_repeated_solve_clear_and_planner_data():
    grid = _random_grid(5, shape=(20, 20), ratio=0.2)
    si = make_space_information(grid)
    planner = ImprovedAStar(si)
    ss = _setup(si, planner, make_state(si, 1.5, 1.5), make_state(si, 18.5, 18.5))
    assert ss.solve(5.0) == S.EXACT_SOLUTION
    cost = planner.stats.lattice_cost
    data = planner.lattice_planner_data()
    states, parents = planner._levels[-1].search.explored()
    assert data.numVertices() == len(states) > 0
    assert data.numEdges() == int((parents >= 0).sum())
    assert data.numStartVertices() == 1 and data.numGoalVertices() >= 1
    assert ss.solve(5.0) == S.EXACT_SOLUTION
    assert planner.stats.lattice_cost == cost
    ss.clear()
    assert ss.solve(5.0) == S.EXACT_SOLUTION
    assert planner.stats.lattice_cost == cost
    planner.clear()
    assert planner.lattice_planner_data().numVertices() == 0


def test_any_checker_works_and_rejected_motions_are_repaired():
    # A thin wall on cell borders: every cell centre is valid, but motions across x = 5 from
    # y = 0 to 8 are not. The lattice cannot see it; checkMotion does and the planner repairs.
    def valid(state):
        x, y = state.getX(), state.getY()
        return not (abs(x - 5.0) < 0.05 and y < 8.0)

    grid = GridMap(np.zeros((10, 10), bool))
    space_si = make_space_information(grid)
    si = ob.SpaceInformation(space_si.getStateSpace())
    si.setStateValidityChecker(valid)
    si.setStateValidityCheckingResolution(0.01 / si.getStateSpace().getMaximumExtent())
    si.setup()
    planner = ImprovedAStar(si, resolution=1.0)
    ss = _setup(si, planner, make_state(si, 2.5, 2.5), make_state(si, 7.5, 2.5))
    assert ss.solve(20.0) == S.EXACT_SOLUTION
    assert planner.stats.repairs > 0
    path = ss.getSolutionPath()
    assert path.check()
    assert path_to_array(path)[:, 1].max() > 8.0  # around the wall's end


def test_benchmark_beside_ompl_planners_and_log_loads(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    grid = _random_grid(6, shape=(25, 25), ratio=0.15)
    world = CollisionWorld.from_grid(grid)
    fp = Footprint.circle(0.4)
    si = make_space_information(grid, lambda si: FCLValidityChecker(si, world, fp))
    ss = og.SimpleSetup(si)
    ss.setStartAndGoalStates(make_state(si, 1.5, 1.5), make_state(si, 23.5, 23.5), 0.5)
    bench = ot.Benchmark(ss, "drop_in")
    bench.addPlannerAllocator(lambda si: ImprovedAStar(si))
    bench.addPlannerAllocator(lambda si: og.RRTConnect(si))
    bench.addPlannerAllocator(lambda si: og.RRTstar(si))
    bench.addPlannerAllocator(lambda si: og.PRM(si))
    bench.benchmark(ot.Request(0.3, 1024.0, 2, 0.05, False, False, False))
    log = tmp_path / "bench.log"
    assert bench.saveResultsToFile(str(log))
    ot.readBenchmarkLog(str(tmp_path / "bench.db"), [str(log)], moveitformat=False)
    con = sqlite3.connect(tmp_path / "bench.db")
    rows = con.execute("SELECT plannerConfigs.name, runs.solved, runs.solution_clearance "
                       "FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id"
                       ).fetchall()
    con.close()
    names = {r[0] for r in rows}
    assert names == {"geometric_ImprovedAStar(k=2,headings=8,resolution=auto)",
                     "geometric_RRTConnect", "geometric_RRTstar", "geometric_PRM"}
    ours = [r for r in rows if r[0].startswith("geometric_ImprovedAStar")]
    assert len(ours) == 2
    assert all(solved == 1 and clearance > 0 for _, solved, clearance in ours)


def test_generic_goal_region_from_python():
    class Disc(ob.GoalRegion):
        def __init__(self, si):
            super().__init__(si)
            self.setThreshold(1.0)

        def distanceGoal(self, state):
            return math.hypot(state.getX() - 15.0, state.getY() - 12.0)

    grid = GridMap(np.zeros((20, 20), bool))
    si = make_space_information(grid)
    ss = og.SimpleSetup(si)
    ss.setStartState(make_state(si, 2.5, 2.5))
    ss.setGoal(Disc(si))
    ss.setPlanner(ImprovedAStar(si))
    assert ss.solve(5.0) == S.EXACT_SOLUTION
    last = path_to_array(ss.getSolutionPath())[-1]
    assert math.hypot(last[0] - 15.0, last[1] - 12.0) <= 1.0
    # the nearest disc cell centre from the start's side of the disc
    np.testing.assert_allclose(last[:2], [14.5, 11.5])


def test_example_runs_and_exits_cleanly(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    figure = tmp_path / "drop_in.png"
    done = subprocess.run(
        # a generous limit: ImprovedAStar returns as soon as it has the path
        [sys.executable, str(root / "examples" / "ompl_drop_in.py"), "--planners", "improved",
         "--time", "60", "--simplify-time", "0.1", "--plot", str(figure)],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
        env={"PYTHONPATH": str(root / "src"), "PATH": "", "MPLBACKEND": "Agg"},
    )
    assert done.returncode == 0, done.stderr
    assert "ImprovedAStar(k=2,headings=8,resolution=auto)" in done.stdout
    assert "Exact solution" in done.stdout
    assert figure.stat().st_size > 10_000
    assert done.stderr == "", done.stderr
