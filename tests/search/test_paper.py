"""Paper mode equals a plain-Python reading of the paper's eq. 3-5."""

from __future__ import annotations

import numpy as np
import pytest

from improved_astar.search.landmarks import landmarks_for
from improved_astar.search.plan import plan
from tests.reference import (
    K_SWEEP,
    assert_valid_grid_path,
    paper_mode_reference,
    random_free_pair,
    random_grid,
)


# -- paper mode -----------------------------------------------------------------------------------
@pytest.mark.slow
def test_paper_mode_equals_plain_python_reading_of_eq_3_to_5():
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(120):
        grid = random_grid(rng, (4, 13))
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        s, g = pair
        for k in K_SWEEP:
            for heuristic in ("octile", "euclidean", "landmarks"):
                ref, closed = paper_mode_reference(grid.occupancy, s, g, k, heuristic,
                                                   landmarks_for(grid))
                r = plan(grid, s, g, method="improved", mode="paper", k=k, heuristic=heuristic)
                assert r.found == (ref is not None)
                if ref is None:
                    continue
                assert [tuple(c) for c in r.cells] == ref
                assert r.expansions == closed
                assert_valid_grid_path(grid, r.cells, s, g)
                checked += 1
    assert checked > 900


def test_paper_mode_k0_is_basic_astar_length():
    rng = np.random.default_rng(3)
    for _ in range(50):
        grid = random_grid(rng)
        pair = random_free_pair(rng, grid)
        if pair is None:
            continue
        a = plan(grid, *pair, method="improved", mode="paper", k=0.0)
        b = plan(grid, *pair, method="astar")
        assert a.found == b.found and (not a.found or a.length == pytest.approx(b.length))


def test_paper_mode_reads_nothing_left_in_its_kept_scratch():
    """Paper mode keeps its arrays between calls (search/scratch.py): filled with garbage, a
    big set reused for smaller grids gives the same paths, costs and expansions as a fresh
    one, for both diagonal rules."""
    from improved_astar.search.paper import PAPER_SCRATCH
    from improved_astar.search.scratch import release_scratch

    rng = np.random.default_rng(21)
    problems = []
    while len(problems) < 6:
        grid = random_grid(rng, (8, 40))
        pair = random_free_pair(rng, grid)
        if pair is not None:
            rule = ("no-corner-cutting", "corner-cutting")[len(problems) % 2]
            problems.append((grid, *pair, rule))

    def run_all():
        return [plan(grid, s, g, method="improved", mode="paper", k=2.0, diagonal=d)
                for grid, s, g, d in problems]

    release_scratch()
    first = run_all()
    assert any(r.found for r in first)
    n = 60 * 60
    PAPER_SCRATCH.kept[:] = [(rng.integers(0, 256, n).astype(np.uint8), rng.random(n) - 5.0,
                              rng.integers(-9, 9, n).astype(np.int32), rng.random(n + 16),
                              rng.integers(0, 2**62, n + 16))]
    again = run_all()
    for a, b in zip(first, again):
        assert a.found == b.found and a.expansions == b.expansions
        assert np.array_equal(a.cells, b.cells) and a.length == b.length
    release_scratch()
    assert not PAPER_SCRATCH.kept


def test_paper_mode_refuses_a_grid_its_heap_cannot_index(monkeypatch):
    from improved_astar.errors import ParameterError
    from improved_astar.search import paper

    monkeypatch.setattr(paper, "MAX_PAPER_CELLS", 30)
    from improved_astar.maps import GridMap

    grid = GridMap(np.zeros((4, 4), bool))  # 8 x 8 cells with the border
    with pytest.raises(ParameterError, match="fewer than 30 cells .* has 64"):
        plan(grid, (0, 0), (3, 3), method="improved", mode="paper")
