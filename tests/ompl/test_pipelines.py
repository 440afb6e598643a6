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
