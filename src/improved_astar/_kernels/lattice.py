"""A* over the heading lattice (cell x incoming heading): the improved A*'s exact mode and the
OMPL planner's search, with its resumable backward distance search.

Lattice states: ``s = cell * M + heading`` (M = 8 or 16, a power of two, so ``s >> shift`` and
``s & (M - 1)`` decode it). ``g`` is cell-major: the M costs of a cell share one or two cache
lines. One byte per state (``st``) packs the status (bits 0-1) and the parent code (bits 2-7):
the previous heading p (the parent is state ``(cell - move[heading]) * M + p``),
``FROM_START`` (the previous cell is a start without heading) or ``IS_START`` (the state is a
start with a heading). A start without heading is no state of the array: it enters the open
list as the id ``n_states + cell`` and is expanded with the turn row M (no turn cost).

Validity may be *lazy*: a layer or ``free_any`` entry is FREE (1), BLOCKED (0) or UNKNOWN
(2). A lazy search pushes successors whose entries are not known to be blocked and checks a
state when it pops it (Lazy A*; :func:`_verify`): the entries it needs and does not know are
written to ``requests`` and the run returns NEED with the state put back, unexpanded, as the
next pop; the caller finds them out (through OMPL's validity checker) and runs again. A
state found blocked is dropped; one whose parent cannot rotate to it gets the next best
parent. The backward search asks for the ``free_any`` entries of the cells it expands the
same way. The optimal cost is the same as with every entry known in advance.
``entry_blocked[t]`` (a lattice state t that may not be entered by its translation) and
``rot_blocked[c * M + h]`` (the rotation between headings h and h + 1 at cell c) remove the
motions the caller found invalid.

The arguments come in three named tuples, built by :mod:`improved_astar.search.lattice`:
:class:`Moves` (the lattice's geometry and costs), :class:`World` (validity layers, goals and
the backward search's target) and :class:`State` (every array the search mutates in place).
The open list, the backward open list and the fast stack grow, so they travel separately and
come back from every call.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .grid import CLOSED, F_EPS, INF, OPEN, UNSEEN, octile
from .heap import pop, push

# lattice run status
RUNNING, FOUND, FAILED, NEED = 0, 1, 2, 3
# backward distance status (or NEED)
KNOWN, OUT_OF_BUDGET = 0, 1
# what a lazy search finds of a popped state (or NEED)
VALID, BAD_STATE, BAD_TURN = 0, 4, 5
# layer and free_any entries
BLOCKED, FREE, UNKNOWN = 0, 1, 2
# parent codes (see the module docstring)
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
def _ask(world, counters, layer, cell):
    """Request entry ``(layer, cell)`` (layer -1: ``free_any``), while the buffer has room."""
    n = counters[N_REQUESTS]
    if n < world.requests.shape[0]:
        world.requests[n, 0] = layer
        world.requests[n, 1] = cell
        counters[N_REQUESTS] = n + 1


@njit(cache=True, inline="always")
def _free_any(world, u):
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
def _distance_to_box(box, x, y, m_count):
    """Distance from cell (x, y) to the nearest cell of ``box`` (x0, y0, x1, y1), a
    consistent lower bound on the path length to any goal inside it: octile for the 8
    grid moves, Euclidean for 16 headings (octile overestimates a knight move)."""
    dx = max(box[0] - x, 0, x - box[2])
    dy = max(box[1] - y, 0, y - box[3])
    if m_count == 8:
        return octile(dx, dy)
    return np.sqrt(float(dx * dx + dy * dy))


@njit(cache=True, inline="always")
def _arc(a, j, m_count):
    """The rotation in place from heading a to j along the shorter arc (a reversal turns
    counter-clockwise): ``(steps, +1 or -1)``."""
    steps = (j - a) % m_count
    if 2 * steps > m_count:
        return m_count - steps, -1
    return steps, 1


@njit(cache=True)
def _backward_needs(v, world, moves, state):
    """Request the unknown ``free_any`` entries the backward expansion of cell v reads;
    returns whether it asked for any."""
    offs, sweep, sweep_n = moves.offs, moves.sweep, moves.sweep_n
    counters = state.counters
    asked = False
    for m in range(offs.shape[0]):
        u = v - offs[m]
        if state.bstate[u] == CLOSED:
            continue
        known = _free_any(world, u)
        if known == UNKNOWN:
            _ask(world, counters, -1, u)
            asked = True
        if known == BLOCKED:
            continue
        for q in range(sweep_n[m]):
            if _free_any(world, u + sweep[m, q]) == UNKNOWN:
                _ask(world, counters, -1, u + sweep[m, q])
                asked = True
    return asked


@njit(cache=True)
def _verify(t, world, moves, state):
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
        _ask(world, counters, layer, u)
        need = True
    for q in range(sweep_n[j]):
        v = layers[layer, c + sweep[j, q]]
        if v == UNKNOWN:
            _ask(world, counters, layer, c + sweep[j, q])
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
            steps, step = _arc(code, j, m_count)
            h_i = code
        for _ in range(steps):
            unit = h_i if step == 1 else (h_i - 1) % m_count
            h_i = (h_i + step) % m_count
            v = layers[h_i, c]
            if v == UNKNOWN:
                _ask(world, counters, h_i, c)
                need = True
            elif v == BLOCKED or (code != FROM_START
                                  and world.rot_blocked[(c << shift) + unit] != 0):
                bad_turn = True
    if bad_turn:
        return BAD_TURN
    return NEED if need else VALID


@njit(cache=True, inline="always")
def _heuristic(u, j, world, moves, state):
    """h of state (cell u, heading j): the distance to the goal (the backward search's exact
    one, already computed for u, or the distance to the goals' box) plus the turn lower bound.
    Inf when no goal is reachable from u: such states sort after every other one, so they
    are only expanded once no path exists, to find the closest approach for the
    approximate solution."""
    wp = world.wp
    if world.exact_distances:
        d2 = state.bg[u] if state.bstate[u] == CLOSED else INF
    else:
        d2 = _distance_to_box(world.goal_box, u % wp, u // wp, moves.offs.shape[0])
    if world.use_turn_lb and d2 != INF:
        d2 += _turn_lb(moves.turn_lb, j, world.goal_x - u % wp, world.goal_y - u // wp,
                       moves.dx, moves.dy)
    return d2


_AHEAD = 128  # how many of the next pops a NEED asks for as well


_STRAIGHT = 8  # how many states straight ahead of each of them a NEED asks for as well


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
        _ask(world, counters, layer, u)
    for q in range(moves.sweep_n[j]):
        w = layers[layer, c + sweep[j, q]]
        if w == BLOCKED:
            return -1
        if w == UNKNOWN:
            _ask(world, counters, layer, c + sweep[j, q])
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
                _ask(world, counters, j2, u)
        _ask_move(world, counters, j2 if per_heading else 0, u, j2, moves)


@njit(cache=True)
def _ask_ahead(world, moves, state, heap, hn, stack, sn):
    """Also ask for what the next pops will need (the top of the fast stack, the top rows of
    the heap): one round trip to the validity checker serves several expansions. Asking
    changes nothing of the search."""
    st, g = state.st, state.g
    n_states = st.shape[0]
    for i in range(min(sn, _AHEAD)):
        t = stack[sn - 1 - i]
        if t < n_states and st[t] & 3 != CLOSED and np.int64(st[t]) >> 2 != IS_START:
            _verify(t, world, moves, state)
            _ask_successors(t, world, moves, state)
    for r in range(min(hn, _AHEAD)):
        t = np.int64(heap[r, 2])
        if (t < n_states and st[t] & 3 != CLOSED and abs(heap[r, 1]) == g[t]
                and np.int64(st[t]) >> 2 != IS_START):
            _verify(t, world, moves, state)


@njit(cache=True)
def _reparent(t, world, moves, state):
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
        steps, step = _arc(b, j, m_count)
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


@njit(cache=True)
def backward_distance(cell, world, moves, state, bheap, limit):
    """Exact 2-D distance from ``cell`` to the nearest goal over ``free_any``.

    A resumable backward A* from the goals toward the world's target (Silver's RRA*): it
    expands only until ``cell`` is closed, so the lattice search pays for the distances it
    asks for, and at most ``limit`` states (no limit if negative). Returns the distance (inf
    when ``cell`` cannot reach a goal), the heap array and KNOWN, OUT_OF_BUDGET (``limit``
    reached) or NEED (entries requested; the cell to expand goes back into the heap).
    """
    bstate, bg, counters = state.bstate, state.bg, state.counters
    free_any, wp = world.free_any, world.wp
    offs, sweep, sweep_n = moves.offs, moves.sweep, moves.sweep_n
    tx, ty = world.target_x, world.target_y
    if bstate[cell] == CLOSED:
        return bg[cell], bheap, KNOWN
    m_count = offs.shape[0]
    bn = counters[BACKWARD_HEAP_SIZE]
    spent = 0
    while bn > 0:
        if spent == limit:
            counters[BACKWARD_HEAP_SIZE] = bn
            return INF, bheap, OUT_OF_BUDGET
        spent += 1
        v, key, tie, bn = pop(bheap, bn)
        if bstate[v] == CLOSED or -tie != bg[v]:
            continue
        if world.lazy and _backward_needs(v, world, moves, state):
            bheap, bn = push(bheap, bn, key, tie, v)
            counters[BACKWARD_HEAP_SIZE] = bn
            return INF, bheap, NEED
        bstate[v] = CLOSED
        counters[BACKWARD_EXPANSIONS] += 1
        gv = bg[v]
        vx = v % wp
        vy = v // wp
        for m in range(m_count):
            # predecessor u reaches v by move m; edges are symmetric, so step back along m
            u = v - offs[m]
            if free_any[u] == BLOCKED or bstate[u] == CLOSED:
                continue
            ok = True
            for q in range(sweep_n[m]):
                if free_any[u + sweep[m, q]] == BLOCKED:
                    ok = False
                    break
            if not ok:
                continue
            ng = gv + moves.length[m]
            if bstate[u] == UNSEEN or ng < bg[u]:
                bg[u] = ng
                bstate[u] = OPEN
                h = octile(vx - moves.dx[m] - tx, vy - moves.dy[m] - ty)
                bheap, bn = push(bheap, bn, ng + h, -ng, u)
        if v == cell:
            counters[BACKWARD_HEAP_SIZE] = bn
            return gv, bheap, KNOWN
    counters[BACKWARD_HEAP_SIZE] = bn
    return INF, bheap, KNOWN


@njit(cache=True)
def turn_lower_bound(lb, a, dx, dy, mdx, mdy):
    """Admissible turn cost to go: table lookup by the sector of displacement (dx, dy)."""
    return _turn_lb(lb, a, dx, dy, mdx, mdy)


@njit(cache=True, inline="always")
def _turn_lb(lb, a, dx, dy, mdx, mdy):
    if dx == 0 and dy == 0:
        return 0.0
    m_count = mdx.shape[0]
    if m_count == 8:  # the sector straight from signs and |dx| vs |dy| (same as the loop)
        ax = abs(dx)
        ay = abs(dy)
        if dy == 0:
            s = 0 if dx > 0 else 8
        elif dx == 0:
            s = 4 if dy > 0 else 12
        elif ax == ay:
            s = (2 if dx > 0 else 6) if dy > 0 else (14 if dx > 0 else 10)
        elif dy > 0:
            s = (1 if ax > ay else 3) if dx > 0 else (5 if ay > ax else 7)
        else:
            s = (9 if ax > ay else 11) if dx < 0 else (13 if ay > ax else 15)
        return lb[a, s]
    for j in range(m_count):
        c = mdx[j] * dy - mdy[j] * dx
        if c == 0 and mdx[j] * dx + mdy[j] * dy > 0:
            return lb[a, 2 * j]
        jn = (j + 1) % m_count
        if c > 0 and mdx[jn] * dy - mdy[jn] * dx < 0:
            return lb[a, 2 * j + 1]
    return 0.0


@njit(cache=True)
def lattice_run(max_expansions, world, moves, state, heap, bheap, stack):
    """Run (or resume) A* over the lattice states (see the module docstring).

    Cost of move j after heading a: ``length[j] + turn[a, j]`` (row M: no heading).
    Heuristic: exact 2-D distance to the goal (backward search) plus the turn lower bound
    (zero unless ``use_turn_lb``). Ties on f go to larger g. Successors with f equal to the
    one expanded skip the heap (the fast stack of :mod:`.grid`). Without per-heading layers, a
    state is dropped (at its push and at its expansion) when a closed state of the same cell
    dominates it: ``g[b] + dominance[b, a] <= g[a]`` (:func:`dominance`), i.e. heading b
    reaches every continuation at no greater cost. Dropped states still count as expansions
    when closed.

    The fast stack and ``f_last`` persist between calls, so a run in chunks pops exactly what
    one run pops; ``best_dist`` and ``counters[BEST_STATE]`` give the approximate solution
    when none is found. A bounded run (``max_expansions >= 0``, counting backward expansions
    too) computes the goal distances of a state's neighbours before expanding it and stops,
    the state unexpanded, when the budget runs out. Returns ``(status, heap, bheap, stack)``.
    """
    layers, free_any, wp, per_heading = world.layers, world.free_any, world.wp, world.per_heading
    goal_mask, goal_x, goal_y = world.goal_mask, world.goal_x, world.goal_y
    offs, lens, sweep, sweep_n = moves.offs, moves.length, moves.sweep, moves.sweep_n
    turn, dom, shift, lb = moves.turn, moves.dominance, moves.shift, moves.turn_lb
    mdx, mdy = moves.dx, moves.dy
    st, g, vdone, bstate, bg = state.st, state.g, state.vdone, state.bstate, state.bg
    counters, f_last, best_dist = state.counters, state.f_last, state.best_dist
    m_count = offs.shape[0]
    hmask = m_count - 1
    n_states = st.shape[0]
    hn = counters[HEAP_SIZE]
    sn = counters[STACK_SIZE]
    f_min = f_last[0]
    counters[N_REQUESTS] = 0
    entry_blocked, rot_blocked = world.entry_blocked, world.rot_blocked
    removals = world.removals or world.lazy
    weight = world.weight
    done = 0
    while hn > 0 or sn > 0:
        if max_expansions >= 0 and done >= max_expansions:
            counters[HEAP_SIZE] = hn
            counters[STACK_SIZE] = sn
            f_last[0] = f_min
            return RUNNING, heap, bheap, stack
        if sn > 0:
            sn -= 1
            s = stack[sn]
            if s < n_states and st[s] & 3 == CLOSED:
                continue
        else:
            s, f_min, tie, hn = pop(heap, hn)
            if s < n_states and (st[s] & 3 == CLOSED or abs(tie) != g[s]):
                continue
        virtual = s >= n_states  # a start without heading
        c = s - n_states if virtual else s >> shift
        if virtual and vdone[c]:
            continue
        a = m_count if virtual else s & hmask
        outcome = KNOWN
        if world.lazy and not virtual and np.int64(st[s]) >> 2 != IS_START:
            verdict = _verify(s, world, moves, state)
            if verdict == NEED:
                outcome = NEED
                _ask_successors(s, world, moves, state)
                _ask_ahead(world, moves, state, heap, hn, stack, sn)
            elif verdict == BAD_STATE:  # no parent can enter it: never again
                entry_blocked[s] = 1
                st[s] = UNSEEN
                g[s] = INF
                continue
            elif verdict == BAD_TURN:  # its parent cannot turn to it: the next best one
                ng, code = _reparent(s, world, moves, state)
                st[s] = UNSEEN
                g[s] = INF
                if ng < INF:
                    g[s] = ng
                    st[s] = (code << 2) | OPEN
                    f = ng + weight * _heuristic(s >> shift, s & hmask, world, moves, state)
                    heap, hn = push(heap, hn, f, ng if f == INF else -ng, s)
                continue
        if outcome == KNOWN and world.exact_distances and (max_expansions >= 0
                                                           or world.lazy):
            # the successors' distances to the goal are computed first: within the budget
            # of a bounded run (backward expansions count), so that run() returns on time;
            # before anything of the expansion, so that a lazy one can stop for validity
            for j in range(m_count):
                u = c + offs[j]
                if world.lazy:  # the successors it may push (unknown ones too)
                    wanted = layers[j if per_heading else 0, u] != BLOCKED
                else:
                    wanted = free_any[u] != BLOCKED
                if wanted and bstate[u] != CLOSED:
                    before = counters[BACKWARD_EXPANSIONS]
                    limit = max(max_expansions - done, 0) if max_expansions >= 0 else -1
                    _, bheap, outcome = backward_distance(u, world, moves, state, bheap, limit)
                    done += counters[BACKWARD_EXPANSIONS] - before
                    if outcome != KNOWN:
                        break
        if outcome != KNOWN:  # s goes back, unexpanded, as the next pop
            stack[sn] = s  # (there is room: it was just popped, or the stack was empty)
            counters[HEAP_SIZE] = hn
            counters[STACK_SIZE] = sn + 1
            f_last[0] = f_min
            return (NEED if outcome == NEED else RUNNING), heap, bheap, stack
        if virtual:
            vdone[c] = 1
            gs = 0.0
            code = FROM_START
        else:
            st[s] = (st[s] & 0xFC) | CLOSED
            gs = g[s]
            code = a
        done += 1
        counters[EXPANSIONS] += 1
        cx = c % wp
        cy = c // wp
        dist_goal = octile(cx - goal_x, cy - goal_y)
        if dist_goal < best_dist[0]:
            best_dist[0] = dist_goal
            counters[BEST_STATE] = s
        if goal_mask[c] != 0:
            counters[HEAP_SIZE] = hn
            counters[STACK_SIZE] = sn
            f_last[0] = f_min
            counters[GOAL_STATE] = s
            return FOUND, heap, bheap, stack
        if not per_heading and a < m_count and _dominated(st, g, dom, c << shift, a, gs):
            continue
        for j in range(m_count):
            u = c + offs[j]
            layer = j if per_heading else 0
            if layers[layer, u] == 0:
                continue
            ok = True
            for q in range(sweep_n[j]):
                if layers[layer, c + sweep[j, q]] == 0:
                    ok = False
                    break
            if not ok:
                continue
            if per_heading:
                if a == m_count:
                    ok = layers[j, c] != BLOCKED
                else:
                    # rotate in place at c from heading a to j along the shorter arc: every
                    # heading on the way valid, every unit rotation not removed
                    steps, step = _arc(a, j, m_count)
                    h_i = a
                    for _ in range(steps):
                        unit = h_i if step == 1 else (h_i - 1) % m_count
                        h_i = (h_i + step) % m_count
                        if layers[h_i, c] == BLOCKED or (
                                removals and rot_blocked[(c << shift) + unit] != 0):
                            ok = False
                            break
                if not ok:
                    continue
            base = u << shift
            t = base + j
            if removals and entry_blocked[t] != 0:
                continue
            status = st[t] & 3
            if status == CLOSED:
                continue
            ng = gs + lens[j] + turn[a, j]
            if status == UNSEEN or ng < g[t]:
                if not per_heading and _dominated(st, g, dom, base, j, ng):
                    continue  # the test of expansion, before the push
                if not world.exact_distances:
                    h = _heuristic(u, j, world, moves, state)
                else:
                    if bstate[u] == CLOSED:
                        h = bg[u]
                    else:
                        h, bheap, _ = backward_distance(u, world, moves, state, bheap, -1)
                    if world.use_turn_lb and h != INF:
                        h += _turn_lb(lb, j, goal_x - cx - mdx[j], goal_y - cy - mdy[j],
                                      mdx, mdy)
                g[t] = ng
                st[t] = (code << 2) | OPEN
                f = ng + weight * h
                if f - f_min <= F_EPS:
                    if sn == stack.shape[0]:
                        stack = _grow_stack(stack)
                    stack[sn] = t
                    sn += 1
                else:
                    # ties go to larger g (deeper first); among states that reach no goal
                    # (key inf) to smaller g: Dijkstra's order, so that the tree path to the
                    # closest approach (the approximate solution) is a shortest one
                    heap, hn = push(heap, hn, f, ng if f == INF else -ng, t)
    counters[HEAP_SIZE] = hn
    counters[STACK_SIZE] = 0
    return FAILED, heap, bheap, stack


@njit(cache=True, inline="always")
def _dominated(st, g, dom, base, a, cost):
    """Whether heading a at cost ``cost`` is dominated at the cell whose states start at
    ``base``: a closed state b there whose cost plus the worst extra turning it can need
    versus heading a (``dom[b, a]``) is still <= ``cost`` does everything (a, cost) does."""
    for b in range(dom.shape[0] - 1):  # the M headings (row M: no heading)
        if b != a and st[base + b] & 3 == CLOSED and g[base + b] + dom[b, a] <= cost:
            return True
    return False


@njit(cache=True)
def dominance(turn):
    """``(M + 1, M + 1)``: ``dom[b, a]`` = max over moves j of ``turn[b, j] - turn[a, j]``,
    the most that heading b can pay over heading a for any next move (turn costs have no
    triangle inequality - two 45-degree turns are cheaper than one 90 - so the direct
    ``turn[b, a]`` is not enough)."""
    rows = turn.shape[0]
    out = np.empty((rows, rows), np.float64)
    for b in range(rows):
        for a in range(rows):
            worst = -INF
            for j in range(turn.shape[1]):
                worst = max(worst, turn[b, j] - turn[a, j])
            out[b, a] = worst
    return out


@njit(cache=True)
def _grow_stack(stack):
    out = np.empty(2 * stack.shape[0], np.int64)
    out[: stack.shape[0]] = stack
    return out


@njit(cache=True)
def lattice_parent(st, s, offs, shift):
    """Parent id of lattice state ``s`` (see FROM_START), -1 for a start."""
    n_states = st.shape[0]
    if s >= n_states:
        return -1
    code = st[s] >> 2
    if code == IS_START:
        return -1
    c = s >> shift
    prev = c - offs[s & (offs.shape[0] - 1)]
    if code == FROM_START:
        return n_states + prev
    return (prev << shift) + code


@njit(cache=True)
def lattice_trace(st, s, offs, shift):
    """Ids from a start to state ``s``."""
    n = 0
    v = s
    while v >= 0:
        n += 1
        v = lattice_parent(st, v, offs, shift)
    out = np.empty(n, np.int64)
    v = s
    for i in range(n - 1, -1, -1):
        out[i] = v
        v = lattice_parent(st, v, offs, shift)
    return out


@njit(cache=True)
def lattice_closed(st):
    """Ids of the closed lattice states."""
    return np.nonzero(st & 3 == CLOSED)[0]
