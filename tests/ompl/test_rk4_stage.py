"""The RK4 smoother as an OMPL path-simplifier stage: SE2 and R2, footprints, polygon worlds."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from improved_astar.maps.grid import GridMap
from improved_astar.ompl import collision, validity
from improved_astar.ompl.rk4_stage import RK4Smoother
from improved_astar.ompl.space_information import make_space_information
from improved_astar.ompl.spaces import (
    array_to_path,
    make_state,
    path_to_array,
)
from improved_astar.search.plan import plan
from tests.reference import dense_free
from tests.worlds import maze, world_path


@pytest.mark.parametrize("kind", ["r2", "se2"])
def test_rk4_stage_modifies_the_path_in_place(kind):
    grid = maze()
    si = make_space_information(grid, kind=kind)
    pts = world_path(grid)
    path = array_to_path(si, pts)
    smoother = RK4Smoother(si, grid=grid)
    assert smoother.smooth(path) is True
    out = path_to_array(path)
    assert path.check()
    np.testing.assert_allclose(out[[0, -1], :2], pts[[0, -1]])
    assert smoother.last_report.valid and smoother.last_report.iterations > 0
    assert path.length() < array_to_path(si, pts).length()
    # Independent check of the positions on the grid, 0.01 cells apart.
    assert dense_free(grid.to_map(out[:, :2]), grid)
    if kind == "se2":  # interior yaw follows the tangent (central difference)
        lam = smoother.last_report.blend
        d = out[2:, :2] - out[:-2, :2]
        tangent = np.arctan2(d[:, 1], d[:, 0])
        err = np.angle(np.exp(1j * (out[1:-1, 2] - tangent)))
        np.testing.assert_allclose(err[lam[1:-1] == 1.0], 0.0, atol=1e-9)


def _fcl_fine_check(world, robot, out: np.ndarray, step: float = 0.01) -> None:
    """Independent: pose the footprint with FCL every ``step`` metres / radians."""
    posed = world.robot(robot)
    for a, b in zip(out[:-1], out[1:], strict=True):
        dyaw = np.angle(np.exp(1j * (b[2] - a[2])))
        n = int(np.ceil(max(np.linalg.norm(b[:2] - a[:2]), abs(dyaw)) / step)) + 1
        for t in np.linspace(0, 1, n):
            xy = a[:2] + t * (b[:2] - a[:2])
            assert not posed.collides(xy[0], xy[1], a[2] + t * dyaw)


def _maze_with_rectangle(length, width):
    """The test maze, its FCL world, a rectangle robot and an SE2 space checked with FCL."""
    grid = maze(resolution=1.0)
    world = collision.CollisionWorld.from_grid(grid)
    robot = collision.Footprint.rectangle(length, width)
    si = make_space_information(
        grid, lambda si: validity.FCLValidityChecker(si, world, robot), kind="se2")
    return grid, world, robot, si


def test_rk4_stage_on_a_lattice_planner_path_with_rotations_in_place():
    from ompl import geometric as og

    from improved_astar.ompl.planner import ImprovedAStar

    grid, world, robot, si = _maze_with_rectangle(1.2, 0.5)
    ss = og.SimpleSetup(si)
    ss.setPlanner(ImprovedAStar(si))
    ss.setStartAndGoalStates(make_state(si, 2.5, 2.5, 0.0),
                             make_state(si, 20.5, 20.5, 0.0))
    assert ss.solve(10.0) and ss.haveExactSolutionPath()
    path = og.PathGeometric(ss.getSolutionPath())
    before = path_to_array(path)
    still = np.all(np.diff(before[:, :2], axis=0) == 0, axis=1)
    assert still.any(), "the lattice path should turn in place somewhere"
    smoother = RK4Smoother(si, grid=grid)
    assert smoother.smooth(path)
    out = path_to_array(path)
    assert smoother.last_report.valid and path.check()
    assert path.length() < og.PathGeometric(ss.getSolutionPath()).length()
    np.testing.assert_allclose(out[[0, -1]], before[[0, -1]], atol=1e-12)
    _fcl_fine_check(world, robot, out)


def test_rk4_stage_footprint_is_checked_by_the_validity_checker():
    grid, world, robot, si = _maze_with_rectangle(0.8, 0.4)
    path = array_to_path(si, world_path(grid))
    smoother = RK4Smoother(si, grid=grid, invalid_input="passthrough")
    changed = smoother.smooth(path)
    rep = smoother.last_report
    assert rep.input_valid, "the test path should be valid for this footprint"
    assert changed and rep.valid
    # Independent: pose the footprint with FCL every 0.01 cells along the result.
    _fcl_fine_check(world, robot, path_to_array(path))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), kind=st.sampled_from(["r2", "se2"]))
def test_property_rk4_stage_on_random_maps(seed, kind):
    rng = np.random.default_rng(seed)
    occ = rng.random((16, 16)) < 0.25
    occ[1, 1] = occ[14, 14] = False
    grid = GridMap(occ, resolution=0.5, origin=(-3.0, 2.0))
    res = plan(grid, (1, 1), (14, 14), method="improved")
    assume(res.found)
    si = make_space_information(grid, kind=kind)
    pts = grid.to_world(res.path)
    path = array_to_path(si, pts)
    before = path_to_array(path)
    smoother = RK4Smoother(si, grid=grid)
    smoother.smooth(path)
    out = path_to_array(path)
    assert smoother.last_report.valid and path.check()
    np.testing.assert_array_equal(out[[0, -1]], before[[0, -1]])  # yaw too (SE2)
    assert dense_free(grid.to_map(out[:, :2]), grid)


def test_rk4_stage_on_a_grid_uses_the_kernel_and_agrees_with_the_reference(monkeypatch):
    from improved_astar.smoothing import rk4

    grid = maze()
    si = make_space_information(grid, kind="se2")
    pts = world_path(grid)
    smoother = RK4Smoother(si, grid=grid)
    assert smoother.checker.repulsion_grid is smoother.checker.grid_checker
    fast = array_to_path(si, pts)
    assert smoother.smooth(fast)
    # the same smoothing through the numpy reference
    monkeypatch.setattr(rk4, "_integrate_compiled",
                        lambda p0, grid, params, report, targets=None: rk4.integrate_reference(
                            p0, smoother.checker, params, report, targets))
    slow = array_to_path(si, pts)
    assert smoother.smooth(slow)
    np.testing.assert_allclose(path_to_array(fast), path_to_array(slow),
                               atol=1e-9)
    assert fast.check()


def test_rk4_stage_passthrough_and_bad_parameters():
    grid = GridMap(np.zeros((10, 10), bool))
    si = make_space_information(grid, kind="r2")
    short = array_to_path(si, np.array([[1.5, 1.5], [4.5, 4.5]]))
    smoother = RK4Smoother(si, grid=grid)
    assert smoother.smooth(short) is False and short.getStateCount() == 2
    with pytest.raises(TypeError, match="alhpa"):
        RK4Smoother(si, grid=grid, alhpa=0.1)
    with pytest.raises(ValueError, match="gamma"):
        RK4Smoother(si, grid=grid, gamma=-1)


def test_rk4_stage_in_a_polygon_world_uses_exact_2d_repulsion():
    import shapely

    world = collision.CollisionWorld.from_polygons(
        [shapely.box(4.0, 0.0, 5.0, 6.0)], bounds=[[0.0, 0.0], [10.0, 8.0]])
    grid = GridMap(np.zeros((8, 10), bool))
    si = make_space_information(
        grid, lambda si: validity.FCLValidityChecker(si, world, collision.Footprint.point()),
        kind="r2")
    pts = np.array([[2.0, 2.0], [3.5, 6.5], [5.5, 6.5], [7.0, 2.0]])
    path = array_to_path(si, pts)
    smoother = RK4Smoother(si, world=world, radius=0.5)
    assert smoother.checker.grid is None  # world units, shapely distances
    d, direction = smoother.checker.repulsion(np.array([[3.8, 3.0], [4.5, 6.3]]), 0.5)
    np.testing.assert_allclose(d, [0.2, 0.3])
    np.testing.assert_allclose(direction, [[-1.0, 0.0], [0.0, 1.0]])
    assert smoother.smooth(path) and path.check()


def _fcl_clearances(si, out: np.ndarray, step: float = 0.005) -> np.ndarray:
    """Independent of the stage's sampling: FCL's clearance of the footprint every ``step``
    metres along each segment of ``out`` (N, 3) (yaw interpolated on the shortest arc)."""
    checker = si.getStateValidityChecker()
    state = si.allocState()
    per_segment = []
    for a, b in zip(out[:-1], out[1:], strict=True):
        dyaw = np.angle(np.exp(1j * (b[2] - a[2])))
        n = int(np.ceil(np.linalg.norm(b[:2] - a[:2]) / step)) + 1
        best = np.inf
        for t in np.linspace(0.0, 1.0, n):
            state.setXY(*(a[:2] + t * (b[:2] - a[:2])))
            state.setYaw(a[2] + t * dyaw)
            best = min(best, checker.clearance(state))
        per_segment.append(best)
    return np.array(per_segment)


@pytest.mark.parametrize("c", [None, 0.1, 0.25])
def test_rk4_stage_keeps_the_footprint_clearance(c):
    # A disc robot (0.2 m) on random maps at 0.5 m per cell, FCL distances: the result's
    # footprint clearance is at least min(c, the input's) along every segment, to within the
    # bound the sampling documents (half a check step); by default c is the input's own.
    from tests.reference import random_grid

    rng = np.random.default_rng(4)
    done = 0
    while done < 3:
        grid = random_grid(rng, (14, 18), density=0.2)
        grid = GridMap(grid.occupancy, resolution=0.5)
        world = collision.CollisionWorld.from_grid(grid)
        si = make_space_information(grid, lambda si, world=world: validity.FCLValidityChecker(
            si, world, collision.Footprint.circle(0.2)), kind="se2")
        free = np.argwhere(grid.free)
        (sy, sx), (gy, gx) = free[0], free[-1]
        res = plan(grid, (int(sx), int(sy)), (int(gx), int(gy)), method="astar")
        if not res.found or len(res.path) < 4:
            continue
        done += 1
        pts = grid.to_world(res.path)
        path = array_to_path(si, pts)
        smoother = RK4Smoother(si, grid=grid, min_clearance=c)
        assert smoother.checker.clearance_source == "footprint"
        smoother.smooth(path)
        out = path_to_array(path)
        rep = smoother.last_report
        assert rep.valid and path.check()
        inp = np.column_stack([pts, np.zeros(len(pts))])
        own = _fcl_clearances(si, inp).min()
        target = own if c is None else min(c, own)
        got = _fcl_clearances(si, out)
        tolerance = smoother.checker.check_step * grid.resolution / 2  # a disc: no yaw term
        assert got.min() >= target - tolerance, (got.min(), target)
        assert rep.min_clearance == pytest.approx(target, abs=0.01)


def test_rk4_stage_point_robot_clearance_is_the_grid_distance():
    grid = maze()
    si = make_space_information(grid, kind="r2")
    smoother = RK4Smoother(si, grid=grid, min_clearance=0.5 * grid.resolution)
    assert smoother.checker.clearance_source == "grid"
    pts = world_path(grid)
    path = array_to_path(si, pts)
    assert smoother.smooth(path)
    out = grid.to_map(path_to_array(path)[:, :2])
    from tests.reference import shapely_segment_clearances

    e = shapely_segment_clearances(grid.to_map(pts), grid).min()
    assert shapely_segment_clearances(out, grid).min() >= min(0.5, e) - 1e-9


def test_rk4_stage_paper_preset_and_a_checker_without_clearance():
    grid = maze()
    si = make_space_information(grid, lambda si: lambda state: True, kind="r2")
    smoother = RK4Smoother(si, "paper", grid=grid)
    assert smoother.params == RK4Smoother(si, grid=grid).params.replace(
        radius=0.5, repulsion="nearest", min_clearance=0.0)
    assert smoother.checker.clearance_source is None  # a plain function: no constraint
    path = array_to_path(si, world_path(grid))
    smoother.smooth(path)
    assert smoother.last_report.min_clearance == 0.0


def test_rk4_stage_keeps_a_rectangle_footprints_clearance():
    # SE2: the yaw follows the tangent, so the footprint turns; FCL's clearance along the
    # result (every 5 mm) against the documented bound between samples (half a check step
    # plus half the turn times the circumscribed radius). By default the input's own
    # clearance (0.24 m here) is kept; the paper preset comes closer (0.18 m).
    grid, world, robot, si = _maze_with_rectangle(0.8, 0.4)
    pts = world_path(grid)
    inp = path_to_array(array_to_path(si, pts))
    own = _fcl_clearances(si, inp).min()
    for params in ("default", "paper"):
        path = array_to_path(si, pts)
        smoother = RK4Smoother(si, params, grid=grid)
        assert smoother.smooth(path)
        out = path_to_array(path)
        rep = smoother.last_report
        assert rep.valid and path.check()
        got = _fcl_clearances(si, out)
        if params == "paper":
            assert got.min() < own - 0.03 and rep.min_clearance == 0.0
            continue
        assert rep.min_clearance == pytest.approx(own, abs=0.01)
        turn = np.abs(np.angle(np.exp(1j * np.diff(out[:, 2]))))
        slack = (smoother.checker.check_step * grid.resolution / 2
                 + robot.circumscribed_radius * turn / 2)
        assert np.all(got >= own - slack), (got - own + slack).min()
