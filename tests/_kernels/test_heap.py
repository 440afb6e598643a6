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
def _split_sort(keys, payloads):
    hk = np.empty(keys.shape[0], np.float64)
    hp = np.empty(keys.shape[0], np.int64)
    n = 0
    for i in range(keys.shape[0]):
        n = H.push_split(hk, hp, n, keys[i], payloads[i])
    out = np.empty(keys.shape[0], np.int64)
    for i in range(keys.shape[0]):
        _, pay, n = H.pop_split(hk, hp, n)
        out[i] = pay
    return out


def test_split_heap_pops_in_key_then_payload_order():
    rng = np.random.default_rng(5)
    for size in (1, 2, 3, 17, 2000):
        keys = rng.integers(0, 30, size).astype(float)  # many equal keys: the payload decides
        payloads = rng.permutation(size).astype(np.int64) << H.PAYLOAD_SHIFT
        order = sorted(range(size), key=lambda i: (keys[i], payloads[i]))
        assert list(_split_sort(keys, payloads)) == [payloads[i] for i in order]


@njit
def _compact_then_pop(keys, nodes, state):
    """Paper-mode bookkeeping: each push stamps its node with its insertion number, closing a
    node sets its stamp to -1; compact, pop all (the insertion numbers, in pop order)."""
    hk = np.empty(keys.shape[0] + 16, np.float64)
    hp = np.empty(keys.shape[0] + 16, np.int64)
    stamp = np.full(state.shape[0], -1, np.int32)
    n = 0
    for i in range(keys.shape[0]):
        stamp[nodes[i]] = i
        n = H.push_split(hk, hp, n, keys[i], (np.int64(i) << H.PAYLOAD_SHIFT) | nodes[i])
    for v in range(state.shape[0]):
        if state[v] == CLOSED:
            stamp[v] = -1
    n = H.compact_split(hk, hp, n, stamp)
    out = np.empty(n, np.int64)
    for i in range(n):
        _, pay, n = H.pop_split(hk, hp, n)
        out[i] = pay >> H.PAYLOAD_SHIFT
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
