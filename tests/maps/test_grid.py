"""GridMap: validation, conventions, rasterised polygons."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Polygon, box

from improved_astar.maps.grid import GridMap


def test_from_polygons_blocks_overlapped_cells_only():
    square = box(2.0, 1.0, 4.0, 3.0)  # exactly cells x in {2, 3}, y in {1, 2}
    g = GridMap.from_polygons([square], 6, 5)
    assert set(zip(*np.nonzero(g.occupancy.T))) == {(2, 1), (3, 1), (2, 2), (3, 2)}
    tri = Polygon([(0.5, 0.5), (1.5, 0.5), (0.5, 1.5)])  # overlaps cells (0,0), (1,0), (0,1)
    g = GridMap.from_polygons([tri], 3, 3)
    assert set(zip(*np.nonzero(g.occupancy.T))) == {(0, 0), (1, 0), (0, 1)}
    # world coordinates with resolution and origin
    g = GridMap.from_polygons([box(0.0, 0.0, 0.5, 0.5)], 4, 4, resolution=0.25, origin=(-0.5, 0))
    assert g.occupancy[:2, 2:4].all() and g.occupancy.sum() == 4


def test_gridmap_validation_and_conventions():
    with pytest.raises(ValueError, match="non-empty 2-D"):
        GridMap(np.zeros((0, 0), bool))
    with pytest.raises(ValueError, match="resolution"):
        GridMap(np.zeros((2, 2), bool), resolution=0)
    with pytest.raises(ValueError, match="NaN"):
        GridMap(np.array([[0.0, np.nan]]))
    g = GridMap(np.array([[0, 1, 0]]), resolution=2.0, origin=(1.0, -1.0))
    assert g.width == 3 and g.height == 1 and g.is_free(0, 0) and not g.is_free(1, 0)
    assert not g.is_free(5, 0) and not g.in_bounds(-1, 0)
    assert np.allclose(g.to_world(g.cell_centers([[2, 0]])), [[6.0, 0.0]])
    assert np.allclose(g.to_map([[6.0, 0.0]]), [[2.5, 0.5]])
    with pytest.raises(ValueError):
        g.occupancy[0, 0] = True  # read-only: maps are shared between planners


def test_gridmap_refuses_non_numeric_occupancy():
    # a string array is unequal to 0 everywhere: it used to become an all-obstacle map
    for bad in (np.array([["a", "b"]]), np.array([[1 + 2j]]), np.array([[None]], dtype=object)):
        with pytest.raises(ValueError, match="boolean, integer or float array, got dtype"):
            GridMap(bad)


def test_rotated_map_frame():
    g = GridMap(np.zeros((2, 4), bool), resolution=0.5, origin=(1.0, -2.0), yaw=math.pi / 2)
    # the map's x axis points along the world's y axis
    np.testing.assert_allclose(g.to_world([[0, 0], [2, 0], [0, 2]]),
                               [[1.0, -2.0], [1.0, -1.0], [0.0, -2.0]], atol=1e-12)
    pts = np.array([[0.3, 1.7], [3.9, 0.2]])
    np.testing.assert_allclose(g.to_map(g.to_world(pts)), pts, atol=1e-12)
    flat = g.unrotated()
    assert flat.yaw == 0.0 and flat.occupancy is g.occupancy and flat.origin == g.origin
    np.testing.assert_allclose(flat.to_world(pts), [[1.15, -1.15], [2.95, -1.9]])
    with pytest.raises(ValueError, match="origin yaw is 1.5708 rad: pass grid.unrotated()"):
        g.check_unrotated("the OMPL layer")


def test_world_coordinates_and_costs_are_checked():
    with pytest.raises(ValueError, match="the limit is 1e\\+12 m"):
        GridMap(np.zeros((3, 3), bool), resolution=1e308)
    with pytest.raises(ValueError, match="the limit is 1e\\+12 m"):
        GridMap(np.zeros((3, 3), bool), origin=(1e13, 0.0))
    with pytest.raises(ValueError, match="resolution must be a number"):
        GridMap(np.zeros((3, 3), bool), resolution=True)
    cost = np.array([[0, 50, 100], [-1, 0, 0]])
    g = GridMap(np.zeros((2, 3), bool), cost=cost)
    assert g.cost.dtype == np.int8 and g.cost.tolist() == cost.tolist()
    with pytest.raises(ValueError, match="cost values must be -1"):
        GridMap(np.zeros((2, 3), bool), cost=cost * 2)
    with pytest.raises(ValueError, match="cost must be an integer array of shape"):
        GridMap(np.zeros((2, 3), bool), cost=cost.T)
