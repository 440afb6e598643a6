import math

import numpy as np
import pytest
import shapely
from ompl import base as ob
from ompl import geometric as og

from improved_astar.collision import (
    CollisionWorld,
    FCLValidityChecker,
    Footprint,
    free_layers,
    heading_yaws,
)
from improved_astar.maps import GridMap
from improved_astar.ompl_support import make_space_information, make_state


def _random_grid(seed=0, shape=(30, 40), ratio=0.2, resolution=0.5, origin=(1.0, 2.0)):
    rng = np.random.default_rng(seed)
    return GridMap(rng.random(shape) < ratio, resolution=resolution, origin=origin)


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
    grid = _random_grid(1)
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
    grid = _random_grid(2, shape=(20, 24))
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


@pytest.mark.parametrize("footprint", [
    Footprint.point(), Footprint.circle(0.55), Footprint.circle(0.5),
    Footprint.rectangle(1.5, 0.5),
    Footprint.polygon([(-0.3, -0.3), (1.2, 0.0), (-0.3, 0.3)]),
])
def test_free_layers_match_brute_force_fcl(footprint):
    grid = _random_grid(4, shape=(18, 22), resolution=0.5, origin=(-1.0, 0.5))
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


def test_heading_yaws_follow_the_lattice_moves():
    np.testing.assert_allclose(heading_yaws(8), np.arange(8) * math.pi / 4 -
                               np.where(np.arange(8) > 4, 2 * math.pi, 0))
    y16 = heading_yaws(16)
    assert y16[1] == pytest.approx(math.atan2(1, 2))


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
