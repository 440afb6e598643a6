"""GridMap: validation, conventions, rasterised polygons."""

from __future__ import annotations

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
