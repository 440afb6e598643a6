"""RK4 smoother: eq. 6-9 against hand computation, equilibria, the compiled loop against the
numpy reference, and bad input. The parameters' ranges are tested in test_rk4_params.py, the
clearance constraint in test_clearance.py, the validity guarantee in test_repair.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

from improved_astar.maps.grid import GridMap
from improved_astar.search.plan import plan
from improved_astar.smoothing.checkers import GridChecker
from improved_astar.smoothing.distance import path_is_free
from improved_astar.smoothing.rk4 import RK4Params, force_terms, resample_path, smooth_rk4
from tests.worlds import detour_world, empty_grid


# -- eq. 6-9 by hand --------------------------------------------------------------------------
def test_one_rk4_step_matches_hand_computation():
    # Middle point of (9,9)-(10,10)-(11,9), far from obstacles (r = 0.5): dy/dt = 0.1 (1 - y)
    # + 0.3 (0 + 0 - 2 y) = 0.1 - 0.7 y in the frame y = Y - 9, x stays put by symmetry.
    path = np.array([[9.0, 9.0], [10.0, 10.0], [11.0, 9.0]])
    out, rep = smooth_rk4(path, empty_grid(), max_iterations=1, spacing=10.0)
    f = lambda y: 0.1 - 0.7 * y  # noqa: E731
    k1 = f(1.0)
    k2 = f(1.0 + 0.5 * k1)
    k3 = f(1.0 + 0.5 * k2)
    k4 = f(1.0 + k3)
    y1 = 1.0 + (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
    assert y1 == pytest.approx(0.569575, abs=1e-12)  # the number written out by hand
    np.testing.assert_allclose(out, [[9.0, 9.0], [10.0, 9.0 + y1], [11.0, 9.0]], atol=1e-12)
    assert rep.iterations == 1
    assert rep.final_change == pytest.approx(1.0 - y1)
    assert not rep.converged


def test_force_terms_follow_their_formulas():
    occ = np.zeros((10, 10), bool)
    occ[:, 5] = True  # wall x in [5, 6]
    grid = GridMap(occ)
    p0 = np.array([[1.0, 2.0], [2.0, 3.0], [4.7, 4.0], [3.0, 6.0]])
    p = p0 + np.array([[0.0, 0.0], [0.2, -0.1], [0.0, 0.0], [0.0, 0.0]])
    f = force_terms(p, p0, grid, "paper", alpha=0.1, beta=0.3, gamma=0.6, radius=0.5)
    np.testing.assert_allclose(f["attract"], 0.1 * (p0 - p))
    np.testing.assert_allclose(f["smooth"][1], 0.3 * (p[0] + p[2] - 2 * p[1]))
    np.testing.assert_allclose(f["smooth"][2], 0.3 * (p[1] + p[3] - 2 * p[2]))
    # Point 2 is 0.3 from the wall: gamma (1/d - 1/r) / d^2 pointing -x; the others feel none.
    d = 0.3
    np.testing.assert_allclose(f["repel"][2], [-0.6 * (1 / d - 1 / 0.5) / d**2, 0.0])
    np.testing.assert_allclose(f["repel"][[0, 1, 3]], 0.0)
    assert f["distance"][2] == pytest.approx(0.3)
    np.testing.assert_allclose(f["total"][[0, -1]], 0.0)  # fixed end points
    np.testing.assert_allclose(f["total"][1:-1], (f["attract"] + f["smooth"] + f["repel"])[1:-1])


def test_straight_path_in_free_space_is_a_fixed_point():
    path = np.column_stack([np.linspace(5, 30, 26), np.linspace(8, 20, 26)])
    out, rep = smooth_rk4(path, empty_grid())
    np.testing.assert_allclose(out, resample_path(path, 1.0)[0], atol=1e-12)
    assert len(out) == 51  # each 1.1-cell segment split in two
    assert rep.converged and rep.iterations == 1 and rep.final_change < 1e-12


def test_free_space_converges_to_the_spring_equilibrium():
    # Zigzag far from every obstacle: F = alpha (P0 - P) + beta L P, fixed ends, so the
    # equilibrium solves (alpha I - beta L) P = alpha P0 on the interior.
    n = 12
    p0 = np.column_stack([10.0 + np.arange(n), 15.0 + (np.arange(n) % 2)])
    out, rep = smooth_rk4(p0, empty_grid(), spacing=10.0, max_iterations=5000, threshold=1e-12)
    assert rep.converged
    alpha, beta = 0.1, 0.3
    k = n - 2
    a = (alpha + 2 * beta) * np.eye(k) - beta * (np.eye(k, k=1) + np.eye(k, k=-1))
    rhs = alpha * p0[1:-1].copy()
    rhs[0] += beta * p0[0]
    rhs[-1] += beta * p0[-1]
    expected = np.linalg.solve(a, rhs)
    np.testing.assert_allclose(out[1:-1], expected, atol=1e-9)
    np.testing.assert_array_equal(out[[0, -1]], p0[[0, -1]])


def test_resample_keeps_vertices_and_bounds_spacing():
    path = np.array([[0.5, 0.5], [3.5, 0.5], [3.5, 1.0], [5.5, 3.0]])
    pts, source = resample_path(path, 1.0)
    assert np.all(np.hypot(*np.diff(pts, axis=0).T) <= 1.0 + 1e-12)
    np.testing.assert_array_equal(pts[np.isin(source, [0, 1, 2, 3])], path)

# -- compiled integration against the numpy reference -------------------------------------------
def _random_case(seed: int):
    """A random map, an A* path on it (resampled) shaken so that stage points land inside
    obstacles and beyond the map border, and random smoother parameters."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(8, 24))
    occ = rng.random((n, n)) < rng.uniform(0.05, 0.35)
    occ[1, 1] = occ[n - 2, n - 2] = False
    grid = GridMap(occ)
    res = plan(grid, (1, 1), (n - 2, n - 2), method=("astar", "improved", "theta*")[seed % 3])
    p0 = resample_path(res.path if res.found else np.array([[0.5, 0.5], [n / 2, 0.3],
                                                             [n - 0.5, n - 0.5]]), 1.0)[0]
    if seed % 2:
        p0 = p0 + rng.normal(0.0, 0.3, p0.shape)
        p0[1:3] -= 1.8  # beyond the map's lower-left border
    params = RK4Params(alpha=float(rng.choice([0.1, 0.3])), beta=float(rng.choice([0.3, 0.1])),
                       gamma=float(rng.choice([0.6, 0.0, 2.0])),
                       radius=float(rng.choice([0.5, 0.3, 0.9, 1.0])), min_distance=0.05,
                       fix_endpoints=bool(seed % 5),
                       repulsion=("sum", "nearest")[seed % 2],
                       min_clearance=(None, 0.3, 0.0)[seed % 3])
    return grid, p0, params, bool(seed % 4 != 1)


def _on_free_square(e: np.ndarray, grid: GridMap, border: bool) -> np.ndarray:
    """(N,) whether each point lies in (or on the boundary of) some free cell square."""
    ok = np.zeros(len(e), bool)
    for ox in (-1e-9, 1e-9):
        for oy in (-1e-9, 1e-9):
            cx, cy = np.floor(e[:, 0] + ox).astype(int), np.floor(e[:, 1] + oy).astype(int)
            inside = (cx >= 0) & (cy >= 0) & (cx < grid.width) & (cy < grid.height)
            free = np.full(len(e), not border)
            free[inside] = ~grid.occupancy[cy[inside], cx[inside]]
            ok |= free
    return ok


def test_compiled_repulsion_matches_the_distance_field():
    from improved_astar._kernels.rk4 import _rk4_force

    rng = np.random.default_rng(7)
    occ = rng.random((15, 12)) < 0.3
    grid = GridMap(occ)
    # Anywhere in and around the map, plus points on cell edges (exact zeros of eq. 9's d).
    pts = rng.uniform(-1.5, 13.5, (3000, 2))
    on_edge = np.zeros(len(pts), bool)
    on_edge[::7] = on_edge[1::7] = True
    pts[::7, 0] = np.round(pts[::7, 0])
    pts[1::7, 1] = np.round(pts[1::7, 1])
    for border in (True, False):
        checker = GridChecker(grid, border_is_obstacle=border)
        for radius in (0.5, 0.95):
            ref = force_terms(pts, pts, checker, alpha=0.0, beta=0.0, gamma=0.6, radius=radius,
                              fix_endpoints=False, repulsion="nearest")
            out = np.empty_like(pts)
            worst = _rk4_force(pts, pts, out, checker.padded_occupancy(), border, 0.0, 0.0, 0.6,
                               radius, np.full(len(pts), 0.05), False, False)
            d = ref["distance"]
            np.testing.assert_allclose(np.hypot(*out.T), np.hypot(*ref["repel"].T), rtol=1e-12)
            # Same nearest obstacle point (outside) / way out (inside), except that inside an
            # obstacle, on a cell edge, two ways out can tie (the two may pick either).
            same = ~(on_edge & (d == 0))
            np.testing.assert_allclose(out[same], ref["repel"][same], rtol=1e-12, atol=1e-9)
            inside = d == 0
            depth = -checker.field.signed_distance(pts[inside])[0]
            exit_point = pts[inside] + depth[:, None] * out[inside] / np.hypot(*out[inside].T)[
                :, None].clip(1e-300)
            assert _on_free_square(exit_point, grid, border).all()
            de = np.maximum(d[d < radius], 0.05)
            expect = 0.6 * np.abs(-3.0 / de**4 + 2.0 / (radius * de**3)).max()
            assert worst == pytest.approx(expect, rel=1e-12)
            assert inside.sum() > 100 and (d < radius).sum() > inside.sum()


@pytest.mark.parametrize("seed", range(18))
def test_compiled_integration_matches_numpy_reference(seed):
    from improved_astar.smoothing.rk4 import (
        RK4Report,
        _integrate_compiled,
        clearance_targets,
        integrate_reference,
    )

    grid, p0, params, border = _random_case(seed)
    checker = GridChecker(grid, border_is_obstacle=border)
    targets = clearance_targets(p0, checker, params)
    # no constraint asked for: none; an explicit one: the projection runs in both loops
    if params.min_clearance == 0:
        assert targets is None
    elif params.min_clearance == 0.3:
        assert targets is not None
    ref, got = RK4Report(), RK4Report()
    a = integrate_reference(p0, checker, params, ref, targets)
    b = _integrate_compiled(p0, checker, params, got, targets)
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-9)
    assert got.iterations == ref.iterations > 0
    assert got.converged == ref.converged
    assert got.final_change == pytest.approx(ref.final_change, rel=1e-9, abs=1e-12)
    assert got.min_step == pytest.approx(ref.min_step, rel=1e-9)
    np.testing.assert_allclose(got.step_history, ref.step_history, rtol=1e-9)
    np.testing.assert_allclose(got.change_history, ref.change_history, rtol=1e-9, atol=1e-12)


def test_smooth_rk4_uses_the_kernel_and_agrees_end_to_end(monkeypatch):
    from improved_astar.smoothing import rk4

    grid, path = detour_world()
    calls = []
    compiled = rk4._integrate_compiled
    monkeypatch.setattr(rk4, "_integrate_compiled", lambda *a: calls.append(1) or compiled(*a))
    fast, rep_fast = smooth_rk4(path, grid)
    assert calls  # a grid's repulsion with r <= 1 runs compiled
    smooth_rk4(path, grid, radius=1.5)
    assert len(calls) == 1  # the 3 x 3 rule needs r <= 1
    assert GridChecker(grid).repulsion_grid is not None

    class OwnRepulsion(GridChecker):  # a checker that is not the grid's field: numpy
        def repulsion(self, points, radius):
            return super().repulsion(points, radius)

    assert OwnRepulsion(grid).repulsion_grid is None
    slow, rep_slow = smooth_rk4(path, OwnRepulsion(grid))
    assert len(calls) == 1
    np.testing.assert_allclose(fast, slow, atol=1e-9)
    assert rep_fast.iterations == rep_slow.iterations and rep_fast.valid and rep_slow.valid


# -- bad input ----------------------------------------------------------------------------------
def test_bad_paths():
    grid = empty_grid(10)
    with pytest.raises(ValueError, match="no points"):
        smooth_rk4(np.zeros((0, 2)), grid)
    with pytest.raises(ValueError, match="shape"):
        smooth_rk4(np.zeros((4, 3)), grid)
    with pytest.raises(ValueError, match="NaN"):
        smooth_rk4(np.array([[1.0, 1.0], [np.nan, 2.0], [3.0, 3.0]]), grid)
    # Two points (or three with a duplicate): one segment, returned unchanged.
    two = np.array([[1.5, 1.5], [5.5, 2.5]])
    for p in (two, np.array([two[0], two[0], two[1]])):
        out, rep = smooth_rk4(p, grid)
        np.testing.assert_array_equal(out, p)
        assert rep.passthrough and "fewer than 3" in rep.passthrough
    # Duplicates elsewhere are dropped: same result as without them.
    zig = np.array([[1.5, 1.5], [2.5, 2.5], [3.5, 2.5], [4.5, 3.5], [5.5, 3.5]])
    dup = np.insert(zig, [1, 3, 3], zig[[1, 3, 3]], axis=0)
    np.testing.assert_allclose(smooth_rk4(dup, grid)[0], smooth_rk4(zig, grid)[0])


def test_invalid_input_path():
    occ = np.zeros((10, 10), bool)
    occ[4, 4] = True
    grid = GridMap(occ)
    through = np.array([[1.5, 4.5], [3.5, 4.5], [6.5, 4.5], [8.5, 5.5]])  # crosses (4, 4)
    with pytest.raises(ValueError, match="not collision-free"):
        smooth_rk4(through, grid)
    out, rep = smooth_rk4(through, grid, invalid_input="passthrough")
    np.testing.assert_array_equal(out, through)
    assert rep.passthrough and not rep.valid and not rep.input_valid
    # "smooth": every output segment is valid or an unchanged invalid input segment.
    out, rep = smooth_rk4(through, grid, invalid_input="smooth")
    p0, _ = resample_path(through, 1.0)
    ok = np.array([path_is_free(seg, grid) for seg in zip(out[:-1], out[1:], strict=True)])
    on_input = np.all(out[:-1] == p0[:-1], axis=1) & np.all(out[1:] == p0[1:], axis=1)
    assert np.all(ok | on_input)
    assert rep.input_valid is not True  # checked lazily: False or None (not needed)


def test_a_single_point_passes_through():
    # plan() returns one cell when start == goal; the smoother must take it as it is
    grid = empty_grid(10)
    r = plan(grid, (3, 4), (3, 4))
    assert r.path.tolist() == [[3.5, 4.5]]
    for path in (r.path, np.repeat(r.path, 3, axis=0)):
        out, rep = smooth_rk4(path, grid)
        np.testing.assert_array_equal(out, path)
        assert rep.passthrough == "a single point: nothing to smooth" and rep.valid
    blocked = GridMap(np.ones((2, 2), bool))
    assert not smooth_rk4([[0.5, 0.5]], blocked)[1].valid


def test_paper_preset_is_the_literal_equations():
    # One RK4 step of eq. 6-9, written out here from the paper (nearest obstacle, r = 0.5, h
    # = 1, fixed end points), against smooth_rk4(..., "paper") on a path beside a wall.
    paper = RK4Params.preset("paper")
    assert (paper.alpha, paper.beta, paper.gamma, paper.max_iterations, paper.threshold) == (
        0.1, 0.3, 0.6, 100, 0.01)
    assert (paper.radius, paper.repulsion, paper.min_clearance, paper.step) == (
        0.5, "nearest", 0.0, 1.0)
    occ = np.zeros((10, 10), bool)
    occ[5, :] = True  # a wall y in [5, 6]
    grid = GridMap(occ)
    p0 = np.array([[2.0, 4.0], [3.0, 4.7], [4.0, 4.6], [5.0, 4.0]])

    def literal(p):
        f = np.zeros_like(p)
        for i in (1, 2):
            f[i] = 0.1 * (p0[i] - p[i]) + 0.3 * (p[i - 1] + p[i + 1] - 2 * p[i])
            d = 5.0 - p[i, 1]  # the wall is straight above
            if d < 0.5:
                f[i] += 0.6 * (1 / d - 1 / 0.5) / d**2 * np.array([0.0, -1.0])
        return f

    out, rep = smooth_rk4(p0, grid, "paper", max_iterations=1, spacing=math.inf,
                          min_distance=0.05)
    h = rep.step_history[0]
    assert h < 1.0  # the step control: the repulsion at d = 0.3 is stiff
    k1 = literal(p0)
    k2 = literal(p0 + 0.5 * h * k1)
    k3 = literal(p0 + 0.5 * h * k2)
    k4 = literal(p0 + h * k3)
    np.testing.assert_allclose(out, p0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), atol=1e-12)


def test_sum_repulsion_adds_the_squares_and_cancels_in_a_corridor():
    occ = np.zeros((7, 7), bool)
    occ[2, :] = occ[4, :] = True  # a corridor y in [3, 4]
    grid = GridMap(occ)
    centre = np.array([[3.5, 3.5]])
    both = force_terms(centre, centre, grid, gamma=0.6, radius=0.75, fix_endpoints=False,
                       repulsion="sum")
    np.testing.assert_allclose(both["repel"], 0.0, atol=1e-12)  # the walls cancel
    near = np.array([[3.5, 3.3]])  # 0.3 from the lower wall, 0.7 from the upper one
    f = force_terms(near, near, grid, gamma=0.6, radius=0.75, fix_endpoints=False,
                    repulsion="sum")["repel"]
    mag = lambda d: 0.6 * (1 / d - 1 / 0.75) / d**2  # noqa: E731
    # below: the square under the point (0.3) and its two neighbours (corner distance
    # sqrt(0.5^2 + 0.3^2) = 0.583); above: one square at 0.7 and two at 0.86 > r.
    dc = math.hypot(0.5, 0.3)
    expect_y = mag(0.3) + 2 * mag(dc) * 0.3 / dc - mag(0.7)
    np.testing.assert_allclose(f, [[0.0, expect_y]], rtol=1e-12, atol=1e-12)
    nearest = force_terms(near, near, grid, gamma=0.6, radius=0.75, fix_endpoints=False,
                          repulsion="nearest")["repel"]
    np.testing.assert_allclose(nearest, [[0.0, mag(0.3)]], rtol=1e-12)


def test_every_name_of_the_smoother_stays_importable_from_rk4():
    # The parameters, the report, the clearance constraint and the repair have modules of
    # their own; what was importable from rk4 before still is, and is the same object.
    from improved_astar.smoothing import clearance, repair, rk4, rk4_params, rk4_report

    homes = {rk4_params: ("MAX_ITERATIONS", "MAX_PATH_POINTS", "PARAMETER_RANGES", "PRESETS",
                          "RK4Params", "Repulsion", "as_params"),
             rk4_report: ("RK4Report",),
             clearance: ("PROJECTION_SWEEPS", "clearance_targets", "repulsion_floors")}
    for home, names in homes.items():
        for name in names:
            assert getattr(rk4, name) is getattr(home, name), name
    assert set(rk4.__all__) >= {n for names in homes.values() for n in names} - {
        "repulsion_floors"}  # not in __all__ before either
    assert rk4.repair_path is repair.repair_path
