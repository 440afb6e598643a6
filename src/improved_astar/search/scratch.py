"""Per-cell scratch arrays kept between searches.

Allocating a search's per-cell arrays afresh costs the page faults of first touching them on
every query (about 8 ms of a 1000 x 1000 jump point search, 2-4 % of a paper-mode search). A
:class:`ScratchPool` keeps one set of arrays, the last one used (so the largest grid's once a
smaller grid reuses it); a call takes the set out and puts it back, so concurrent calls never
share arrays (a second caller allocates its own). The kernels that use a pool read nothing
they did not write in the same call. :func:`release_scratch` frees what every pool keeps.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["ScratchPool", "release_scratch"]

_POOLS: list[ScratchPool] = []


class ScratchPool:
    """One kept set of scratch arrays, made by ``make(n)`` for an n-cell grid; the first
    array's length is the number of cells the set serves."""

    def __init__(self, make: Callable[[int], tuple[np.ndarray, ...]]):
        self._make = make
        self.kept: list[tuple[np.ndarray, ...]] = []
        _POOLS.append(self)

    def take(self, n: int) -> tuple[np.ndarray, ...]:
        """A set for n cells: the kept one if it is large enough, else a new one."""
        try:
            arrays = self.kept.pop()  # atomic: a concurrent call gets none
        except IndexError:
            arrays = None
        if arrays is None or arrays[0].shape[0] < n:
            arrays = self._make(n)
        return arrays

    def give(self, arrays: tuple[np.ndarray, ...]) -> None:
        """Keep ``arrays`` for the next call (unless a concurrent call kept its own)."""
        if not self.kept:
            self.kept.append(arrays)


def release_scratch() -> None:
    """Free the scratch arrays every search keeps between calls."""
    for pool in _POOLS:
        pool.kept.clear()
