"""The heading lattice's layout, shared by its search (:mod:`.lattice`) and the lazy
validity protocol (:mod:`.lattice_lazy`): the codes of states, entries and statuses, the
counters by name, the three named tuples the kernels take, and the helpers both read entries
and arcs with. See :mod:`.lattice` for what a state is.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

# lattice run status
RUNNING, FOUND, FAILED, NEED = 0, 1, 2, 3
# backward distance status (or NEED)
KNOWN, OUT_OF_BUDGET = 0, 1
# what a lazy search finds of a popped state (or NEED)
VALID, BAD_STATE, BAD_TURN = 0, 4, 5
# layer and free_any entries
BLOCKED, FREE, UNKNOWN = 0, 1, 2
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
N_REQUESTS = 7  # entries of World.requests the last NEED asks for
N_COUNTERS = 8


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
    ``requests`` (K, 2) int64, rows ``(layer, cell)`` (layer -1: ``free_any``)."""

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
    requests: np.ndarray


class State(NamedTuple):
    """The search's mutable arrays: ``st`` (n * M,) status and parent byte; ``g`` (n * M,)
    costs; ``vdone`` (n,) set when the start without heading at a cell is expanded;
    ``bstate``, ``bg`` (n,) the backward search's status and distances; ``counters``
    (:data:`N_COUNTERS`,) int64 by the names above; ``f_last`` (1,) the f last popped;
    ``best_dist`` (1,) octile distance from the best state's cell to the goal; ``ahead``
    (n * M,) in a lazy search (else (0,)): what :func:`.lattice_lazy.ask_ahead` has already
    asked for a state (:data:`AHEAD_VERIFIED`, :data:`AHEAD_SUCCESSORS` bits), so that each
    round trip scans only the states it has not seen."""

    st: np.ndarray
    g: np.ndarray
    vdone: np.ndarray
    bstate: np.ndarray
    bg: np.ndarray
    counters: np.ndarray
    f_last: np.ndarray
    best_dist: np.ndarray
    ahead: np.ndarray


AHEAD_VERIFIED, AHEAD_SUCCESSORS = 1, 2  # bits of State.ahead


@njit(cache=True, inline="always")
def ask(world, counters, layer, cell):
    """Request entry ``(layer, cell)`` (layer -1: ``free_any``), while the buffer has room."""
    n = counters[N_REQUESTS]
    if n < world.requests.shape[0]:
        world.requests[n, 0] = layer
        world.requests[n, 1] = cell
        counters[N_REQUESTS] = n + 1


@njit(cache=True, inline="always")
def free_any_entry(world, u):
    """``free_any[u]`` from what the layers say (FREE as soon as one layer is, BLOCKED when all
    are), recorded once decided; UNKNOWN otherwise."""
    known = world.free_any[u]
    if known != UNKNOWN:
        return known
    layers = world.layers
    unknown = False
    for layer in range(layers.shape[0]):
        v = layers[layer, u]
        if v == FREE:
            world.free_any[u] = FREE
            return FREE
        if v == UNKNOWN:
            unknown = True
    if unknown:
        return UNKNOWN
    world.free_any[u] = BLOCKED
    return BLOCKED


@njit(cache=True, inline="always")
def arc(a, j, m_count):
    """The rotation in place from heading a to j along the shorter arc (a reversal turns
    counter-clockwise): ``(steps, +1 or -1)``."""
    steps = (j - a) % m_count
    if 2 * steps > m_count:
        return m_count - steps, -1
    return steps, 1
