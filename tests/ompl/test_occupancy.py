"""The lattice occupancy from an FCL world against brute-force FCL."""

import numpy as np
import pytest
import shapely

from improved_astar.maps.grid import GridMap
from improved_astar.ompl.collision import CollisionWorld, Footprint
from improved_astar.ompl.occupancy import free_layers
from improved_astar.search.moves import heading_yaws
from tests.worlds import random_world_grid


@pytest.mark.parametrize("footprint", [
    Footprint.point(), Footprint.circle(0.55), Footprint.circle(0.5),
    Footprint.rectangle(1.5, 0.5),
    Footprint.polygon([(-0.3, -0.3), (1.2, 0.0), (-0.3, 0.3)]),
])
def test_free_layers_match_brute_force_fcl(footprint):
    grid = random_world_grid(4, shape=(18, 22), resolution=0.5, origin=(-1.0, 0.5))
    world = CollisionWorld.from_grid(grid)
    layers = free_layers(world, footprint)
    expect_l = 1 if footprint.rotation_invariant else 8
    assert layers.shape == (expect_l, 18, 22) and layers.dtype == bool
    robot = world.robot(footprint)
    yaws = heading_yaws(8) if expect_l == 8 else [0.0]
    for j, yaw in enumerate(yaws):
        for y in range(grid.height):
            for x in range(grid.width):
                cx, cy = grid.to_world([[x + 0.5, y + 0.5]])[0]
                assert layers[j, y, x] == (not robot.collides(cx, cy, yaw)), (j, x, y)
    if footprint.kind == "point":
        np.testing.assert_array_equal(layers[0], grid.free)


def test_free_layers_of_polygon_world_use_a_conservative_raster():
    world = CollisionWorld.from_polygons([shapely.box(2.2, 2.2, 3.6, 3.1)],
                                         bounds=[[0, 0], [6, 6]])
    grid = GridMap(np.zeros((6, 6), bool))
    layers = free_layers(world, Footprint.circle(0.3), grid=grid)
    robot = world.robot(Footprint.circle(0.3))
    for y in range(6):
        for x in range(6):
            assert layers[0, y, x] == (not robot.collides(x + 0.5, y + 0.5))
    with pytest.raises(ValueError, match="grid="):
        free_layers(world, Footprint.point())
