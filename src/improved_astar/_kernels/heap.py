"""Binary heaps for the kernels' open lists.

Three layouts. The *tied* heap is one ``(capacity, 3)`` float64 array of rows
``(key, tie, value)`` ordered by ``(key, tie)`` lexicographically: an entry is one cache line,
and node ids are exact as floats below 2**53. The *keyed* heap has ``(key, value)`` rows, 16
bytes an entry and one comparison per level (the jump point search's open list, which breaks
ties on its fast stack instead). The *split* heap keeps float64 keys and int64 payloads in
two arrays ordered by ``(key, payload)``: 16 bytes an entry with a tie-break, the payload
packing what the caller needs (paper mode: its insertion number above bit 32, the node
below). Duplicates are pushed instead of decreasing keys; callers skip stale entries when
they pop them. A growing push returns the (possibly new) array; ``push_in`` never grows, for
heaps sized in advance (the split heap is always sized in advance).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def grow(h):
    out = np.empty((2 * h.shape[0] + 16, 3), np.float64)
    out[: h.shape[0]] = h
    return out


@njit(cache=True, inline="always")
def less(k1, t1, k2, t2):
    # (key, tie) lexicographic, written with & and | so it compiles to selects, not branches
    return (k1 < k2) | ((k1 == k2) & (t1 < t2))


@njit(cache=True, inline="always")
def sift_up(h, i, key, tie, val):
    """Place entry (key, tie, val) at hole i or above it, moving larger parents down."""
    while i > 0:
        p = (i - 1) >> 1
        if less(key, tie, h[p, 0], h[p, 1]):
            h[i, 0] = h[p, 0]
            h[i, 1] = h[p, 1]
            h[i, 2] = h[p, 2]
            i = p
        else:
            break
    h[i, 0] = key
    h[i, 1] = tie
    h[i, 2] = val


@njit(cache=True, inline="always")
def push_in(h, n, key, tie, val):
    """Push into a heap with room for it (no growth, so the array is never reassigned)."""
    sift_up(h, n, key, tie, val)
    return n + 1


@njit(cache=True, inline="always")
def push(h, n, key, tie, val):
    """Push, growing the heap when full; returns ``(heap, new size)``."""
    if n == h.shape[0]:
        h = grow(h)
    return h, push_in(h, n, key, tie, val)


@njit(cache=True, inline="always")
def pop(h, n):
    """Remove the top entry; returns (value, key, tie, new size). Requires n > 0.

    Bottom-up deletion (Wegener): the hole goes down to a leaf along the smaller children
    (one comparison per level), then the last entry sifts up from there - it belongs near
    the bottom, so that is short. About a third faster than the textbook sift-down here.
    """
    key = h[0, 0]
    tie = h[0, 1]
    val = np.int64(h[0, 2])
    n -= 1
    if n > 0:
        lk = h[n, 0]
        lt = h[n, 1]
        lv = h[n, 2]
        i = 0
        while True:
            c = 2 * i + 1
            if c + 1 < n:
                c += less(h[c + 1, 0], h[c + 1, 1], h[c, 0], h[c, 1])
            elif c >= n:
                break
            h[i, 0] = h[c, 0]
            h[i, 1] = h[c, 1]
            h[i, 2] = h[c, 2]
            i = c
        sift_up(h, i, lk, lt, lv)
    return val, key, tie, n


@njit(cache=True)
def heap_push(h, n, key, tie, val):
    """Python-callable push (setup code only; kernels use the inlined one)."""
    return push(h, n, key, tie, val)


def new_heap(capacity: int = 1024) -> np.ndarray:
    return np.empty((capacity, 3), np.float64)


# -- keyed heap -----------------------------------------------------------------------------
@njit(cache=True)
def grow_keyed(h):
    out = np.empty((2 * h.shape[0] + 16, 2), np.float64)
    out[: h.shape[0]] = h
    return out


@njit(cache=True, inline="always")
def sift_up_keyed(h, i, key, val):
    while i > 0:
        p = (i - 1) >> 1
        if key < h[p, 0]:
            h[i, 0] = h[p, 0]
            h[i, 1] = h[p, 1]
            i = p
        else:
            break
    h[i, 0] = key
    h[i, 1] = val


@njit(cache=True, inline="always")
def push_keyed(h, n, key, val):
    if n == h.shape[0]:
        h = grow_keyed(h)
    sift_up_keyed(h, n, key, val)
    return h, n + 1


@njit(cache=True, inline="always")
def push_keyed_in(h, n, key, val):
    """Push into a keyed heap with room for it (the array is never reassigned: each
    reassignment costs numba a reference count update)."""
    sift_up_keyed(h, n, key, val)
    return n + 1


@njit(cache=True, inline="always")
def pop_keyed(h, n):
    """Remove the top entry; returns (value, key, new size). Bottom-up deletion as pop."""
    key = h[0, 0]
    val = np.int64(h[0, 1])
    n -= 1
    if n > 0:
        lk = h[n, 0]
        lv = h[n, 1]
        i = 0
        while True:
            c = 2 * i + 1
            if c + 1 < n:
                c += h[c + 1, 0] < h[c, 0]
            elif c >= n:
                break
            h[i, 0] = h[c, 0]
            h[i, 1] = h[c, 1]
            i = c
        sift_up_keyed(h, i, lk, lv)
    return val, key, n


# -- split heap -------------------------------------------------------------------------------
PAYLOAD_SHIFT = 32  # paper mode's payload: insertion number << 32 | node
NODE_MASK = (1 << PAYLOAD_SHIFT) - 1


@njit(cache=True, inline="always")
def sift_up_split(hk, hp, i, key, pay):
    while i > 0:
        p = (i - 1) >> 1
        if less(key, pay, hk[p], hp[p]):
            hk[i] = hk[p]
            hp[i] = hp[p]
            i = p
        else:
            break
    hk[i] = key
    hp[i] = pay


@njit(cache=True, inline="always")
def push_split(hk, hp, n, key, pay):
    """Push into a split heap with room for it; returns the new size."""
    sift_up_split(hk, hp, n, key, pay)
    return n + 1


@njit(cache=True, inline="always")
def pop_split(hk, hp, n):
    """Remove the top entry; returns (key, payload, new size). Bottom-up deletion as pop."""
    key = hk[0]
    pay = hp[0]
    n -= 1
    if n > 0:
        lk = hk[n]
        lp = hp[n]
        i = 0
        while True:
            c = 2 * i + 1
            if c + 1 < n:
                c += less(hk[c + 1], hp[c + 1], hk[c], hp[c])
            elif c >= n:
                break
            hk[i] = hk[c]
            hp[i] = hp[c]
            i = c
        sift_up_split(hk, hp, i, lk, lp)
    return key, pay, n


@njit(cache=True)
def compact_split(hk, hp, n, stamp):
    """Drop the stale entries of paper mode's split heap (an insertion number that is not
    its node's stamp) and restore the heap order; returns the new size. (key, payload) is a
    strict total order, so the pops that follow are the same as without compaction."""
    m = 0
    for i in range(n):
        if (hp[i] >> PAYLOAD_SHIFT) == stamp[hp[i] & NODE_MASK]:
            hk[m] = hk[i]
            hp[m] = hp[i]
            m += 1
    k = 0
    for i in range(m):  # re-insert in place: entry i sifts up within the first i + 1 entries
        k = push_split(hk, hp, k, hk[i], hp[i])
    return m
