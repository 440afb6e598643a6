"""The RK4 smoother's validity guarantee (the repair after the iterations), checked
independently by dense sampling of the occupancy grid: springs that would cut a corner,
the default smoothing, and random maps and paths."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from improved_astar.maps.grid import GridMap
from improved_astar.metrics import curvature_sign_changes
from improved_astar.search.plan import plan
from improved_astar.smoothing.distance import path_is_free
from improved_astar.smoothing.rk4 import smooth_rk4
from tests.reference import dense_free, shapely_segment_clearances
from tests.worlds import detour_world


def _turns(path: np.ndarray) -> np.ndarray:
    d = np.diff(path, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    return np.angle(np.exp(1j * np.diff(heading)))



def test_springs_alone_would_cut_the_corner_and_the_repair_prevents_it():
    grid, path = detour_world()
    # No repulsion, strong springs, no clearance constraint: the raw RK4 result crosses the
    # block.
    out, rep = smooth_rk4(path, grid, gamma=0.0, beta=0.5, alpha=0.01, max_iterations=300,
                          min_clearance=0.0)
    assert rep.interpolated + rep.pulled_back + rep.reverted > 0
    assert rep.valid and path_is_free(out, grid) and dense_free(out, grid)
    np.testing.assert_array_equal(out[[0, -1]], path[[0, -1]])
    assert np.sum(np.hypot(*np.diff(out, axis=0).T)) < np.sum(np.hypot(*np.diff(path, axis=0).T))


def test_default_smoothing_shortens_and_keeps_clear():
    grid, path = detour_world()
    out, rep = smooth_rk4(path, grid)
    assert rep.valid and dense_free(out, grid)
    assert np.abs(_turns(out)).max() < np.abs(_turns(path)).max()
    out_m, rep_m = smooth_rk4(path, grid, margin=0.3)
    assert path_is_free(out_m, grid, margin=0.3)


def _inflections(path: np.ndarray, tol: float = 1e-3) -> int:
    """Sign changes of the turning direction, ignoring turns below ``tol`` radians."""
    return curvature_sign_changes(path, tol)


def _key_waypoints(path: np.ndarray) -> int:
    return int(np.sum(np.abs(_turns(path)) > 1e-9))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), density=st.floats(0.0, 0.35),
       size=st.integers(8, 28), method=st.sampled_from(["astar", "improved"]))
def test_property_random_maps_and_paths(seed, density, size, method):
    rng = np.random.default_rng(seed)
    occ = rng.random((size, size)) < density
    free = np.argwhere(~occ)
    assume(len(free) >= 2)
    (sy, sx), (gy, gx) = free[rng.choice(len(free), 2, replace=False)]
    grid = GridMap(occ)
    res = plan(grid, (int(sx), int(sy)), (int(gx), int(gy)), method=method)
    assume(res.found and len(res.path) >= 3)
    for preset in ("paper", "default"):
        out, rep = smooth_rk4(res.path, grid, preset)
        assert rep.valid
        assert dense_free(out, grid)
        assert path_is_free(out, grid)
        np.testing.assert_array_equal(out[0], res.path[0])
        np.testing.assert_array_equal(out[-1], res.path[-1])
    # The paper's smoother adds no inflections; the default may (it wraps corners at exactly
    # the input's clearance, README "What each smoother trades"), but keeps that clearance.
    paper, _ = smooth_rk4(res.path, grid, "paper")
    assert _inflections(paper) <= _key_waypoints(res.path)
    own = shapely_segment_clearances(res.path, grid).min()
    assert shapely_segment_clearances(out, grid).min() >= own - 1e-9
