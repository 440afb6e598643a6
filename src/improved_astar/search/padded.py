"""The kernels' view of a :class:`~improved_astar.maps.GridMap`: its free mask padded with a
blocked border of ``PAD`` cells and flattened (the layout of :mod:`improved_astar._kernels`),
and conversions between cells ``(x, y)`` and flat indices."""

from __future__ import annotations

import weakref

import numpy as np

from .._kernels.grid import PAD
from ..maps import GridMap

__all__ = ["PAD", "cells_of", "flat_index", "padded_free"]

_PADDED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def padded_free(grid: GridMap) -> np.ndarray:
    """The grid's free mask as padded uint8 ``(H + 2P, W + 2P)``, cached per map (read-only)."""
    cached = _PADDED.get(grid)
    if cached is None:
        cached = np.pad(grid.free.astype(np.uint8), PAD, constant_values=0)
        cached.setflags(write=False)
        _PADDED[grid] = cached
    return cached


def flat_index(x: int, y: int, row_width: int) -> int:
    """Flat index of map cell ``(x, y)`` in a padded grid of ``row_width`` columns."""
    return (y + PAD) * row_width + x + PAD


def cells_of(index: np.ndarray, row_width: int) -> np.ndarray:
    """Map cells ``(N, 2)`` int64 ``(x, y)`` of padded flat indices ``(N,)``."""
    index = np.asarray(index, np.int64)
    return np.stack([index % row_width - PAD, index // row_width - PAD], axis=1).astype(np.int64)
