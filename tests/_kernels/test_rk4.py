"""The clearance constraint's compiled geometry: exact segment distances (against shapely)
and the projection (every segment ends at its target, from any start, given a valid
anchor). The integration loop itself is held to the numpy reference in
tests/smoothing/test_rk4.py."""

from __future__ import annotations

import numpy as np
import pytest

from improved_astar._kernels.rk4 import project_clearance, segment_clearances, segment_obstacle
from improved_astar.maps.grid import GridMap
from improved_astar.search.plan import plan
from improved_astar.smoothing.checkers import GridChecker
from improved_astar.smoothing.rk4 import resample_path
from tests.reference import shapely_segment_clearances


def test_segment_distances_match_shapely():
    rng = np.random.default_rng(2)
    for border in (True, False):
        occ = rng.random((12, 15)) < 0.25
        grid = GridMap(occ)
        padded = GridChecker(grid, border_is_obstacle=border).padded_occupancy()
        pts = rng.uniform(0.05, 11.9, (400, 2))
        pts[::5] = np.round(pts[::5])  # on cell corners and edges
        got = segment_clearances(pts, padded, border, 3.0)
        want = shapely_segment_clearances(pts, grid, border=border)
        close = want <= 3.0
        np.testing.assert_allclose(got[close], want[close], atol=1e-12)
        assert np.all(np.isinf(got[~close]) | (got[~close] > 3.0 - 1e-12))
        # the closest points it reports are that far apart, and the obstacle one is blocked
        for i in np.flatnonzero(close & (want > 0))[:50]:
            d, mx, my, qx, qy = segment_obstacle(padded, border, *pts[i], *pts[i + 1], 3.0)
            assert np.hypot(mx - qx, my - qy) == pytest.approx(d, abs=1e-12)


def test_projection_meets_every_target_from_a_shaken_start():
    rng = np.random.default_rng(5)
    checked = 0
    while checked < 8:
        occ = rng.random((16, 16)) < 0.25
        occ[0, 0] = occ[-1, -1] = False
        grid = GridMap(occ)
        res = plan(grid, (0, 0), (15, 15), method="astar")
        if not res.found:
            continue
        checked += 1
        anchor = resample_path(res.path, 1.0)[0]
        padded = GridChecker(grid).padded_occupancy()
        targets = np.minimum(segment_clearances(anchor, padded, True, 0.5), 0.5)
        p = anchor + rng.normal(0.0, 0.15, anchor.shape)  # into the walls, and corners
        p[[0, -1]] = anchor[[0, -1]]
        before = shapely_segment_clearances(p, grid)
        project_clearance(p, anchor, padded, True, targets, True, 64)
        after = shapely_segment_clearances(p, grid)
        assert np.all(after >= targets - 1e-9)
        assert np.any(before < targets - 0.05)  # there was something to do
        np.testing.assert_array_equal(p[[0, -1]], anchor[[0, -1]])
