"""The lazy validity protocol of the lattice search: what a search with UNKNOWN entries
asks for, and how it checks a state when it pops it (see :mod:`.lattice`).

:func:`verify` checks a popped state and requests the entries it needs; :func:`ask_ahead`
adds, in the same round trip, what the next pops and their likely successors will need
(asking changes nothing of the search, it only saves round trips to the checker);
:func:`reparent` finds the next best parent after a blocked rotation; :func:`backward_needs`
requests what the backward distance search reads.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import CLOSED, INF
from .lattice_layout import (
    AHEAD_SUCCESSORS,
    AHEAD_VERIFIED,
    BAD_STATE,
    BAD_TURN,
    BLOCKED,
    FROM_START,
    IS_START,
    NEED,
    UNKNOWN,
    VALID,
    arc,
    ask,
    free_any_entry,
)

_AHEAD = 128  # how many of the next pops a NEED asks for as well
_STRAIGHT = 8  # how many states straight ahead of each of them a NEED asks for as well


@njit(cache=True)
def backward_needs(v, world, moves, state):
    """Request the unknown ``free_any`` entries the backward expansion of cell v reads;
    returns whether it asked for any."""
    offs, sweep, sweep_n = moves.offs, moves.sweep, moves.sweep_n
    counters = state.counters
    asked = False
    for m in range(offs.shape[0]):
        u = v - offs[m]
        if state.bstate[u] == CLOSED:
            continue
        known = free_any_entry(world, u)
        if known == UNKNOWN:
            ask(world, counters, -1, u)
            asked = True
        if known == BLOCKED:
            continue
        for q in range(sweep_n[m]):
            if free_any_entry(world, u + sweep[m, q]) == UNKNOWN:
                ask(world, counters, -1, u + sweep[m, q])
                asked = True
    return asked


@njit(cache=True)
def verify(t, world, moves, state):
    """A lazy search checks a state when it is popped, not when it is pushed (Lazy A*: only
    the states it expands cost validity). State t = (cell u, heading j), entered from cell
    c = u - move j, needs its target entry, the move's swept cells and, in per-heading
    layers, the rotation in place at c from its parent's heading to j. Returns VALID,
    NEED (the unknown entries requested), BAD_STATE (the target or swept cells are blocked:
    no parent can enter t) or BAD_TURN (the parent's rotation is blocked; another parent
    may do)."""
    layers, per_heading = world.layers, world.per_heading
    offs, sweep, sweep_n, shift = moves.offs, moves.sweep, moves.sweep_n, moves.shift
    counters = state.counters
    m_count = offs.shape[0]
    j = t & (m_count - 1)
    u = t >> shift
    c = u - offs[j]
    layer = j if per_heading else 0
    code = np.int64(state.st[t]) >> 2
    need = False
    bad_state = layers[layer, u] == BLOCKED
    if layers[layer, u] == UNKNOWN:
        ask(world, counters, layer, u)
        need = True
    for q in range(sweep_n[j]):
        v = layers[layer, c + sweep[j, q]]
        if v == UNKNOWN:
            ask(world, counters, layer, c + sweep[j, q])
            need = True
        elif v == BLOCKED:
            bad_state = True
    if bad_state:
        return BAD_STATE
    bad_turn = False
    if per_heading and code != IS_START:
        if code == FROM_START:  # a start without heading: its cell with heading j
            steps, step, h_i = 1, 1, (j - 1) % m_count
        else:
            steps, step = arc(code, j, m_count)
            h_i = code
        for _ in range(steps):
            unit = h_i if step == 1 else (h_i - 1) % m_count
            h_i = (h_i + step) % m_count
            v = layers[h_i, c]
            if v == UNKNOWN:
                ask(world, counters, h_i, c)
                need = True
            elif v == BLOCKED or (code != FROM_START
                                  and world.rot_blocked[(c << shift) + unit] != 0):
                bad_turn = True
    if bad_turn:
        return BAD_TURN
    return NEED if need else VALID


@njit(cache=True, inline="always")
def _ask_move(world, counters, layer, c, j, moves):
    """Ask for the unknown entries of move j from cell c (target and swept cells, in
    ``layer``); returns the target cell, or -1 when the move is known to be blocked."""
    layers, sweep = world.layers, moves.sweep
    u = c + moves.offs[j]
    v = layers[layer, u]
    if v == BLOCKED:
        return -1
    if v == UNKNOWN:
        ask(world, counters, layer, u)
    for q in range(moves.sweep_n[j]):
        w = layers[layer, c + sweep[j, q]]
        if w == BLOCKED:
            return -1
        if w == UNKNOWN:
            ask(world, counters, layer, c + sweep[j, q])
    return u


@njit(cache=True)
def _ask_successors(t, world, moves, state):
    """Ask for what the likely next states after state t need: the states straight ahead
    (same heading, up to the first one known blocked) and, per heading, the two that turn
    by one heading (the rotation's entry and the move). Asking changes nothing of the
    search."""
    counters, per_heading = state.counters, world.per_heading
    m_count = moves.offs.shape[0]
    j = t & (m_count - 1)
    u = t >> moves.shift
    layer = j if per_heading else 0
    c = u
    for _ in range(_STRAIGHT):
        c = _ask_move(world, counters, layer, c, j, moves)
        if c < 0:
            break
    for side in (1, m_count - 1):
        j2 = (j + side) & (m_count - 1)
        if per_heading:
            v = world.layers[j2, u]
            if v == BLOCKED:
                continue
            if v == UNKNOWN:
                ask(world, counters, j2, u)
        _ask_move(world, counters, j2 if per_heading else 0, u, j2, moves)


@njit(cache=True)
def ask_ahead(s, world, moves, state, heap, hn, stack, sn):
    """After state s needed entries: also ask for what s's likely successors and the next
    pops will need (the top of the fast stack and their successors, the top rows of the
    heap): one round trip to the validity checker serves several expansions. Each state is
    looked at once (``state.ahead``: its entries are known after this round trip). Asking
    changes nothing of the search."""
    st, g, ahead = state.st, state.g, state.ahead
    if ahead[s] & AHEAD_SUCCESSORS == 0:
        ahead[s] |= AHEAD_VERIFIED | AHEAD_SUCCESSORS
        _ask_successors(s, world, moves, state)
    n_states = st.shape[0]
    for i in range(min(sn, _AHEAD)):
        t = stack[sn - 1 - i]
        if (t < n_states and ahead[t] & AHEAD_SUCCESSORS == 0 and st[t] & 3 != CLOSED
                and np.int64(st[t]) >> 2 != IS_START):
            ahead[t] |= AHEAD_VERIFIED | AHEAD_SUCCESSORS
            verify(t, world, moves, state)
            _ask_successors(t, world, moves, state)
    for r in range(min(hn, _AHEAD)):
        t = np.int64(heap[r, 2])
        if (t < n_states and ahead[t] == 0 and st[t] & 3 != CLOSED
                and abs(heap[r, 1]) == g[t] and np.int64(st[t]) >> 2 != IS_START):
            ahead[t] |= AHEAD_VERIFIED
            verify(t, world, moves, state)


@njit(cache=True)
def reparent(t, world, moves, state):
    """After a blocked rotation: the cheapest parent of t among the closed states of the
    cell behind it whose rotation to t's heading is not known to be blocked, or none (then t
    is left unseen, for a later expansion there to push again). Returns ``(g, code)``, g =
    inf when none."""
    layers = world.layers
    offs, shift, turn, lens = moves.offs, moves.shift, moves.turn, moves.length
    st, g = state.st, state.g
    m_count = offs.shape[0]
    j = t & (m_count - 1)
    c = (t >> shift) - offs[j]
    best = INF
    best_code = -1
    for b in range(m_count):
        p = (c << shift) + b
        if st[p] & 3 != CLOSED or not (g[p] < INF):
            continue
        steps, step = arc(b, j, m_count)
        h_i = b
        ok = True
        for _ in range(steps):
            unit = h_i if step == 1 else (h_i - 1) % m_count
            h_i = (h_i + step) % m_count
            if layers[h_i, c] == BLOCKED or world.rot_blocked[(c << shift) + unit] != 0:
                ok = False
                break
        if ok:
            cost = g[p] + lens[j] + turn[b, j]
            if cost < best:
                best = cost
                best_code = b
    if state.vdone[c] != 0 and layers[j, c] != BLOCKED:  # a start without heading at c
        cost = lens[j] + turn[m_count, j]
        if cost < best:
            best = cost
            best_code = FROM_START
    return best, best_code
