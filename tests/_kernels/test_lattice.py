"""The lattice kernel's tables: dominance and the turn lower bound's sector rule."""

from __future__ import annotations

import numpy as np

from improved_astar._kernels import lattice as K
from improved_astar.search.costs import lattice_turn_costs
from improved_astar.search.moves import lattice_moves


def test_dominance_table():
    for headings in (8, 16):
        turn = lattice_turn_costs(lattice_moves(headings), 2.0)
        dom = K.dominance(turn)
        m = headings
        assert np.allclose(np.diag(dom), 0.0)
        # at least the direct turn b -> a, and more where two small turns beat one big one
        assert np.all(dom[:m, :m] >= turn[:m, :m] - 1e-12)
        assert dom[1, 0] > turn[1, 0] + 1.0
        # the no-heading row turns for free, so it dominates every heading at no cost
        assert np.all(dom[m, :m] <= 0.0)


def test_turn_lower_bound_sector_shortcut_equals_generic_rule():
    moves = lattice_moves(8)
    mdx, mdy = np.ascontiguousarray(moves[:, 0]), np.ascontiguousarray(moves[:, 1])
    lb = np.arange(9 * 16, dtype=float).reshape(9, 16)

    def generic(a, dx, dy):
        if dx == 0 and dy == 0:
            return 0.0
        for j in range(8):
            c = mdx[j] * dy - mdy[j] * dx
            if c == 0 and mdx[j] * dx + mdy[j] * dy > 0:
                return lb[a, 2 * j]
            jn = (j + 1) % 8
            if c > 0 and mdx[jn] * dy - mdy[jn] * dx < 0:
                return lb[a, 2 * j + 1]
        raise AssertionError

    for a in range(9):
        for dx in range(-6, 7):
            for dy in range(-6, 7):
                assert K.turn_lower_bound(lb, a, dx, dy, mdx, mdy) == generic(a, dx, dy)
