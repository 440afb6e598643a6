"""The scratch pools: one set kept, large enough sets reused, concurrent takes never share."""

from __future__ import annotations

import numpy as np

from improved_astar.search.scratch import ScratchPool, release_scratch


def test_pool_reuses_a_large_enough_set_and_never_hands_one_set_out_twice():
    made = []

    def make(n):
        made.append(n)
        return (np.empty(n, np.uint8),)

    pool = ScratchPool(make)
    a = pool.take(100)
    b = pool.take(50)  # taken while a is out: a set of its own
    assert made == [100, 50] and a[0] is not b[0]
    pool.give(a)
    pool.give(b)  # one set is kept: the first given back
    assert len(pool.kept) == 1 and pool.kept[0][0] is a[0]
    assert pool.take(80)[0] is a[0] and made == [100, 50]  # large enough: reused
    pool.give(a)
    c = pool.take(200)  # too small: a new one, which is kept once given back
    assert made == [100, 50, 200]
    pool.give(c)
    assert pool.kept[0][0] is c[0]
    release_scratch()
    assert pool.kept == []
