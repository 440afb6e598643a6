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
state when it pops it (Lazy A*; :func:`verify`): the entries it needs and does not know are
found out there and then, through the caller's validity callback (``World.checker``, see
:mod:`.lattice_lazy`). A state found blocked is dropped; one whose parent cannot rotate to
it gets the next best parent. The backward search finds out the ``free_any`` entries of the
cells it expands the same way. The optimal cost is the same as with every entry known in
advance. When the callback fails the run returns ABORTED, the state put back, unexpanded,
as the next pop.
``entry_blocked[t]`` (a lattice state t that may not be entered by its translation) and
``rot_blocked[c * M + h]`` (the rotation between headings h and h + 1 at cell c) remove the
motions the caller found invalid.

Three modules: this one (the search, the backward distance search, the heuristic),
:mod:`.lattice_layout` (the codes, counters and named tuples) and :mod:`.lattice_lazy` (what a
lazy search asks for and how it checks a popped state). The arguments come in three named
tuples, built by :mod:`improved_astar.search.lattice`:
:class:`Moves` (the lattice's geometry and costs), :class:`World` (validity layers, goals and
the backward search's target) and :class:`State` (every array the search mutates in place).
The open list, the backward open list and the fast stack grow, so they travel separately and
come back from every call.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .grid import CLOSED, F_EPS, INF, OPEN, UNSEEN, octile
from .heap import grow, pop, push, push_in
from .lattice_layout import (
    ABORTED,
    BACKWARD_EXPANSIONS,
    BACKWARD_HEAP_SIZE,
    BAD_STATE,
    BAD_TURN,
    BEST_STATE,
    BLOCKED,
    CHECKER_FAILED,
    EXPANSIONS,
    FAILED,
    FOUND,
    FREE,
    FROM_START,
    GOAL_STATE,
    HEAP_SIZE,
    IS_START,
    KNOWN,
    N_COUNTERS,
    OUT_OF_BUDGET,
    RUNNING,
    STACK_SIZE,
    UNKNOWN,
    Moves,
    State,
    World,
    arc,
)
from .lattice_lazy import backward_settle, reparent, verify

# what the search layer (improved_astar.search.lattice) reads from here, the layout included
__all__ = [
    "ABORTED", "BACKWARD_EXPANSIONS", "BACKWARD_HEAP_SIZE", "BEST_STATE", "BLOCKED",
    "CHECKER_FAILED", "EXPANSIONS", "FAILED", "FOUND", "FREE", "GOAL_STATE", "HEAP_SIZE",
    "IS_START", "N_COUNTERS", "OPEN", "RUNNING", "UNKNOWN", "UNSEEN", "Moves", "State",
    "World", "backward_distance", "dominance", "lattice_closed", "lattice_parent",
    "lattice_run", "lattice_trace", "turn_lower_bound",
]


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


@njit(cache=True)
def backward_distance(cell, world, moves, state, bheap, limit):
    """Exact 2-D distance from ``cell`` to the nearest goal over ``free_any``.

    A resumable backward A* from the goals toward the world's target (Silver's RRA*): it
    expands only until ``cell`` is closed, so the lattice search pays for the distances it
    asks for, and at most ``limit`` states (no limit if negative). Returns the distance (inf
    when ``cell`` cannot reach a goal), the heap array and KNOWN, OUT_OF_BUDGET (``limit``
    reached) or ABORTED (the validity callback failed; the cell to expand goes back into the
    heap).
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
        if world.lazy and not backward_settle(v, world, moves, state):
            bheap, bn = push(bheap, bn, key, tie, v)
            counters[BACKWARD_HEAP_SIZE] = bn
            return INF, bheap, ABORTED
        bstate[v] = CLOSED
        counters[BACKWARD_EXPANSIONS] += 1
        gv = bg[v]
        vx = v % wp
        vy = v // wp
        if bn + m_count > bheap.shape[0]:  # room for the pushes below: they reassign nothing
            bheap = grow(bheap)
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
                bn = push_in(bheap, bn, ng + h, -ng, u)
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
    goal_box = world.goal_box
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
            verdict = verify(s, np.int64(st[s]) >> 2, layers, rot_blocked, world.checker, wp,
                             per_heading, offs, sweep, sweep_n, shift)
            if verdict == ABORTED:
                outcome = ABORTED
            elif verdict == BAD_STATE:  # no parent can enter it: never again
                entry_blocked[s] = 1
                st[s] = UNSEEN
                g[s] = INF
                continue
            elif verdict == BAD_TURN:  # its parent cannot turn to it: the next best one
                ng, code = reparent(s, world, moves, state)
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
            # before anything of the expansion, so that a failed checker leaves it undone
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
            return (ABORTED if outcome == ABORTED else RUNNING), heap, bheap, stack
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
        # Room for this expansion's pushes, made here so that the pushes reassign no array:
        # each assignment of an array variable costs numba a reference count update, and one
        # per push was a quarter of exact mode's time.
        if hn + m_count > heap.shape[0]:
            heap = grow(heap)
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
                    steps, step = arc(a, j, m_count)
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
                    # _heuristic written out over local arrays: through the tuples, each
                    # successor cost numba four reference counts (a third of a lazy search)
                    h = _distance_to_box(goal_box, u % wp, u // wp, m_count)
                    if world.use_turn_lb:
                        h += _turn_lb(lb, j, goal_x - u % wp, goal_y - u // wp, mdx, mdy)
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
                    hn = push_in(heap, hn, f, ng if f == INF else -ng, t)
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
