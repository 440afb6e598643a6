"""The RK4 smoother's clearance constraint, checked with shapely's distances (independent of
the package's geometry): the bound on random maps, kept by the integration, the paper preset
without it, and eq. 9 held at the targets."""

from __future__ import annotations

import numpy as np
import pytest

from improved_astar.maps.grid import GridMap
from improved_astar.search.plan import plan
from improved_astar.smoothing.distance import segment_pairs_free
from improved_astar.smoothing.rk4 import RK4Params, resample_path, smooth_rk4
from tests.reference import shapely_segment_clearances


def _random_problems(seed: int, count: int, size: int = 20):
    """``count`` random maps (20 % or 30 %) with a corner-to-corner path of each method."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        occ = rng.random((size, size)) < rng.choice([0.2, 0.3])
        occ[0, 0] = occ[-1, -1] = False
        grid = GridMap(occ)
        method = ("astar", "improved", "theta*")[len(out) % 3]
        res = plan(grid, (0, 0), (size - 1, size - 1), method=method)
        if res.found:
            out.append((grid, res.path))
    return out


@pytest.mark.parametrize("c", [None, 0.3, 0.5, 0.8])
def test_clearance_bound_holds_on_random_maps(c):
    # The bound, checked with shapely's distances (independent of the package's geometry):
    # each segment of the result keeps min(c, the input's clearance on that segment), and
    # by default c is the input's own (minimum) clearance.
    for grid, path in _random_problems(3, 6):
        p0 = resample_path(path, 1.0)[0]
        out, rep = smooth_rk4(path, grid, min_clearance=c)
        assert rep.valid and len(out) == len(p0)
        e = shapely_segment_clearances(p0, grid)
        got = shapely_segment_clearances(out, grid)
        wanted = np.minimum(e.min() if c is None else c, e)
        assert np.all(got >= wanted - 1e-9), (got - wanted).min()
        assert rep.min_clearance == pytest.approx(wanted.min(), abs=1e-9)
        # where the input is closer than c, the result is not closer than the input there
        tight = e < (e.min() if c is None else c)
        assert np.all(got[tight] >= e[tight] - 1e-9)
        # and the package's own exact check agrees (DistanceField geometry, segment by
        # segment at its target; it counts a touch within 1e-9 as a collision)
        for w in np.unique(wanted):
            at = np.flatnonzero(wanted == w)
            assert segment_pairs_free(out[at], out[at + 1], grid, margin=max(w - 3e-9, 0)).all()


def test_clearance_is_kept_by_the_integration_not_by_rejection():
    # A grid path keeps its 0.5 cells, shortened: the projection inside the integration does
    # it (nothing left for the repair), and the result is shorter than the input.
    for grid, path in _random_problems(5, 4)[:2]:
        out, rep = smooth_rk4(path, grid)
        assert rep.min_clearance == pytest.approx(0.5)
        assert rep.clearance_repairs == 0 and rep.reverted == 0
        assert shapely_segment_clearances(out, grid).min() >= 0.5 - 1e-9
        assert np.sum(np.hypot(*np.diff(out, axis=0).T)) < np.sum(
            np.hypot(*np.diff(path, axis=0).T)) - 0.3


def test_the_paper_preset_lowers_clearance_the_default_does_not():
    # What issue 15 measured: eq. 6-9 alone pull grid paths toward corners.
    closer = 0
    for grid, path in _random_problems(11, 6):
        paper, _ = smooth_rk4(path, grid, "paper")
        default, _ = smooth_rk4(path, grid)
        own = shapely_segment_clearances(resample_path(path, 1.0)[0], grid).min()
        assert shapely_segment_clearances(default, grid).min() >= own - 1e-9
        closer += shapely_segment_clearances(paper, grid).min() < own - 0.05
    assert closer >= 3


def test_below_its_target_a_point_is_left_to_the_projection():
    # Eq. 9's floor is each point's clearance target (the smaller of its two segments'), so
    # the RK4 stages do not run into a stiff wall inside the constraint: on grid paths the
    # step stays at h = 1 (it fell to the 1/1000 floor before), and the result still keeps
    # the clearance.
    from improved_astar.smoothing.clearance import repulsion_floors

    prm = RK4Params()
    np.testing.assert_allclose(repulsion_floors(np.array([0.5, 0.2, 0.01]), 4, prm),
                               [0.5, 0.2, 0.05, 0.05])
    np.testing.assert_allclose(repulsion_floors(None, 3, prm), [0.05] * 3)
    for grid, path in _random_problems(7, 4)[:2]:  # basic and improved A*
        out, rep = smooth_rk4(path, grid)
        assert rep.min_step == 1.0 and rep.converged
        assert shapely_segment_clearances(out, grid).min() >= 0.5 - 1e-9
        _, paper = smooth_rk4(path, grid, "paper")
        assert paper.min_step < 0.5  # without the constraint the wall is felt
