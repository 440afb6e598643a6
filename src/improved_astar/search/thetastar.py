"""Theta* (Nash, Daniel, Koenig and Felner 2007): A* whose parent may be any earlier cell in
line of sight, so paths are not restricted to the 8 grid directions (not optimal for
any-angle paths in general). Line of sight crosses only free cells, and through a grid corner
the two cells touching it must be free unless corners may be cut (the diagonal rule)."""

from __future__ import annotations

import numpy as np

from .._kernels.thetastar import theta_star as _theta_star_kernel

__all__ = ["theta_star"]


def theta_star(free: np.ndarray, row_width: int, start: int, goal: int, *,
               corner_cutting: bool):
    """Theta* on the padded flat grid over cell centres, Euclidean distances. Returns
    ``(waypoint_flat_indices, length, expansions)``: consecutive waypoints are in line of
    sight, not necessarily adjacent."""
    return _theta_star_kernel(free, row_width, start, goal, corner_cutting)
