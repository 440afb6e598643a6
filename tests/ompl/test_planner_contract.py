"""ImprovedAStar keeps OMPL's planner contract, tried as an OMPL user would: their own
SE2StateSpace and bounds, a plain Python validity function, no grid anywhere. Every returned
path passes OMPL's ``path.check()`` and a dense check of our own at a tenth of the state
validity checking resolution."""

from __future__ import annotations

import math
import sqlite3

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot
from ompl import util as ou

from improved_astar.errors import ParameterError
from improved_astar.ompl.planner import ImprovedAStar
from improved_astar.ompl.spaces import make_state, path_to_array

S = ob.PlannerStatus


class DiscWorld:
    """A disc robot among axis-aligned boxes ``(x0, y0, x1, y1)`` in a user-built SE2 space;
    the validity function is plain Python and counts its calls. ``boxes`` may be changed."""

    def __init__(self, boxes, bounds=(0.0, 0.0, 10.0, 10.0), radius=0.2):
        self.boxes = list(boxes)
        self.radius = radius
        self.bounds = bounds
        self.calls = 0
        self.space = ob.SE2StateSpace()
        b = ob.RealVectorBounds(2)
        b.setLow(0, bounds[0])
        b.setLow(1, bounds[1])
        b.setHigh(0, bounds[2])
        b.setHigh(1, bounds[3])
        self.space.setBounds(b)
        self.ss = og.SimpleSetup(self.space)
        self.ss.setStateValidityChecker(self.valid)
        self.si = self.ss.getSpaceInformation()

    def valid(self, state) -> bool:
        self.calls += 1
        return self.free(state.getX(), state.getY())

    def free(self, x: float, y: float) -> bool:
        x0, y0, x1, y1 = self.bounds
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return False
        for bx0, by0, bx1, by1 in self.boxes:
            dx = max(bx0 - x, 0.0, x - bx1)
            dy = max(by0 - y, 0.0, y - by1)
            if math.hypot(dx, dy) <= self.radius:
                return False
        return True

    def goal(self, start, goal, threshold=1e-6):
        si = self.si
        self.ss.setStartAndGoalStates(make_state(si, *start), make_state(si, *goal), threshold)

    def assert_path_is_valid(self, path) -> None:
        assert path.check()
        si, space = self.si, self.space
        step = 0.1 * si.getStateValidityCheckingResolution() * space.getMaximumExtent()
        between = si.allocState()
        for i in range(path.getStateCount() - 1):
            a, b = path.getState(i), path.getState(i + 1)
            n = max(1, int(math.ceil(space.distance(a, b) / step)))
            for t in range(n + 1):
                space.interpolate(a, b, t / n, between)
                assert self.free(between.getX(), between.getY()), (i, t)


def _in_place_rotations(arr) -> int:
    return int(np.sum(np.all(np.diff(arr[:, :2], axis=0) == 0, axis=1)))


@pytest.fixture(autouse=True)
def _quiet():
    old = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_ERROR)
    yield
    ou.setLogLevel(old)


def test_the_hard_way_and_both_solve_overloads():
    """OMPL's RigidBodyPlanning.py planTheHardWay: problem definition, setup(), solve(1.0)."""
    world = DiscWorld([(4.0, 2.0, 5.0, 8.0)])
    pdef = ob.ProblemDefinition(world.si)
    pdef.setStartAndGoalStates(make_state(world.si, 1.0, 5.0, 0.0),
                               make_state(world.si, 9.0, 5.0, 0.0))
    planner = ImprovedAStar(world.si)
    planner.setProblemDefinition(pdef)
    planner.setup()
    assert planner.solve(1.0) == S.EXACT_SOLUTION
    world.assert_path_is_valid(pdef.getSolutionPath())
    planner.clear()
    pdef.clearSolutionPaths()
    assert planner.solve(ob.timedPlannerTerminationCondition(1.0)) == S.EXACT_SOLUTION
    with pytest.raises(ParameterError, match="termination condition or seconds"):
        planner.solve("soon")


def test_clear_forgets_the_world_it_saw():
    world = DiscWorld([])
    world.goal((1.0, 5.0, 0.0), (9.0, 5.0, 0.0))
    planner = ImprovedAStar(world.si)
    world.ss.setPlanner(planner)
    assert world.ss.solve(5.0) == S.EXACT_SOLUTION
    straight = path_to_array(world.ss.getSolutionPath())
    half_cell = planner.stats.levels[-1] / 2  # y = 5 may lie on a cell border
    assert np.all(np.abs(straight[:, 1] - 5.0) <= half_cell + 1e-9)
    world.boxes.append((4.9, 1.0, 5.1, 9.5))  # a new wall across the way
    world.ss.clear()
    assert world.ss.solve(5.0) == S.EXACT_SOLUTION
    around = world.ss.getSolutionPath()
    world.assert_path_is_valid(around)  # around the wall's ends, whichever way
    ys = path_to_array(around)[:, 1]
    assert ys.max() > 9.5 or ys.min() < 1.0
    world.boxes.clear()  # and gone again: nothing to avoid
    world.ss.clear()
    assert world.ss.solve(5.0) == S.EXACT_SOLUTION
    assert np.all(np.abs(path_to_array(world.ss.getSolutionPath())[:, 1] - 5.0)
                  <= half_cell + 1e-9)


def _polls(n):
    """A termination condition that fires at its n-th poll (work, not wall-clock time)."""
    count = [0]

    def fired():
        count[0] += 1
        return count[0] >= n

    return ob.PlannerTerminationCondition(fired)


def test_consecutive_solves_carry_the_work_over():
    boxes = [(2.0, 0.0, 2.2, 8.0), (4.0, 2.0, 4.2, 10.0), (6.0, 0.0, 6.2, 8.0),
             (8.0, 2.0, 8.2, 10.0)]
    one = DiscWorld(boxes, radius=0.05)
    one.goal((1.0, 1.0, 0.0), (9.0, 9.0, 0.0))
    whole = ImprovedAStar(one.si, resolution=0.05)
    one.ss.setPlanner(whole)
    assert one.ss.solve(600.0) == S.EXACT_SOLUTION
    total = whole.stats.expansions
    assert total > 20_000  # more than a few polls' worth of chunks

    chunked = DiscWorld(boxes, radius=0.05)
    chunked.goal((1.0, 1.0, 0.0), (9.0, 9.0, 0.0))
    planner = ImprovedAStar(chunked.si, resolution=0.05)
    chunked.ss.setPlanner(planner)
    # (the search polls the condition between chunks and every POLL_EVERY checks in them)
    statuses = [chunked.ss.solve(_polls(50)) for _ in range(600)
                if not chunked.ss.haveExactSolutionPath()]
    assert statuses[0] in (S.TIMEOUT, S.APPROXIMATE_SOLUTION)
    assert statuses[-1] == S.EXACT_SOLUTION and len(statuses) > 3
    # the same search, in pieces: nothing was redone (the checks beyond the search's are
    # those of the approximate paths each unfinished call reports)
    assert planner.stats.expansions == total
    assert one.calls <= chunked.calls < 1.5 * one.calls
    chunked.assert_path_is_valid(chunked.ss.getSolutionPath())
    planner.clear()
    assert planner.stats.expansions == 0


def test_the_termination_condition_stops_a_search_of_slow_checks():
    """The compiled search calls the user's checker itself; the condition is polled there
    too, so a solve sees it fire within POLL_EVERY checks, not at the end of a chunk of
    thousands (counted in checker calls: the condition holds from 100 calls after its first
    poll; before the poll in the checks it was first seen after 2,281)."""
    from improved_astar.ompl.lattice import POLL_EVERY

    world = DiscWorld([(4.0, 1.0, 4.2, 9.0)])
    world.goal((1.0, 5.0, 0.0), (9.0, 5.0, 0.0))
    planner = ImprovedAStar(world.si, resolution=0.05)
    world.ss.setPlanner(planner)
    first_poll, seen = [], []

    def after_100_calls():
        if not first_poll:
            first_poll.append(world.calls)
        if world.calls >= first_poll[0] + 100 and not seen:
            seen.append(world.calls)
        return bool(seen)

    status = world.ss.solve(ob.PlannerTerminationCondition(after_100_calls))
    assert status in (S.TIMEOUT, S.APPROXIMATE_SOLUTION)
    assert seen and 0 <= seen[0] - (first_poll[0] + 100) <= POLL_EVERY
    assert world.ss.solve(600.0) == S.EXACT_SOLUTION  # resumed, and finished
    world.assert_path_is_valid(world.ss.getSolutionPath())


def test_unreachable_goal_gives_a_direct_approximate_path():
    # the goal sits inside a closed box: the approximate path ends next to it
    world = DiscWorld([(6.0, 6.0, 9.0, 6.2), (6.0, 8.8, 9.0, 9.0), (6.0, 6.0, 6.2, 9.0),
                       (8.8, 6.0, 9.0, 9.0)])
    world.goal((1.0, 1.0, 0.0), (7.5, 7.5, 0.0))
    world.ss.setPlanner(ImprovedAStar(world.si, resolution=0.25))
    assert world.ss.solve(30.0) == S.APPROXIMATE_SOLUTION
    approx = world.ss.getSolutionPath()
    world.assert_path_is_valid(approx)
    arr = path_to_array(approx)
    end = arr[-1]
    assert math.dist(end[:2], (7.5, 7.5)) < 2.0
    direct = DiscWorld(world.boxes)
    direct.goal((1.0, 1.0, 0.0), tuple(end))
    direct.ss.setPlanner(ImprovedAStar(direct.si, resolution=0.25))
    assert direct.ss.solve(30.0) == S.EXACT_SOLUTION
    ref = path_to_array(direct.ss.getSolutionPath())
    xy_len = float(np.hypot(*np.diff(arr[:, :2], axis=0).T).sum())
    ref_len = float(np.hypot(*np.diff(ref[:, :2], axis=0).T).sum())
    assert xy_len <= 1.05 * ref_len + 0.5
    assert _in_place_rotations(arr) <= _in_place_rotations(ref) + 2


def test_narrow_doors_are_found_by_refining_the_default_resolution():
    """A 60 x 40 m warehouse, 0.8 m doors in two walls, a 0.3 m disc robot, defaults."""
    walls = [(19.8, 0.0, 20.2, 19.6), (19.8, 20.4, 20.2, 40.0),
             (39.8, 0.0, 40.2, 9.6), (39.8, 10.4, 40.2, 40.0)]
    world = DiscWorld(walls, bounds=(0.0, 0.0, 60.0, 40.0), radius=0.3)
    world.goal((5.0, 30.0, 0.0), (55.0, 5.0, 0.0))
    rrt = DiscWorld(walls, bounds=(0.0, 0.0, 60.0, 40.0), radius=0.3)
    rrt.goal((5.0, 30.0, 0.0), (55.0, 5.0, 0.0))
    rrt.ss.setPlanner(og.RRTConnect(rrt.si))
    assert rrt.ss.solve(30.0) == S.EXACT_SOLUTION  # the problem is solvable
    planner = ImprovedAStar(world.si)
    world.ss.setPlanner(planner)
    assert world.ss.solve(60.0) == S.EXACT_SOLUTION
    assert len(planner.stats.levels) > 1  # the first lattice is too coarse for the doors
    world.assert_path_is_valid(world.ss.getSolutionPath())


def test_a_thin_wall_between_cell_centres_is_repaired_without_a_cap():
    # 5 cm thick, on cell borders: every lattice state is valid, the motions across are not
    world = DiscWorld([(5.0, 0.0, 5.05, 9.0)], radius=0.0)
    world.goal((2.125, 2.125, 0.0), (7.875, 2.125, 0.0))
    planner = ImprovedAStar(world.si, resolution=0.25)
    world.ss.setPlanner(planner)
    assert world.ss.solve(60.0) == S.EXACT_SOLUTION
    assert planner.stats.repairs > 64  # the old cap
    path = world.ss.getSolutionPath()
    world.assert_path_is_valid(path)
    assert path_to_array(path)[:, 1].max() > 9.0  # around the wall's end


def test_the_lattice_covers_the_whole_bounds():
    world = DiscWorld([], radius=0.01)
    world.goal((1.0, 5.0, 0.0), (9.95, 5.0, 0.0))  # 5 cm from the upper bound
    world.ss.setPlanner(ImprovedAStar(world.si, resolution=0.3))
    assert world.ss.solve(10.0) == S.EXACT_SOLUTION
    end = path_to_array(world.ss.getSolutionPath())[-1]
    assert math.dist(end[:2], (9.95, 5.0)) < 1e-9


def test_configurations_never_merge_and_each_run_starts_from_scratch(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    world = DiscWorld([(4.0, 2.0, 5.0, 8.0)])
    world.goal((1.0, 5.0, 0.0), (9.0, 5.0, 0.0))
    bench = ot.Benchmark(world.ss, "identity")
    made = []

    def allocator(resolution):
        def allocate(si):
            made.append(ImprovedAStar(si, resolution=resolution))
            return made[-1]
        return allocate

    bench.addPlannerAllocator(allocator(0.25))
    bench.addPlannerAllocator(allocator(0.5))
    checks = []
    bench.setPostRunEvent(lambda planner, run: checks.append(
        (planner.getName(), planner.stats.state_checks)))
    bench.benchmark(ot.Request(5.0, 1024.0, 3, 0.05, False, False, False))
    bench.saveResultsToFile(str(tmp_path / "identity.log"))
    ot.readBenchmarkLog(str(tmp_path / "identity.db"), [str(tmp_path / "identity.log")], False)
    con = sqlite3.connect(tmp_path / "identity.db")
    names = sorted(r[0] for r in con.execute("SELECT name FROM plannerConfigs"))
    solved = [r[0] for r in con.execute("SELECT status FROM runs")]
    con.close()
    assert names == ["geometric_ImprovedAStar(k=2,headings=8,resolution=0.25)",
                     "geometric_ImprovedAStar(k=2,headings=8,resolution=0.5)"]
    assert solved == [6] * 6  # exact solutions
    for name in {n for n, _ in checks}:
        per_run = [c for n, c in checks if n == name]
        assert len(per_run) == 3 and len(set(per_run)) == 1 and per_run[0] > 0


@pytest.mark.parametrize("space_class", ["DubinsStateSpace", "ReedsSheppStateSpace"])
def test_spaces_with_motions_of_their_own_are_refused(space_class):
    space = getattr(ob, space_class)()
    b = ob.RealVectorBounds(2)
    b.setLow(0.0)
    b.setHigh(10.0)
    space.setBounds(b)
    si = ob.SpaceInformation(space)
    with pytest.raises(ParameterError, match=space_class):
        ImprovedAStar(si)


def test_failures_and_approximate_results_are_logged(capfd):
    ou.setLogLevel(ou.LOG_WARN)
    world = DiscWorld([(6.0, 6.0, 9.0, 6.2), (6.0, 8.8, 9.0, 9.0), (6.0, 6.0, 6.2, 9.0),
                       (8.8, 6.0, 9.0, 9.0)])
    world.goal((1.0, 1.0, 0.0), (7.5, 7.5, 0.0))
    planner = ImprovedAStar(world.si, resolution=0.25)
    world.ss.setPlanner(planner)
    assert world.ss.solve(30.0) == S.APPROXIMATE_SOLUTION
    err = capfd.readouterr().err
    assert "ImprovedAStar(k=2,headings=8,resolution=0.25): approximate solution" in err
    assert "no path on the lattice" in err


def test_epsilon_bounds_the_lattice_cost():
    """Weighted A* on the lattice (a user-built world, lazy validity): the lattice cost within
    epsilon of the optimal one, fewer expansions, epsilon in the name."""
    boxes = [(2.0, 2.0, 3.0, 7.0), (5.0, 0.0, 5.5, 4.0), (5.0, 6.0, 5.5, 10.0)]
    runs = {}
    for epsilon in (1.0, 2.0):
        world = DiscWorld(boxes)
        world.goal((0.5, 5.0, 0.0), (9.5, 5.0, 0.0))
        planner = ImprovedAStar(world.si, epsilon=epsilon)
        world.ss.setPlanner(planner)
        assert world.ss.solve(30.0) == S.EXACT_SOLUTION
        world.assert_path_is_valid(world.ss.getSolutionPath())
        runs[epsilon] = (planner.stats.lattice_cost, planner.stats.expansions,
                         planner.getName())
    (opt, exp1, name1), (cost, exp2, name2) = runs[1.0], runs[2.0]
    assert opt <= cost <= 2.0 * opt + 1e-9
    assert exp2 < exp1
    assert "epsilon" not in name1 and name2.endswith(",epsilon=2)")
    with pytest.raises(ParameterError, match=r"epsilon must be in \[1, 1000\]"):
        ImprovedAStar(world.si, epsilon=0.5)


def test_anytime_returns_better_paths_until_the_lattice_optimum():
    boxes = [(2.0, 2.0, 3.0, 7.0), (5.0, 0.0, 5.5, 4.0), (5.0, 6.0, 5.5, 10.0)]
    optimal = DiscWorld(boxes)
    optimal.goal((0.5, 5.0, 0.0), (9.5, 5.0, 0.0))
    reference = ImprovedAStar(optimal.si)
    optimal.ss.setPlanner(reference)
    assert optimal.ss.solve(30.0) == S.EXACT_SOLUTION

    world = DiscWorld(boxes)
    world.goal((0.5, 5.0, 0.0), (9.5, 5.0, 0.0))
    planner = ImprovedAStar(world.si, anytime=True)
    assert planner.getName().endswith(",anytime)")
    world.ss.setPlanner(planner)
    # stopped early (a few polls): the first rounds' paths, with their bound
    bounds, costs = [], []
    for _ in range(500):
        status = world.ss.solve(_polls(3))  # one chunk of the search per call
        if world.ss.haveExactSolutionPath():
            assert status == S.EXACT_SOLUTION
            if not bounds or planner.stats.bound < bounds[-1]:
                bounds.append(planner.stats.bound)
                costs.append(planner.stats.lattice_cost)
                world.assert_path_is_valid(world.ss.getSolutionPath())
            if bounds[-1] == 1.0:
                break
    assert bounds[0] > 1.0 and bounds == sorted(bounds, reverse=True)
    assert costs == sorted(costs, reverse=True)
    assert all(c <= b * reference.stats.lattice_cost + 1e-9 for b, c in zip(bounds, costs))
    assert costs[-1] == pytest.approx(reference.stats.lattice_cost)
    assert world.ss.solve(1.0) == S.EXACT_SOLUTION  # finished: the same answer again
    assert planner.stats.lattice_cost == costs[-1]
