from __future__ import annotations

import math

import numpy as np
import pytest

from improved_astar import metrics
from improved_astar.maps.grid import GridMap
from improved_astar.metrics import path_metrics

L_PATH = np.array([[0.5, 0.5], [1.5, 0.5], [2.5, 0.5], [2.5, 1.5], [2.5, 2.5]])  # one 90 deg


def test_length_nodes_and_key_waypoints():
    assert metrics.path_length(L_PATH) == pytest.approx(4.0)
    assert metrics.key_waypoints(L_PATH).tolist() == [[0.5, 0.5], [2.5, 0.5], [2.5, 2.5]]
    assert metrics.inflection_points(L_PATH) == 1
    # duplicates are ignored, collinear points merged
    dup = np.array([[0, 0], [0, 0], [1, 1], [2, 2], [2, 2], [3, 2]], float)
    assert metrics.key_waypoints(dup).tolist() == [[0, 0], [2, 2], [3, 2]]
    assert metrics.inflection_points(dup) == 1
    assert metrics.path_length(dup) == pytest.approx(2 * math.sqrt(2) + 1)


def test_turning_and_curvature():
    assert metrics.turning_angles(L_PATH) == pytest.approx([0, math.pi / 2, 0])
    assert metrics.total_turning(L_PATH) == pytest.approx(math.pi / 2)
    assert metrics.max_turning(L_PATH) == pytest.approx(math.pi / 2)
    # 90 degrees over unit segments: curvature pi/2 per unit
    assert metrics.max_curvature(L_PATH) == pytest.approx(math.pi / 2)
    zigzag = np.array([[0, 0], [1, 1], [2, 0], [3, 1]], float)
    assert metrics.turning_angles(zigzag) == pytest.approx([math.pi / 2, math.pi / 2])
    assert metrics.inflection_points(zigzag) == 2
    assert metrics.curvature_sign_changes(zigzag) == 1  # right then left
    theta = np.linspace(0, np.pi, 50)
    s_curve = np.r_[np.c_[np.cos(theta), np.sin(theta)],  # left half circle, then right
                    np.c_[-2 + np.cos(-theta[1:]), np.sin(-theta[1:])]]
    assert metrics.curvature_sign_changes(s_curve) == 1
    assert metrics.curvature_sign_changes(L_PATH) == 0
    back = np.array([[0, 0], [2, 0], [1, 0]], float)  # a reversal turns by pi
    assert metrics.max_turning(back) == pytest.approx(math.pi)
    assert metrics.max_curvature(back) == pytest.approx(math.pi / 1.5)


def test_smoothness_does_not_grow_with_waypoints():
    coarse = L_PATH
    fine = metrics.resample(coarse, 0.05)
    assert len(fine) > 60
    assert metrics.smoothness(fine) == pytest.approx(metrics.smoothness(coarse))
    assert metrics.smoothness(coarse) == pytest.approx((math.pi / 2) / 4.0)
    assert metrics.smoothness([[0, 0], [5, 5]]) == 0.0
    theta = np.linspace(0, math.pi / 2, 200)  # quarter circle of radius 3
    arc = np.c_[3 * np.cos(theta), 3 * np.sin(theta)]
    assert metrics.smoothness(arc) == pytest.approx(1 / 3, rel=1e-2)  # the mean curvature


def test_min_clearance_is_continuous_not_vertex_only():
    occ = np.zeros((5, 5), bool)
    occ[2, 2] = True  # the square [2, 3] x [2, 3]
    grid = GridMap(occ)
    # the vertices are 1.5 away; the segment between them passes 0.5 below the square
    path = np.array([[0.5, 1.5], [4.5, 1.5]])
    assert metrics.min_clearance(path, grid) == pytest.approx(0.5, abs=0.005)
    assert metrics.min_clearance([[0.5, 0.5], [0.5, 4.5]], grid) == pytest.approx(1.5,
                                                                                   abs=0.005)
    assert metrics.min_clearance([[0.5, 2.5], [4.5, 2.5]], grid) == 0.0  # through it
    assert metrics.min_clearance(path, GridMap(np.zeros((5, 5), bool))) == math.inf


def test_path_metrics_dict_and_bad_paths():
    m = path_metrics(L_PATH, GridMap(np.zeros((3, 3), bool)))
    assert m["nodes"] == 5 and m["key_waypoints"] == 3 and m["inflection_points"] == 1
    assert m["total_turning"] == pytest.approx(math.pi / 2)
    assert set(m) == {metric.name for metric in metrics.METRICS}
    grid_only = {metric.name for metric in metrics.METRICS if metric.needs_grid}
    assert grid_only == {"min_clearance", "mean_clearance"}
    assert set(path_metrics(L_PATH)) == set(m) - grid_only  # no grid, no clearance
    with pytest.raises(ValueError, match="NaN"):
        metrics.path_length([[0, 0], [np.nan, 1]])
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        metrics.path_length([1, 2, 3])
    assert metrics.inflection_points([[0, 0]]) == 0 and metrics.path_length([[1, 1]]) == 0.0
