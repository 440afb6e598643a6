"""Distance field and continuous path check against brute force on random maps."""

from __future__ import annotations

import numpy as np
import pytest

from improved_astar.maps.grid import GridMap
from improved_astar.smoothing.distance import (
    DistanceField,
    distance_to_obstacles,
    path_is_free,
    segments_free,
)


def _brute_distance(occ: np.ndarray, pts: np.ndarray, border: bool) -> np.ndarray:
    """Distance to every closed obstacle square, one by one (and to the outside region)."""
    ys, xs = np.nonzero(occ)
    out = np.full(len(pts), np.inf)
    for x, y in zip(xs, ys, strict=True):
        dx = np.maximum(0.0, np.maximum(x - pts[:, 0], pts[:, 0] - (x + 1)))
        dy = np.maximum(0.0, np.maximum(y - pts[:, 1], pts[:, 1] - (y + 1)))
        out = np.minimum(out, np.hypot(dx, dy))
    if border:
        h, w = occ.shape
        inside = (pts[:, 0] >= 0) & (pts[:, 0] <= w) & (pts[:, 1] >= 0) & (pts[:, 1] <= h)
        edge = np.minimum.reduce([pts[:, 0], w - pts[:, 0], pts[:, 1], h - pts[:, 1]])
        out = np.where(inside, np.minimum(out, edge), 0.0)
    return out


def _random_map(rng, h, w, density):
    return GridMap(rng.random((h, w)) < density)


@pytest.mark.parametrize("border", [True, False])
@pytest.mark.parametrize("seed", range(6))
def test_distance_matches_brute_force(seed, border):
    rng = np.random.default_rng(seed)
    h, w = (int(v) for v in rng.integers(3, 25, size=2))
    grid = _random_map(rng, h, w, rng.uniform(0.02, 0.5))
    pts = rng.uniform([-2, -2], [w + 2, h + 2], size=(400, 2))
    # Points exactly on grid lines and lattice points are the tricky ones.
    pts[:50] = np.round(pts[:50])
    pts[50:100, 0] = np.round(pts[50:100, 0])
    field = DistanceField(grid, border_is_obstacle=border)
    d, direction, nearest = field.query(pts)
    ref = _brute_distance(grid.occupancy, pts, border)
    np.testing.assert_allclose(d, ref, atol=1e-12)
    ok = np.isfinite(d) & (d > 0)
    # The nearest point really is at that distance, and the direction is unit and outward.
    np.testing.assert_allclose(np.linalg.norm(pts[ok] - nearest[ok], axis=1), d[ok], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(direction[ok], axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(nearest[ok] + d[ok, None] * direction[ok], pts[ok], atol=1e-12)
    # The nearest point lies on an obstacle: distance 0 from it.
    if ok.any():
        np.testing.assert_allclose(field.distance(nearest[ok]), 0.0, atol=1e-12)


@pytest.mark.parametrize("cutoff", [0.3, 0.5, 0.999, 1.5, 4.0])
@pytest.mark.parametrize("border", [True, False])
def test_max_distance_cuts_off_but_stays_exact_below(border, cutoff):
    rng = np.random.default_rng(7)
    grid = _random_map(rng, 30, 30, 0.03)
    pts = rng.uniform(-1, 31, size=(2000, 2))
    field = DistanceField.of(grid, border_is_obstacle=border)
    full = field.distance(pts)
    np.testing.assert_allclose(full, _brute_distance(grid.occupancy, pts, border), atol=1e-12)
    cut = field.distance(pts, max_distance=cutoff)
    near = full <= cutoff
    assert near.sum() > 50
    np.testing.assert_array_equal(cut[near], full[near])
    assert np.all(np.isinf(cut[~near]))


def test_hand_values_and_units():
    occ = np.zeros((5, 5), bool)
    occ[2, 2] = True  # square [2,3] x [2,3]
    grid = GridMap(occ)
    field = DistanceField(grid, border_is_obstacle=False)
    d, direction, _ = field.query(np.array([[0.5, 2.5], [4.0, 4.0], [2.5, 2.5], [3.0, 2.2]]))
    np.testing.assert_allclose(d, [1.5, np.sqrt(2.0), 0.0, 0.0])
    np.testing.assert_allclose(direction[0], [-1.0, 0.0])
    np.testing.assert_allclose(direction[1], [np.sqrt(0.5), np.sqrt(0.5)])
    # With the border as obstacle the corner point (0.5, 0.5) is 0.5 from the edge.
    assert distance_to_obstacles(grid, np.array([[0.5, 0.5]]))[0] == pytest.approx(0.5)
    assert DistanceField.of(grid) is DistanceField.of(grid)
    # No obstacle anywhere and an open border: infinitely far, no direction.
    d, direction, _ = DistanceField(GridMap(np.zeros((3, 3), bool)),
                                    border_is_obstacle=False).query(np.array([[1.0, 1.0]]))
    assert np.isinf(d[0]) and not direction.any()


def test_signed_distance_inside_points_out():
    occ = np.zeros((7, 7), bool)
    occ[2:5, 2:5] = True  # 3x3 block [2,5]^2
    field = DistanceField(GridMap(occ), border_is_obstacle=False)
    sd, direction = field.signed_distance(np.array([[3.5, 3.5], [2.2, 3.5], [1.0, 3.5]]))
    np.testing.assert_allclose(sd, [-1.5, -0.2, 1.0])
    np.testing.assert_allclose(direction[1], [-1.0, 0.0])
    np.testing.assert_allclose(direction[2], [-1.0, 0.0])


def test_bad_points_rejected():
    field = DistanceField(GridMap(np.zeros((3, 3), bool)))
    with pytest.raises(ValueError, match="NaN"):
        field.distance(np.array([[np.nan, 1.0]]))
    with pytest.raises(ValueError, match="shape"):
        field.distance(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="margin"):
        segments_free(np.zeros((2, 2)), GridMap(np.zeros((3, 3), bool)), margin=-1)


def _brute_segments(occ, path, margin, border):
    """Reference: dense sampling of each segment (1e-3 cells) against the brute distance."""
    res = []
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = int(np.ceil(np.linalg.norm(b - a) / 1e-3)) + 1
        pts = a + np.linspace(0, 1, n)[:, None] * (b - a)
        res.append(bool(_brute_distance(occ, pts, border).min() > margin))
    return np.array(res)


@pytest.mark.parametrize("margin", [0.0, 0.3, 1.2])
@pytest.mark.parametrize("seed", range(4))
def test_segments_free_matches_brute_force(seed, margin):
    rng = np.random.default_rng(100 + seed)
    grid = _random_map(rng, 12, 14, 0.15)
    path = rng.uniform(0.0, [14, 12], size=(40, 2))
    got = segments_free(path, grid, margin=margin)
    ref = _brute_segments(grid.occupancy, path, margin, True)
    # Sampling can only miss a graze shallower than 1e-3; exclude those near-ties.
    dense_margin = _brute_segments(grid.occupancy, path, margin + 2e-3, True)
    undecided = ref != dense_margin
    np.testing.assert_array_equal(got[~undecided], ref[~undecided])
    assert (~undecided).sum() > 30


def test_touching_a_corner_or_edge_is_a_collision():
    occ = np.zeros((4, 4), bool)
    occ[1, 1] = True  # square [1,2] x [1,2]
    grid = GridMap(occ)
    # Diagonal through the obstacle's corner (2, 2); edge-grazing along y = 1; clear pass.
    assert not path_is_free(np.array([[2.5, 1.5], [1.5, 2.5]]), grid)
    assert not path_is_free(np.array([[3.0, 3.0], [2.0, 2.0], [2.5, 1.5]]), grid)
    assert not path_is_free(np.array([[0.5, 1.0], [3.5, 1.0]]), grid)
    assert path_is_free(np.array([[0.5, 0.5], [3.5, 0.5]]), grid)
    assert not path_is_free(np.array([[0.5, 0.5], [3.5, 0.5]]), grid, margin=0.5)
    assert path_is_free(np.array([[0.5, 0.5], [3.5, 0.5]]), grid, margin=0.49)
    # Leaving the map crosses the border obstacle unless told otherwise.
    assert not path_is_free(np.array([[0.5, 0.5], [-0.5, 0.5]]), grid)
    assert path_is_free(np.array([[0.5, 0.5], [-0.5, 0.5]]), grid, border_is_obstacle=False)
