"""The heading lattice's layout, shared by its search (:mod:`.lattice`) and the lazy
validity protocol (:mod:`.lattice_lazy`): the codes of states, entries and statuses, the
counters by name, the three named tuples the kernels take, and the helpers both read entries
and arcs with. See :mod:`.lattice` for what a state is.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

# lattice run status (ABORTED: the validity checker failed; the state it was checking for
# goes back, unexpanded, as the next pop)
RUNNING, FOUND, FAILED, ABORTED = 0, 1, 2, 3
# backward distance status (or ABORTED)
KNOWN, OUT_OF_BUDGET = 0, 1
# what a lazy search finds of a popped state (or ABORTED)
VALID, BAD_STATE, BAD_TURN = 0, 4, 5
# layer and free_any entries; CHECKER_FAILED: what the validity callback returns when the
# validity function raised (the caller re-raises it)
BLOCKED, FREE, UNKNOWN, CHECKER_FAILED = 0, 1, 2, 3
# parent codes (see the docstring of .lattice)
FROM_START = 62
IS_START = 63
# State.counters, by name
HEAP_SIZE = 0  # entries of the open list
BACKWARD_HEAP_SIZE = 1  # entries of the backward search's open list
EXPANSIONS = 2  # lattice states closed
BACKWARD_EXPANSIONS = 3  # cells closed by the backward search
GOAL_STATE = 4  # the goal state reached (-1: none yet)
BEST_STATE = 5  # the closed state nearest the goal (octile), for approximate solutions
STACK_SIZE = 6  # entries of the fast stack
N_COUNTERS = 7


class Moves(NamedTuple):
    """The lattice's moves: ``offs`` (M,) flat offsets; ``dx``, ``dy`` (M,); ``length`` (M,);
    ``sweep`` (M, 2) flat offsets of the cells a move crosses besides its ends, ``sweep_n``
    (M,) how many; ``turn`` (M + 1, M) turn cost of heading a -> move j (row M: no heading);
    ``turn_lb`` (M + 1, 2M) the turn lower bound per sector; ``dominance`` (M + 1, M + 1)
    (:func:`dominance`); ``shift`` = log2(M)."""

    offs: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    length: np.ndarray
    sweep: np.ndarray
    sweep_n: np.ndarray
    turn: np.ndarray
    turn_lb: np.ndarray
    dominance: np.ndarray
    shift: int


class World(NamedTuple):
    """``layers`` (L, n) uint8 validity (L = 1, or M per-heading layers when
    ``per_heading``); ``free_any`` (n,) free in some layer; ``wp`` the padded row width;
    ``goal_mask`` (n,); ``goal_x``, ``goal_y`` the first goal (padded coordinates);
    ``use_turn_lb``: add the turn lower bound (single goal only); ``target_x``, ``target_y``:
    where the backward search aims (the first start); ``lazy``: some entries may be UNKNOWN;
    ``weight``: the heuristic's factor (1: A*; epsilon > 1: weighted A*, J at most epsilon
    times the optimum); ``removals``: ``entry_blocked`` and ``rot_blocked`` may hold removed
    motions (a lazy
    search makes its own; without either, the search does not read them);
    ``exact_distances``: the heuristic's distance part is the backward search's exact
    obstacle-aware distance, else the distance to ``goal_box`` (4,), the padded
    ``(x0, y0, x1, y1)`` bounding box of the goal cells (no validity needed);
    ``entry_blocked`` (n * M,) and ``rot_blocked`` (n * M,) uint8, the removed motions;
    ``checker``: in a lazy search, the address of the validity callback
    ``int64 (int64 layer, int64 x, int64 y)`` (unpadded cell; returns FREE, BLOCKED or
    CHECKER_FAILED), else 0 (see :mod:`.lattice_lazy`)."""

    layers: np.ndarray
    free_any: np.ndarray
    wp: int
    per_heading: bool
    goal_mask: np.ndarray
    goal_x: int
    goal_y: int
    use_turn_lb: bool
    target_x: int
    target_y: int
    lazy: bool
    weight: float
    removals: bool
    exact_distances: bool
    goal_box: np.ndarray
    entry_blocked: np.ndarray
    rot_blocked: np.ndarray
    checker: int


class State(NamedTuple):
    """The search's mutable arrays: ``st`` (n * M,) status and parent byte; ``g`` (n * M,)
    costs; ``vdone`` (n,) set when the start without heading at a cell is expanded;
    ``bstate``, ``bg`` (n,) the backward search's status and distances; ``counters``
    (:data:`N_COUNTERS`,) int64 by the names above; ``f_last`` (1,) the f last popped;
    ``best_dist`` (1,) octile distance from the best state's cell to the goal."""

    st: np.ndarray
    g: np.ndarray
    vdone: np.ndarray
    bstate: np.ndarray
    bg: np.ndarray
    counters: np.ndarray
    f_last: np.ndarray
    best_dist: np.ndarray


@njit(cache=True, inline="always")
def arc(a, j, m_count):
    """The rotation in place from heading a to j along the shorter arc (a reversal turns
    counter-clockwise): ``(steps, +1 or -1)``."""
    steps = (j - a) % m_count
    if 2 * steps > m_count:
        return m_count - steps, -1
    return steps, 1
