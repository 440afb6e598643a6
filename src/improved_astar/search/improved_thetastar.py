"""Improved Theta*: Theta* (Nash et al. 2007) with the paper's angle-change penalty
(eq. 3-5) at every vertex of its any-angle path.

The objective is exact mode's, over any-angle headings::

    J = length + k * sum over the path's vertices of (angleCost(cos theta) - angleCost(1))

with theta the real heading change between the two segments meeting at a vertex (eq. 4 for
those segments, eq. 5 shifted so that going straight on costs 0,
:func:`~.costs.shifted_angle_cost`; the start and the goal have no turn). What is exact and
what is not:

* **exact**: the cost of the returned path *is* its J (the penalty is computed from the real
  segment directions, not from a discretisation), every segment is in line of sight (it
  crosses free cells only, and a grid corner only when both cells touching it are free unless
  corners may be cut), and with ``k = 0`` the search *is* Theta*, step for step (the same
  path and length);
* **heuristic**: which paths the search sees. Theta* is not optimal for any-angle paths, and
  a path-dependent penalty makes its one-parent-per-state rule lossier: a state is a cell and
  a bin of the heading it is entered with (:data:`HEADING_BINS` bins of 45 degrees, so a cell
  keeps one alternative per rough direction), and within a bin the cheaper g wins even when
  its exact heading makes the next turn dearer. A successor's parent is the cheapest of the
  expanded state (Theta*'s path 1) and its ancestors up the chain while in line of sight
  (Theta*'s path 2 goes one level up): with k > 0 a vertex's turn depends on its own parent,
  so cutting a vertex out can pay at any depth, and one sharper turn can cost more than the
  two it replaces. The Euclidean distance to the goal is the heuristic (admissible: the
  penalty is >= 0).
* **k = 0 is Theta***: the heading then changes nothing, so a cell's bins are one state, and
  the parent rule is Theta*'s (its path 2 is never longer than path 1). Walking the chain at
  k = 0 too would shorten paths (on 100 random 20 x 20 maps per density: -0.5 % / -0.3 %
  length and -7.7 % / -6.9 % direction changes against Theta* at 20 % / 30 % obstacles, with
  8 bins); that part of what improved Theta* gains at k > 0 is the deeper parent rule, not
  the penalty (README, "Improved Theta*").

What the penalty can and cannot buy: eq. 5 shifted grows like theta^2 / e for small turns
(2 e^(-cos t) - 2/e), so one bend of angle theta split into n bends costs about 1/n as much.
The penalty therefore discourages *sharp* turns, not *many* turns, and an any-angle path can
always split a bend. On grids the lattice's 45-degree steps prevent this; here they do not
(measured in the README's section on this method).
"""

from __future__ import annotations

import numpy as np

from .._kernels.improved_thetastar import improved_theta_star as _kernel

__all__ = ["HEADING_BINS", "improved_theta_star"]

#: Heading bins of a state for k > 0 (8 bins of 45 degrees, each centred on a grid move).
#: Measured on 100 random 20 x 20 maps per density (k = 0.5-2, against Theta*): 1 bin (a cell
#: alone) -13.6 to -10.9 % direction changes at 20 % obstacles and -8.4 to -2.9 % at 30 %,
#: 8 bins -16.3 to -12.8 % and -8.2 to -3.0 %, for 0.1-0.4 % less length than 1 bin; 16 bins
#: -17.1 to -14.7 % and -8.6 to -5.7 %, at twice the states (272 bytes a cell, 8 bins 136).
HEADING_BINS = 8


def improved_theta_star(free: np.ndarray, row_width: int, start: int, goal: int, *,
                        corner_cutting: bool, k: float):
    """Improved Theta* on the padded flat grid over cell centres.

    Parameters
    ----------
    free : ndarray, shape (P,), uint8
        The padded, flattened free mask (:func:`~improved_astar.search.padded.padded_free`).
    row_width : int
        Columns of the padded grid.
    start, goal : int
        Flat indices of free cells.
    corner_cutting : bool
        Whether a segment may pass through a grid corner between two blocked cells.
    k : float
        The penalty scale (checked by the caller, in ``[0, MAX_K]``).

    Returns
    -------
    tuple
        ``(waypoint_flat_indices (N,), J, expansions)``; consecutive waypoints are in line of
        sight, not necessarily adjacent; ``(empty, inf, expansions)`` without a path.
    """
    bins = HEADING_BINS if k > 0 else 1
    return _kernel(free, row_width, start, goal, corner_cutting, float(k), bins)
