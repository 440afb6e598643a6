"""Footprints and FCL worlds against shapely."""

import math

import numpy as np
import pytest
import shapely

from improved_astar.maps.grid import GridMap
from improved_astar.ompl.collision import CollisionWorld, Footprint
from tests.worlds import random_world_grid


def _world_shape(grid: GridMap):
    """Obstacle cells and the outside of the map as one shapely geometry (the reference)."""
    ox, oy = grid.origin
    r = grid.resolution
    ys, xs = np.nonzero(grid.occupancy)
    cells = [shapely.box(ox + x * r, oy + y * r, ox + (x + 1) * r, oy + (y + 1) * r)
             for x, y in zip(xs, ys, strict=True)]
    inside = shapely.box(ox, oy, ox + grid.width * r, oy + grid.height * r)
    outside = inside.buffer(100.0, join_style="mitre").difference(inside)
    return shapely.union_all(cells + [outside])


def test_footprint_radii():
    assert Footprint.point().circumscribed_radius == 0.0
    c = Footprint.circle(0.7)
    assert (c.inscribed_radius, c.circumscribed_radius) == (0.7, 0.7)
    r = Footprint.rectangle(2.0, 1.0)
    assert r.inscribed_radius == pytest.approx(0.5)
    assert r.circumscribed_radius == pytest.approx(math.hypot(1.0, 0.5))
    # an L-shaped (non-convex) polygon around the origin, given clockwise
    p = Footprint.polygon([(-1, -1), (-1, 2), (0.5, 2), (0.5, 0.5), (2, 0.5), (2, -1)])
    assert p.inscribed_radius == pytest.approx(math.sqrt(0.5))  # the inner corner (0.5, 0.5)
    assert p.circumscribed_radius == pytest.approx(math.hypot(2, 1))  # vertices (-1, 2), (2, -1)
    assert Footprint.polygon([(1, 1), (2, 1), (2, 2)]).inscribed_radius == 0.0
    assert not r.rotation_invariant and c.rotation_invariant


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_footprint_rejects_bad_sizes(bad):
    with pytest.raises(ValueError):
        Footprint.circle(bad)
    with pytest.raises(ValueError):
        Footprint.rectangle(1.0, bad)


def test_footprint_rejects_bad_polygons():
    with pytest.raises(ValueError, match="M >= 3"):
        Footprint.polygon([(0, 0), (1, 0)])
    with pytest.raises(ValueError, match="simple"):
        Footprint.polygon([(0, 0), (1, 1), (1, 0), (0, 1)])  # a bow tie


def test_from_grid_boxes_cover_exactly_the_obstacle_cells():
    grid = random_world_grid(1)
    world = CollisionWorld.from_grid(grid)
    ox, oy = grid.origin
    cells = np.rint((world.boxes - [ox, oy, ox, oy]) / grid.resolution).astype(int)
    cover = np.zeros(grid.shape, int)
    for x0, y0, x1, y1 in cells:
        cover[y0:y1, x0:x1] += 1
    np.testing.assert_array_equal(cover, grid.occupancy.astype(int))  # exact, no overlap
    assert len(world.boxes) < grid.occupancy.sum()
    # a solid block merges into one box
    occ = np.zeros((10, 10), bool)
    occ[2:7, 3:9] = True
    assert len(CollisionWorld.from_grid(GridMap(occ)).boxes) == 1


@pytest.mark.parametrize("footprint", [
    Footprint.point(), Footprint.circle(0.4), Footprint.rectangle(1.3, 0.5),
    Footprint.polygon([(-0.5, -0.4), (0.8, 0.0), (-0.5, 0.4), (-0.2, 0.0)]),  # non-convex
])
def test_collision_and_distance_match_shapely(footprint):
    grid = random_world_grid(2, shape=(20, 24))
    world = CollisionWorld.from_grid(grid)
    reference = _world_shape(grid)
    robot = world.robot(footprint)
    rng = np.random.default_rng(3)
    (x0, y0), (x1, y1) = np.array(grid.origin), np.array(grid.origin) + 0.5 * np.array([24, 20])
    checked = 0
    for _ in range(400):
        x, y, yaw = rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-math.pi, math.pi)
        shape = footprint.shape_at(x, y, yaw)
        d_ref = shape.distance(reference)
        if d_ref < 1e-6 and shape.intersection(reference).area < 1e-9:
            continue  # touching: either answer is right
        assert robot.collides(x, y, yaw) == (d_ref == 0.0), (x, y, yaw)
        # circles are polygons of 256 sides in shapely: allow that much
        assert robot.distance(x, y, yaw) == pytest.approx(d_ref, abs=2e-4), (x, y, yaw)
        checked += 1
    assert checked > 300


def test_polygon_world_matches_shapely_and_contains_small_robot():
    obstacles = [shapely.Polygon([(2, 2), (6, 2), (6, 3), (3, 3), (3, 6), (2, 6)]),  # an L
                 shapely.box(7, 7, 8, 9)]
    world = CollisionWorld.from_polygons(obstacles, bounds=[[0, 0], [10, 10]])
    fp = Footprint.rectangle(0.4, 0.2)
    assert world.collides(fp, 2.5, 4.0, 0.3)  # fully inside the L's arm
    assert not world.collides(fp, 4.0, 4.0, 0.0)  # in the L's inner corner
    assert world.distance(fp, 4.0, 4.0, 0.0) == pytest.approx(0.8)  # to x = 3
    assert world.collides(Footprint.circle(0.5), 9.7, 5.0)  # crosses the wall at x = 10
    with pytest.raises(ValueError, match="holes"):
        CollisionWorld.from_polygons([shapely.box(0, 0, 4, 4).difference(shapely.box(1, 1, 2, 2))])
