"""The lazy validity protocol of the lattice search: how a search with UNKNOWN entries finds
them out, and how it checks a state when it pops it (see :mod:`.lattice`).

An UNKNOWN entry is found out when the search first reads it, by calling the validity
callback whose address is ``World.checker`` (a C function
``int64 (int64 layer, int64 x, int64 y)`` over unpadded cells, made by
:mod:`improved_astar.search.lattice` around the caller's Python function): FREE, BLOCKED,
or CHECKER_FAILED when that function raised (nothing is recorded; the run returns ABORTED
with the state it was checking put back, and the caller re-raises). The kernel asks for
exactly the entries it reads, in the order it reads them, and stops at the first that
decides (no entry is asked ahead of need: a call from here costs what a call from Python
does, and a round trip out of the kernel and back cost ~20 us, ``docs/PERFORMANCE.md``).

:func:`verify` checks a popped state; :func:`reparent` finds the next best parent after a
blocked rotation; :func:`backward_settle` finds out what the backward distance search's
expansion of a cell reads.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from .grid import CLOSED, INF, PAD
from .lattice_layout import (
    ABORTED,
    BAD_STATE,
    BAD_TURN,
    BLOCKED,
    CHECKER_FAILED,
    FREE,
    FROM_START,
    IS_START,
    UNKNOWN,
    VALID,
    arc,
)


@intrinsic
def _call_checker(typingctx, address, layer, x, y):
    """Call the C function ``int64 (int64, int64, int64)`` at ``address``."""
    sig = types.int64(types.int64, types.int64, types.int64, types.int64)

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        function = builder.inttoptr(args[0], ir.FunctionType(i64, [i64, i64, i64]).as_pointer())
        return builder.call(function, list(args[1:]))

    return sig, codegen


@njit(cache=True)
def entry(layers, checker, wp, layer, cell):
    """Layer entry ``(layer, padded flat cell)`` of ``layers`` (``World.layers``), found out
    through ``checker`` (``World.checker``; ``wp`` the padded row width) and recorded when
    UNKNOWN: FREE, BLOCKED or CHECKER_FAILED. (The arrays it needs, not the named tuples:
    numba counts a reference to every array of a tuple passed to a function.)"""
    v = layers[layer, cell]
    if v != UNKNOWN:
        return np.int64(v)
    answer = _call_checker(checker, layer, cell % wp - PAD, cell // wp - PAD)
    if answer == FREE or answer == BLOCKED:
        layers[layer, cell] = answer
        return answer
    return np.int64(CHECKER_FAILED)


@njit(cache=True)
def free_any_known(world, u):
    """``free_any[u]`` (free in some layer), decided when unknown: FREE as soon as one layer
    is known free, else asking layer by layer (the first free one decides: as few entries as
    possible); BLOCKED when all are; CHECKER_FAILED."""
    known = world.free_any[u]
    if known != UNKNOWN:
        return np.int64(known)
    layers = world.layers
    for layer in range(layers.shape[0]):
        if layers[layer, u] == FREE:
            world.free_any[u] = FREE
            return np.int64(FREE)
    for layer in range(layers.shape[0]):
        v = entry(layers, world.checker, world.wp, layer, u)
        if v == FREE:
            world.free_any[u] = FREE
            return v
        if v == CHECKER_FAILED:
            return v
    world.free_any[u] = BLOCKED
    return np.int64(BLOCKED)


@njit(cache=True)
def backward_settle(v, world, moves, state):
    """Decide the ``free_any`` entries the backward expansion of cell v reads (each
    predecessor not closed, and its swept cells while they are free); False when the checker
    failed."""
    offs, sweep, sweep_n = moves.offs, moves.sweep, moves.sweep_n
    for m in range(offs.shape[0]):
        u = v - offs[m]
        if state.bstate[u] == CLOSED:
            continue
        known = free_any_known(world, u)
        if known == CHECKER_FAILED:
            return False
        if known == BLOCKED:
            continue
        for q in range(sweep_n[m]):
            known = free_any_known(world, u + sweep[m, q])
            if known == CHECKER_FAILED:
                return False
            if known == BLOCKED:
                break
    return True


@njit(cache=True)
def verify(t, code, layers, rot_blocked, checker, wp, per_heading, offs, sweep, sweep_n,
           shift):
    """A lazy search checks a state when it is popped, not when it is pushed (Lazy A*: only
    the states it expands cost validity). State t = (cell u, heading j), entered from cell
    c = u - move j, needs its target entry, the move's swept cells and, in per-heading
    layers, the rotation in place at c from its parent's heading to j, asked for in that
    order up to the first blocked one. Returns VALID, BAD_STATE (the target or swept cells
    are blocked: no parent can enter t), BAD_TURN (the parent's rotation is blocked; another
    parent may do) or ABORTED (the checker failed). ``code`` is t's parent code; the rest
    are the fields of ``World`` and ``Moves`` of those names (see :func:`entry` for why not
    the tuples)."""
    m_count = offs.shape[0]
    j = t & (m_count - 1)
    u = t >> shift
    c = u - offs[j]
    layer = j if per_heading else 0
    v = entry(layers, checker, wp, layer, u)
    if v != FREE:
        return BAD_STATE if v == BLOCKED else ABORTED
    for q in range(sweep_n[j]):
        v = entry(layers, checker, wp, layer, c + sweep[j, q])
        if v != FREE:
            return BAD_STATE if v == BLOCKED else ABORTED
    if per_heading and code != IS_START:
        if code == FROM_START:  # a start without heading: its cell with heading j
            steps, step, h_i = 1, 1, (j - 1) % m_count
        else:
            steps, step = arc(code, j, m_count)
            h_i = code
        for _ in range(steps):
            unit = h_i if step == 1 else (h_i - 1) % m_count
            h_i = (h_i + step) % m_count
            if code != FROM_START and rot_blocked[(c << shift) + unit] != 0:
                return BAD_TURN
            v = entry(layers, checker, wp, h_i, c)
            if v != FREE:
                return BAD_TURN if v == BLOCKED else ABORTED
    return VALID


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
