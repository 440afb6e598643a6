"""The set-up space information: validity checking resolutions and the default checker."""

import math

import numpy as np
import pytest

from improved_astar.maps.grid import GridMap
from improved_astar.ompl.space_information import make_space_information
from improved_astar.ompl.spaces import (
    make_state,
)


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
