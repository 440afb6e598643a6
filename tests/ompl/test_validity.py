"""The OMPL validity checkers."""

import math

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og

from improved_astar.maps.grid import GridMap
from improved_astar.ompl.collision import CollisionWorld, Footprint
from improved_astar.ompl.space_information import make_space_information
from improved_astar.ompl.spaces import make_state
from improved_astar.ompl.validity import FCLValidityChecker


def test_checker_in_se2_and_r2():
    occ = np.zeros((10, 10), bool)
    occ[4:6, 4:6] = True  # world box [4, 6] x [4, 6]
    grid = GridMap(occ)
    world = CollisionWorld.from_grid(grid)
    si = make_space_information(
        grid, lambda si: FCLValidityChecker(si, world, Footprint.rectangle(2.0, 0.4)))
    assert si.isValid(make_state(si, 2.5, 5.0, 0.0))  # nose at x = 3.5
    assert not si.isValid(make_state(si, 3.2, 5.0, 0.0))  # nose at x = 4.2
    assert si.isValid(make_state(si, 3.2, 5.0, math.pi / 2))  # turned: half-width 0.2
    assert not si.isValid(make_state(si, 0.5, 5.0, 0.0))  # sticks out of the map
    checker = si.getStateValidityChecker()
    assert checker.clearance(make_state(si, 2.5, 5.0, 0.0)) == pytest.approx(0.5)
    assert checker.clearance(make_state(si, 4.5, 5.0, 0.0)) == 0.0
    # clearances 1.5 (to x = 0) and 1.0 (to x = 10); OMPL's path clearance is their mean
    path = og.PathGeometric(si, [make_state(si, 2.5, 2.0), make_state(si, 8.0, 2.0)])
    assert path.clearance() == pytest.approx(1.25)

    si2 = make_space_information(
        grid, lambda si: FCLValidityChecker(si, world, Footprint.circle(0.5)), kind="r2")
    assert si2.isValid(make_state(si2, 3.4, 5.0))
    assert not si2.isValid(make_state(si2, 3.6, 5.0))
    assert not si2.isValid(make_state(si2, 0.3, 5.0))
    with pytest.raises(ValueError, match="SE2"):
        make_space_information(
            grid, lambda si: FCLValidityChecker(si, world, Footprint.rectangle(1, 1)),
            kind="r2")


def test_checker_rejects_states_outside_the_bounds():
    grid = GridMap(np.zeros((5, 5), bool))
    world = CollisionWorld.from_polygons([])  # no walls: only the bounds stop the robot
    si = make_space_information(grid, lambda si: FCLValidityChecker(si, world, Footprint.point()))
    assert si.isValid(make_state(si, 4.9, 0.1))
    state = make_state(si, 4.0, 4.0)
    state.setX(5.2)
    assert not si.isValid(state)
    assert si.getStateValidityChecker().clearance(state) == 0.0


def test_checker_works_in_simple_setup_with_rrtconnect():
    occ = np.zeros((20, 20), bool)
    occ[:15, 9:11] = True
    grid = GridMap(occ)
    world = CollisionWorld.from_grid(grid)
    si = make_space_information(grid, lambda si: FCLValidityChecker(si, world,
                                                                    Footprint.circle(0.4)))
    ss = og.SimpleSetup(si)
    ss.setStartAndGoalStates(make_state(si, 3, 3), make_state(si, 17, 3))
    ss.setPlanner(og.RRTConnect(si))
    assert ss.solve(5.0) == ob.PlannerStatus.EXACT_SOLUTION
    path = ss.getSolutionPath()
    path.interpolate()
    assert path.check()
    ys = [path.getState(i).getY() for i in range(path.getStateCount())]
    assert max(ys) > 15.4  # it went around the wall's open end
