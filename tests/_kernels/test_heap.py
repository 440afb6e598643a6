"""The kernels' heaps: pop order, and paper mode's compaction."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from improved_astar._kernels import heap as H
from improved_astar._kernels.grid import CLOSED, OPEN


@njit
def _heap_sort(keys, ties):
    h = np.empty((4, 3), np.float64)  # tiny: the growth path runs too
    n = 0
    for i in range(keys.shape[0]):
        h, n = H.push(h, n, keys[i], ties[i], i)
    out = np.empty(keys.shape[0], np.int64)
    for i in range(keys.shape[0]):
        v, _, _, n = H.pop(h, n)
        out[i] = v
    return out


@pytest.mark.slow
def test_heap_pops_in_key_then_tie_order():
    rng = np.random.default_rng(4)
    for size in (1, 2, 3, 17, 2000):
        keys = rng.integers(0, 30, size).astype(float)  # many equal keys: the tie decides
        ties = rng.permutation(size).astype(float)
        order = _heap_sort(keys, ties)
        assert list(order) == sorted(range(size), key=lambda i: (keys[i], ties[i]))


@njit
def _compact_then_pop(keys, nodes, state):
    """Paper-mode bookkeeping: each push stamps its node with its seq, closing a node sets
    its stamp to -1; compact, pop all."""
    h = np.empty((keys.shape[0] + 16, 3), np.float64)
    stamp = np.full(state.shape[0], -1.0)
    n = 0
    for i in range(keys.shape[0]):
        stamp[nodes[i]] = float(i)
        n = H.push_in(h, n, keys[i], float(i), nodes[i])
    for v in range(state.shape[0]):
        if state[v] == CLOSED:
            stamp[v] = -1.0
    n = H.compact(h, n, stamp)
    out = np.empty(n, np.int64)
    for i in range(n):
        _, _, tie, n = H.pop(h, n)
        out[i] = np.int64(tie)
    return out


def test_paper_heap_compaction_keeps_the_live_entries_in_pop_order():
    rng = np.random.default_rng(8)
    for size in (1, 5, 300, 3000):
        keys = rng.integers(0, 25, size).astype(float)
        nodes = rng.integers(0, max(size // 3, 1), size)
        state = np.where(rng.random(size) < 0.2, CLOSED, OPEN).astype(np.uint8)
        last = {int(v): i for i, v in enumerate(nodes)}  # a node's live entry: its last push
        live = [i for v, i in last.items() if state[v] != CLOSED]
        assert list(_compact_then_pop(keys, nodes, state)) == sorted(live, key=lambda i: (
            keys[i], i))
