"""Theta*: any-angle paths through free cells only."""

from __future__ import annotations

import math

import numpy as np

from improved_astar.search.plan import plan
from tests.reference import random_free_pair, random_grid, segment_clear


def test_theta_star_paths_are_any_angle_and_collision_free():
    rng = np.random.default_rng(8)
    checked = 0
    for _ in range(120):
        grid = random_grid(rng, (5, 16), density=0.2)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        s, g = pair
        r = plan(grid, s, g, method="theta*")
        a = plan(grid, s, g, method="astar")
        assert r.found == a.found
        if not r.found:
            continue
        assert tuple(r.cells[0]) == s and tuple(r.cells[-1]) == g
        assert math.dist(s, g) - 1e-9 <= r.length <= a.length + 1e-9
        for p, q in zip(r.path[:-1], r.path[1:]):
            assert segment_clear(grid.occupancy, p, q)
        checked += 1
    assert checked > 80
