"""Simplifier pipelines mixing OMPL's stages and RK4."""

from __future__ import annotations

import pytest

from improved_astar.ompl.pipelines import STAGES, simplify_path
from improved_astar.ompl.space_information import make_space_information
from improved_astar.ompl.spaces import array_to_path, path_to_array
from tests.worlds import maze, world_path


def test_simplify_path_pipeline():
    grid = maze()
    si = make_space_information(grid, kind="r2")
    path = array_to_path(si, world_path(grid, "astar"))
    # (collapseCloseVertices goes first: on the thousands of states smoothBSpline leaves,
    # OMPL's collapseCloseVertices takes minutes.)
    stages = ["collapseCloseVertices", "reduceVertices", "rk4", "partialShortcutPath",
              "perturbPath", "smoothBSpline", "rk4"]
    report = simplify_path(path, si, stages, grid=grid)
    assert [s.name for s in report.stages] == stages
    assert all(s.time_s >= 0 for s in report.stages)
    assert report.stages[1].changed  # a staircase A* path always loses vertices
    assert len(report.rk4) == 2 and report.stages[2].changed and report.rk4[0].iterations > 0
    assert report.stages[-1].states == path.getStateCount()
    with pytest.raises(ValueError, match="valid stages") as err:
        simplify_path(path, si, ["reduceVertices", "rk5"])
    for name in STAGES:
        assert name in str(err.value)


def test_a_single_state_passes_through_every_stage():
    # plan() with start == goal gives one state; OMPL's perturbPath used to crash on it
    grid = maze()
    si = make_space_information(grid, kind="r2")
    point = world_path(grid, "astar")[:1]
    path = array_to_path(si, point)
    report = simplify_path(path, si, list(STAGES), grid=grid)
    assert [s.name for s in report.stages] == list(STAGES)
    assert not report.changed and all(s.states == 1 for s in report.stages)
    assert path_to_array(path).tolist() == point.tolist()
    assert report.rk4[0].passthrough


def test_rk4_and_rk4_paper_stages():
    # "rk4" keeps the input's clearance (the grid path's 0.5 cells), "rk4_paper" is the paper
    # preset (no constraint): the same as RK4Smoother(si, "paper"), and closer to the walls.
    import numpy as np

    from improved_astar.ompl.rk4_stage import RK4Smoother
    from tests.reference import shapely_segment_clearances

    grid = maze()
    si = make_space_information(grid, kind="r2")
    pts = world_path(grid, "astar")
    out = {}
    for stage in ("rk4", "rk4_paper"):
        path = array_to_path(si, pts)
        report = simplify_path(path, si, [stage], grid=grid)
        assert report.stages[0].changed and len(report.rk4) == 1
        out[stage] = grid.to_map(path_to_array(path)[:, :2])
    own = shapely_segment_clearances(grid.to_map(pts), grid).min()
    assert shapely_segment_clearances(out["rk4"], grid).min() >= own - 1e-9
    assert shapely_segment_clearances(out["rk4_paper"], grid).min() < own - 0.05
    path = array_to_path(si, pts)
    RK4Smoother(si, "paper", grid=grid).smooth(path)
    np.testing.assert_allclose(grid.to_map(path_to_array(path)[:, :2]), out["rk4_paper"],
                               atol=1e-12)
