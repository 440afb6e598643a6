"""OMPL spaces for grids and path conversions."""

import math

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og

from improved_astar.maps.grid import GridMap
from improved_astar.ompl.space_information import make_space_information
from improved_astar.ompl.spaces import (
    array_to_path,
    make_space,
    path_to_array,
    space_kind,
)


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


def test_rotated_maps_are_refused_with_the_reason():
    from improved_astar.ompl.collision import CollisionWorld
    from improved_astar.ompl.rk4_stage import RK4Smoother

    grid = GridMap(np.zeros((4, 6), bool), resolution=0.1, origin=(2.0, 3.0), yaw=1.0)
    for build in (lambda: make_space(grid, "r2"), lambda: make_space_information(grid),
                  lambda: CollisionWorld.from_grid(grid),
                  lambda: RK4Smoother(make_space_information(grid.unrotated()), grid=grid)):
        with pytest.raises(ValueError, match="origin yaw is 1 rad: pass grid.unrotated()"):
            build()
    b = make_space(grid.unrotated(), "r2").getBounds()  # the same cells, the map's own axes
    assert list(b.low) == [2.0, 3.0] and list(b.high) == pytest.approx([2.6, 3.4])
