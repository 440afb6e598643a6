"""GridSearchPlanner: the grid searches behind OMPL's planner interface (here improved Theta*,
configured as planners/improved_thetastar.toml configures it)."""

from __future__ import annotations

import numpy as np
from ompl import geometric as og

from improved_astar import load_map, make_space_information
from improved_astar.data import paper_maps_dir
from improved_astar.ompl import GridSearchPlanner, make_state, path_to_array
from improved_astar.search.plan import plan
from improved_astar.smoothing.distance import segments_free


def test_improved_theta_star_as_an_ompl_planner_returns_the_search_path():
    grid = load_map(paper_maps_dir() / "random30.yaml")
    si = make_space_information(grid, kind="r2")
    ss = og.SimpleSetup(si)
    planner = GridSearchPlanner(si, grid, "improved_thetastar_k1", method="improved-theta*",
                                k=1.0)
    ss.setPlanner(planner)
    ss.setStartAndGoalStates(make_state(si, 0.5, 0.5), make_state(si, 19.5, 19.5))
    assert ss.solve(1.0)
    assert planner.last_error is None
    path = ss.getSolutionPath()
    assert path.check()
    points = grid.to_map(path_to_array(path)[:, :2])
    expected = plan(grid, (0, 0), (19, 19), method="improved-theta*", k=1.0)
    assert np.allclose(points, expected.path)
    assert segments_free(points, grid).all()
    assert np.isclose(path.length(), expected.length * grid.resolution)
