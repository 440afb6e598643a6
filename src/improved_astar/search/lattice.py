"""The heading lattice: A* over (cell, incoming heading), the improved A*'s exact mode and the
OMPL planner's search.

The search minimises

    J = length + k * sum over turns of (angleCost(cos theta) - angleCost(1))

(:func:`~improved_astar.search.costs.lattice_turn_costs`): eq. 5 shifted so that going
straight costs 0, which keeps every edge cost positive for every k >= 0. A 45-degree turn
costs 0.250 k, 90 degrees 1.264 k, 135 degrees 1.971 k, a reversal 2.264 k. The heuristic is
the exact 2-D obstacle-aware distance to the goal (a resumable backward search that expands
only what is asked of it) plus an exact lower bound on the turning still needed to face the
goal on an empty grid; both are consistent, so the result is optimal.

:class:`LatticeSearch` is resumable (``run(max_expansions)`` returns ``"running"`` and goes on
where it stopped; a search run in chunks expands exactly what one run does), takes several
starts and goals, per-heading validity layers (for a robot footprint), and returns the best
partial path when the goal is not reached. A state takes 9 bytes: its cost and one byte of
status and parent heading, in memory only where the search goes (:func:`_touched_zeros`).
"""

from __future__ import annotations

import ctypes
import functools
import math
import mmap
from dataclasses import dataclass

import numpy as np

from .._enum import choice
from .._kernels import heap as kheap
from .._kernels import lattice as K
from .._kernels.dispatch import resolved
from .._kernels.grid import PAD, octile
from ..errors import InvalidGoal, InvalidStart, ParameterError, PlanningError
from .costs import lattice_turn_costs
from .moves import lattice_moves, swept_cells
from .options import DEFAULT_EPSILON, DEFAULT_K, Diagonal, penalty_scale, suboptimality_bound

__all__ = ["LatticeResult", "LatticeSearch"]


@dataclass(frozen=True)
class LatticeResult:
    """Outcome of a :class:`LatticeSearch`: cells ``(N, 2)`` int64, ``headings`` ``(N,)``
    (-1 where a start had no incoming heading), ``cost`` (lattice objective), ``length``
    (geometric, cells). ``approximate`` is True when the goal was not reached and the cells
    lead to the closest state found (by octile distance to the first goal)."""

    found: bool
    approximate: bool
    cells: np.ndarray
    headings: np.ndarray
    cost: float
    length: float
    expansions: int


def _entry_callback(validity, errors: list):
    """The kernel's validity callback around ``validity(layer, x, y)``: FREE or BLOCKED, or,
    when it raises, CHECKER_FAILED with the exception kept in ``errors`` (an exception cannot
    cross the compiled code; :meth:`LatticeSearch.run` re-raises it)."""
    free, blocked, failed = int(K.FREE), int(K.BLOCKED), int(K.CHECKER_FAILED)

    def answer(layer: int, x: int, y: int) -> int:
        try:
            return free if validity(layer, x, y) else blocked
        except BaseException as exc:  # (KeyboardInterrupt too: re-raised by run())
            errors.append(exc)
            return failed

    return answer


def polyline_length(points: np.ndarray) -> float:
    """Euclidean length of the polyline through ``points`` ``(N, 2)`` (0 below 2 points)."""
    if len(points) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


@functools.lru_cache(maxsize=32)
def _turn_tables(headings: int, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(turn costs, turn lower bounds, dominance)`` per (headings, k), shared by every search
    (the bounds take milliseconds in Python, more than a small search); never mutated."""
    moves = lattice_moves(headings)
    turn = lattice_turn_costs(moves, k)
    return turn, _turn_lower_bounds(moves, turn), K.dominance(turn)


def _turn_lower_bounds(moves: np.ndarray, turn: np.ndarray) -> np.ndarray:
    """``(M + 1, 2M)``: least turning cost from heading a to reach a displacement in sector s.

    Sector 2j is the ray of move j, sector 2j+1 the open cone between moves j and j+1. Any
    move sequence whose sum lies in a sector must use two headings p, q whose cone contains
    it (Caratheodory in 2-D), so the bound is the cheapest way to visit both, turning through
    intermediate headings as needed (Floyd-Warshall over the turn table). It is the exact
    optimum of that relaxation, hence consistent.
    """
    m = len(moves)
    tc = turn[:-1].copy()
    for via in range(m):
        tc = np.minimum(tc, tc[:, via:via + 1] + tc[via:via + 1, :])
    from_a = np.vstack([tc, np.zeros((1, m))])  # the 'no heading' row turns for free
    reps = []
    for j in range(m):
        reps.append(moves[j].astype(float))
        reps.append(moves[j] / np.linalg.norm(moves[j]) +
                    moves[(j + 1) % m] / np.linalg.norm(moves[(j + 1) % m]))
    lb = np.full((m + 1, 2 * m), np.inf)
    for s, r in enumerate(reps):
        for p in range(m):
            for q in range(p, m):
                dp, dq = moves[p].astype(float), moves[q].astype(float)
                if p == q:
                    inside = abs(dp[0] * r[1] - dp[1] * r[0]) < 1e-12 and dp @ r > 0
                else:
                    det = dp[0] * dq[1] - dp[1] * dq[0]
                    if abs(det) < 1e-12:
                        continue  # opposite headings span a line; (p, p) covers it cheaper
                    alpha = (r[0] * dq[1] - r[1] * dq[0]) / det
                    beta = (dp[0] * r[1] - dp[1] * r[0]) / det
                    inside = alpha >= -1e-12 and beta >= -1e-12
                if not inside:
                    continue
                visit = np.minimum(from_a[:, p] + tc[p, q], from_a[:, q] + tc[q, p])
                lb[:, s] = np.minimum(lb[:, s], visit)
    assert np.all(np.isfinite(lb))
    return lb


def _touched_zeros(n: int, dtype) -> np.ndarray:
    """Zeros ``(n,)`` of ``dtype`` whose memory is only taken where they are written.

    An anonymous memory map: the OS maps its 4 KB pages on first touch, so a search's arrays
    cost what it reaches (numpy advises its own large arrays into 2 MB huge pages, of which a
    search's scattered states touch nearly all: 60 MB for a weighted search on 1000² that
    reaches 2,000 states, 4 MB this way; the same speed). Arrays under 4 MB come from numpy
    (a map's system calls would cost more than they save). Aligned to 64 bytes, so a cell's 8
    lattice costs fill exactly one cache line."""
    dtype = np.dtype(dtype)
    nbytes = n * dtype.itemsize
    if nbytes < _MAPPED_BYTES:  # small: numpy's own (a map's system calls would cost more)
        buf = np.zeros(nbytes + 64, np.uint8)
        skip = -buf.ctypes.data % 64
        return buf[skip:skip + nbytes].view(dtype)
    return np.frombuffer(mmap.mmap(-1, nbytes), dtype, count=n)


_MAPPED_BYTES = 1 << 22  # numpy advises huge pages from 4 MB on


_STATUS = {K.RUNNING: "running", K.FOUND: "found", K.FAILED: "failed"}


#: A layer entry not known yet (see ``LatticeSearch``'s ``validity``).
UNKNOWN = int(K.UNKNOWN)
# what the kernel calls for an unknown entry: int64 (int64 layer, int64 x, int64 y)
_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int64, ctypes.c_int64, ctypes.c_int64, ctypes.c_int64)


class LatticeSearch:
    """A* over (cell, incoming heading), resumable (see the module docstring).

    Parameters
    ----------
    free_layers
        ``(L, H, W)`` (or ``(H, W)``): ``L == 1`` (validity independent of heading) or
        ``L == headings`` (layer j: a robot centred in cell (x, y) with heading j's yaw is
        collision-free). Boolean, or uint8 with :data:`UNKNOWN` (2) for entries to be found
        out on demand through ``validity``.
    goals
        ``(G, 2)`` goal cells ``(x, y)``; any heading at a goal cell ends the search.
    headings
        8 or 16 (see :func:`~improved_astar.search.moves.lattice_moves`).
    k
        Penalty scale of the shifted eq. 5 turn cost (>= 0).
    diagonal
        The diagonal rule (:class:`~improved_astar.search.options.Diagonal`); knight moves
        always need the two cells they cross.
    validity
        ``validity(layer, x, y) -> bool``: whether the entry of cell ``(x, y)`` in ``layer``
        is free, asked only for the entries the search reads and does not know, each at most
        once, when it reads them (the compiled search calls it directly; what it raises,
        :meth:`run` raises). Needed when ``free_layers`` holds :data:`UNKNOWN`. With it the
        search is the same as with every entry known in advance (same optimal cost).
    exact_distances
        The heuristic's distance part: the exact obstacle-aware 2-D distance to the goal (a
        backward search; with ``validity`` it asks for every cell that search expands, and in
        open space it expands the plateau of cells as near as the start) or, when False, the
        distance to the goals' bounding box (octile; Euclidean for 16 headings), which asks
        for nothing. Both are
        consistent: the optimal cost is the same, the expansions differ.
    epsilon
        Suboptimality bound in ``[1, MAX_EPSILON]``: weighted A* (f = g + epsilon h, no
        state expanded twice) finds a path whose cost is at most epsilon times the optimum,
        expanding fewer states. 1 (default): A*, optimal.

    A move j from cell c with incoming heading a to c + d_j is valid when its target and
    swept cells are free in layer j and, with per-heading layers, c is free in every layer on
    the shorter arc from a to j (a rotation in place; a reversal turns counter-clockwise).
    :meth:`remove_translation` and :meth:`remove_rotation` take motions out of the lattice
    (a caller that found them invalid); :meth:`restart` then searches again over everything
    learned so far.

    Examples
    --------
    >>> import numpy as np
    >>> search = LatticeSearch(np.ones((4, 5), bool), [(4, 3)], k=2.0)
    >>> search.add_start(0, 0)
    >>> search.run()
    'found'
    >>> search.result().cells[-1].tolist()
    [4, 3]
    """

    def __init__(self, free_layers: np.ndarray, goals, *, headings: int = 8,
                 k: float = DEFAULT_K, diagonal: Diagonal | str = Diagonal.NO_CORNER_CUTTING,
                 validity=None, exact_distances: bool = True,
                 epsilon: float = DEFAULT_EPSILON):
        layers = np.asarray(free_layers)
        if layers.ndim == 2:
            layers = layers[None]
        if layers.ndim != 3 or layers.shape[1] < 1 or layers.shape[2] < 1:
            raise ParameterError(f"free_layers must be (L, H, W), got shape {layers.shape}")
        moves = lattice_moves(headings)
        m = len(moves)
        if layers.shape[0] not in (1, m):
            raise ParameterError(f"free_layers must have 1 or {m} layers, got {layers.shape[0]}")
        self.k = penalty_scale(k)
        self.epsilon = suboptimality_bound(epsilon)
        rule = choice(Diagonal, diagonal, "diagonal")
        self.headings = m
        self.height, self.width = layers.shape[1:]
        if layers.dtype == np.bool_:
            coded = layers.astype(np.uint8)
        else:
            coded = np.asarray(layers, np.uint8)
            if np.any(coded > UNKNOWN):
                raise ParameterError("free_layers must be boolean or hold 0 (blocked), 1 (free)"
                                     f" and {UNKNOWN} (unknown)")
        self._lazy = bool(np.any(coded == UNKNOWN))
        if self._lazy and validity is None:
            raise ParameterError("free_layers with unknown entries need validity=")
        self._validity = validity
        self._errors: list[BaseException] = []  # what the validity callback raised
        self._callback = _CALLBACK(_entry_callback(validity, self._errors)) if self._lazy \
            else None  # kept alive as long as the search: the kernel holds its address
        # the border: blocked (0); (np.pad took 0.09 ms of a 12 ms solve)
        padded = np.zeros((len(coded), self.height + 2 * PAD, self.width + 2 * PAD), np.uint8)
        padded[:, PAD:-PAD, PAD:-PAD] = coded
        self._wp = wp = padded.shape[2]
        self._layers = np.ascontiguousarray(padded.reshape(len(padded), -1))
        # free in some layer: FREE; blocked in all: BLOCKED; else UNKNOWN (one byte a cell,
        # no int64 temporaries: on a large map those were most of the setup's memory)
        self._free_any = np.full(self._layers.shape[1], K.UNKNOWN, np.uint8)
        self._free_any[(self._layers == K.BLOCKED).all(axis=0)] = K.BLOCKED
        self._free_any[(self._layers == K.FREE).any(axis=0)] = K.FREE
        if self._lazy:  # unknown layers cannot be told apart: treat them as per heading
            self._per_heading = len(self._layers) == m and m > 1
        else:
            self._per_heading = len(self._layers) == m and m > 1 and not np.array_equal(
                self._layers.min(axis=0), self._free_any)
        goals = np.asarray(goals, dtype=np.int64).reshape(-1, 2)
        if len(goals) == 0:
            raise InvalidGoal("at least one goal cell is needed")
        for gx, gy in goals:
            if not (0 <= gx < self.width and 0 <= gy < self.height):
                raise InvalidGoal(f"goal ({gx}, {gy}) is outside the {self.width} x "
                                  f"{self.height} map")
        self._goal_flat = (goals[:, 1] + PAD) * wp + goals[:, 0] + PAD
        self._goal_mask = np.zeros(self._free_any.shape, np.uint8)
        self._goal_mask[self._goal_flat] = 1
        self._goal_xy = (int(goals[0, 0] + PAD), int(goals[0, 1] + PAD))
        self._goal_box = np.array([goals[:, 0].min(), goals[:, 1].min(), goals[:, 0].max(),
                                   goals[:, 1].max()], np.int64) + PAD
        self._exact_distances = bool(exact_distances)

        sweep, sweep_n = swept_cells(moves, rule is Diagonal.CORNER_CUTTING)
        turn, turn_lb, dominance = _turn_tables(m, self.k)
        self._moves = K.Moves(
            offs=moves[:, 1] * wp + moves[:, 0], dx=np.ascontiguousarray(moves[:, 0]),
            dy=np.ascontiguousarray(moves[:, 1]), length=np.linalg.norm(moves, axis=1),
            sweep=sweep[:, :, 1] * wp + sweep[:, :, 0], sweep_n=sweep_n, turn=turn,
            turn_lb=turn_lb, dominance=dominance, shift=m.bit_length() - 1)

        n_cells = self._free_any.shape[0]
        self._n_states = n_states = n_cells * m
        # (the arrays per state and the backward costs: memory only where the search goes)
        self._entry_blocked = _touched_zeros(n_states, np.uint8)
        self._rot_blocked = _touched_zeros(n_states, np.uint8)
        self._bstate = np.zeros(n_cells, np.uint8)
        self._bg = _touched_zeros(n_cells, np.float64)
        self._bheap = kheap.new_heap()
        self._backward_counts = np.zeros(2, np.int64)  # heap size, expansions (kept by restart)
        self._world: K.World | None = None  # made by the first add_start (the backward target)
        self._kernel = K.lattice_run  # its compiled entry point after the first run
        self._removed = False  # some motion was removed (the kernel reads them from restart)
        self._fresh_forward()

    def _fresh_forward(self) -> None:
        """A forward search that has expanded nothing (the backward one is kept)."""
        n_cells = self._free_any.shape[0]
        counters = np.zeros(K.N_COUNTERS, np.int64)
        counters[K.GOAL_STATE] = counters[K.BEST_STATE] = -1
        counters[K.BACKWARD_HEAP_SIZE], counters[K.BACKWARD_EXPANSIONS] = self._backward_counts
        self._state = K.State(st=_touched_zeros(self._n_states, np.uint8),
                              g=_touched_zeros(self._n_states, np.float64),
                              vdone=np.zeros(n_cells, np.uint8), bstate=self._bstate,
                              bg=self._bg, counters=counters, f_last=np.array([-np.inf]),
                              best_dist=np.array([np.inf]))
        self._heap = kheap.new_heap()
        self._stack = np.empty(256, np.int64)  # the lattice's fast stack, kept between runs
        self._status = "running"
        self._virtual: set[int] = set()  # ids of the starts without heading

    # -- validity (from Python: the starts and goals; the kernel asks for the rest) --
    def _known_layer(self, layer: int, c: int) -> int:
        """Layer entry ``(layer, padded flat cell)``, found out through ``validity``."""
        if self._layers[layer, c] == K.UNKNOWN:
            free = self._validity(layer, c % self._wp - PAD, c // self._wp - PAD)
            self._layers[layer, c] = K.FREE if free else K.BLOCKED
        return int(self._layers[layer, c])

    def _settle_free_any(self, cells) -> None:
        """Decide ``free_any`` at padded flat ``cells``: FREE as soon as one layer is known
        free, else asking layer by layer (the first free one decides), as the kernel does."""
        layers, free_any = self._layers, self._free_any
        for c in cells:
            if free_any[c] != K.UNKNOWN:
                continue
            free = bool((layers[:, c] == K.FREE).any()) or any(
                self._known_layer(layer, c) == K.FREE for layer in range(len(layers)))
            free_any[c] = K.FREE if free else K.BLOCKED

    # -- setup --
    def add_start(self, x: int, y: int, heading: int = -1) -> None:
        """Add a start cell; ``heading`` is the incoming heading index or -1 for none.

        Raises :class:`~improved_astar.errors.InvalidStart` for a start outside the map or in
        collision, :class:`~improved_astar.errors.ParameterError` for a bad heading."""
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise InvalidStart(f"start ({x}, {y}) is outside the {self.width} x {self.height} "
                               "map")
        if not (-1 <= heading < self.headings):
            raise ParameterError(f"start heading must be -1 or in [0, {self.headings}), got "
                                 f"{heading}")
        c = (y + PAD) * self._wp + x + PAD
        if self._free_any[c] == K.UNKNOWN and (heading < 0 or not self._per_heading):
            self._settle_free_any([c])
        layer = heading if (self._per_heading and heading >= 0) else 0
        blocked = (self._free_any[c] == K.BLOCKED if heading < 0 else
                   self._known_layer(layer, c) == K.BLOCKED)
        if blocked:
            raise InvalidStart(f"start ({x}, {y}) is in collision")
        state = self._state
        if self._world is None:
            self._world = K.World(
                layers=self._layers, free_any=self._free_any, wp=self._wp,
                per_heading=self._per_heading, goal_mask=self._goal_mask,
                goal_x=self._goal_xy[0], goal_y=self._goal_xy[1],
                use_turn_lb=len(self._goal_flat) == 1,
                target_x=c % self._wp, target_y=c // self._wp, lazy=self._lazy,
                weight=self.epsilon, removals=False, exact_distances=self._exact_distances,
                goal_box=self._goal_box,
                entry_blocked=self._entry_blocked, rot_blocked=self._rot_blocked,
                checker=(ctypes.cast(self._callback, ctypes.c_void_p).value
                         if self._callback is not None else 0))
            if self._exact_distances:
                self._seed_backward()
        if heading < 0:
            s = self._n_states + c  # no state of the array: see _kernels.lattice
            if s in self._virtual:
                return
            self._virtual.add(s)
        else:
            s = (c << self._moves.shift) + heading
            if state.st[s] != K.UNSEEN:
                return
            state.g[s] = 0.0
            state.st[s] = (K.IS_START << 2) | K.OPEN
        # Key 0: a start is expanded first anyway, and its distance to the goal is left to
        # run(), which computes distances within its budget (the backward search to a far
        # start is most of a search's work).
        counters = state.counters
        self._heap, counters[K.HEAP_SIZE] = kheap.heap_push(self._heap, counters[K.HEAP_SIZE],
                                                            0.0, -0.0, s)
        dist = octile(c % self._wp - self._goal_xy[0], c // self._wp - self._goal_xy[1])
        if dist < state.best_dist[0]:
            state.best_dist[0] = dist
            counters[K.BEST_STATE] = s

    def _seed_backward(self) -> None:
        world, counters = self._world, self._state.counters
        goals = self._goal_flat.tolist()
        self._settle_free_any([g for g in goals if self._free_any[g] == K.UNKNOWN])
        for gflat in goals:
            if self._free_any[gflat] != K.FREE:
                continue
            self._bg[gflat] = 0.0
            self._bstate[gflat] = K.OPEN
            h = octile(gflat % self._wp - world.target_x, gflat // self._wp - world.target_y)
            self._bheap, counters[K.BACKWARD_HEAP_SIZE] = kheap.heap_push(
                self._bheap, counters[K.BACKWARD_HEAP_SIZE], h, -0.0, gflat)

    # -- motions found invalid --
    def _state_id(self, x: int, y: int, heading: int) -> int:
        if not (0 <= x < self.width and 0 <= y < self.height and 0 <= heading < self.headings):
            raise ParameterError(f"no lattice state ({x}, {y}, heading {heading})")
        return (((y + PAD) * self._wp + x + PAD) << self._moves.shift) + heading

    def remove_translation(self, x: int, y: int, heading: int) -> None:
        """Take the translation *into* state (cell ``(x, y)``, ``heading``) out of the lattice
        (the move of that heading from the cell behind it). Takes effect at :meth:`restart`."""
        self._entry_blocked[self._state_id(x, y, heading)] = 1
        self._removed = True

    def remove_rotation(self, x: int, y: int, heading: int) -> None:
        """Take the rotation in place at cell ``(x, y)`` between ``heading`` and
        ``heading + 1`` (either way) out of the lattice. Takes effect at :meth:`restart`."""
        self._rot_blocked[self._state_id(x, y, heading)] = 1
        self._removed = True

    def restart(self, epsilon: float | None = None,
                exact_distances: bool | None = None) -> None:
        """Search again from nothing expanded, over everything learned: the validity found
        out, the motions removed and the backward distances are kept (they stay lower bounds
        when motions are removed), with a new suboptimality bound and heuristic if
        ``epsilon`` or ``exact_distances`` is given (an anytime search's next round). Add the
        starts again before :meth:`run`."""
        if epsilon is not None:
            self.epsilon = suboptimality_bound(epsilon)
        if exact_distances is not None:
            self._exact_distances = bool(exact_distances)
        counters = self._state.counters
        if self._world is not None:
            self._world = self._world._replace(removals=self._removed, weight=self.epsilon,
                                               exact_distances=self._exact_distances)
            never_seeded = (counters[K.BACKWARD_HEAP_SIZE] == 0
                            and counters[K.BACKWARD_EXPANSIONS] == 0)
            if self._exact_distances and never_seeded:
                self._seed_backward()  # its first use (a goal not free seeds nothing, again)
        self._backward_counts[:] = (counters[K.BACKWARD_HEAP_SIZE],
                                    counters[K.BACKWARD_EXPANSIONS])
        self._expansions_before = self.total_expansions
        self._fresh_forward()

    # -- search --
    def run(self, max_expansions: int | None = None) -> str:
        """Expand up to ``max_expansions`` states (all needed if None), backward expansions
        included; validity is asked for along the way.

        Returns ``"found"``, ``"failed"`` (no path exists) or ``"running"`` (budget used up).
        """
        if self._world is None:
            raise PlanningError("add_start() must be called before run()")
        if self._status != "running":
            return self._status
        budget = -1 if max_expansions is None else max(int(max_expansions), 1)
        args = (budget, self._world, self._moves, self._state, self._heap, self._bheap,
                self._stack)
        status, self._heap, self._bheap, self._stack = self._kernel(*args)
        if self._kernel is K.lattice_run:
            self._kernel = resolved(K.lattice_run)  # the next runs: call it directly
        if status == K.ABORTED:  # validity raised; the search stays where it was
            error = self._errors.pop()
            self._errors.clear()
            raise error
        self._status = _STATUS[status]
        return self._status

    @property
    def expansions(self) -> int:
        """Lattice states closed so far (since the last :meth:`restart`)."""
        return int(self._state.counters[K.EXPANSIONS])

    @property
    def total_expansions(self) -> int:
        """Lattice states closed so far, restarts included."""
        return getattr(self, "_expansions_before", 0) + self.expansions

    @property
    def lowest_f(self) -> float:
        """The key (g + epsilon h) of the last state taken from the open list, -inf before the
        first: with epsilon 1, a lower bound on the optimal cost (A* with a consistent
        heuristic takes states in non-decreasing f), the one an anytime search's bound would
        need."""
        return float(self._state.f_last[0])

    @property
    def backward_expansions(self) -> int:
        """Cells closed so far by the backward search for the exact distances to the goal."""
        return int(self._state.counters[K.BACKWARD_EXPANSIONS])

    def _decode(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = np.asarray(states, np.int64)
        virtual = states >= self._n_states
        c = np.where(virtual, states - self._n_states, states >> self._moves.shift)
        h = np.where(virtual, -1, states & (self.headings - 1))
        cells = np.stack([c % self._wp - PAD, c // self._wp - PAD], axis=1).astype(np.int64)
        return cells, h.astype(np.int64)

    def result(self) -> LatticeResult:
        """The path found, or the best partial path (``approximate=True``), or empty."""
        found = self._status == "found"
        counters = self._state.counters
        end = counters[K.GOAL_STATE] if found else counters[K.BEST_STATE]
        if end < 0:
            empty = np.zeros((0, 2), np.int64)
            return LatticeResult(False, False, empty, np.zeros(0, np.int64), math.inf, math.inf,
                                 self.expansions)
        states = K.lattice_trace(self._state.st, end, self._moves.offs, self._moves.shift)
        cells, heads = self._decode(states)
        length = polyline_length(cells.astype(float))
        if not found:
            cost = math.inf
        else:
            cost = 0.0 if end >= self._n_states else float(self._state.g[end])
        return LatticeResult(found, not found, cells, heads, cost, length, self.expansions)

    def explored(self) -> tuple[np.ndarray, np.ndarray]:
        """Closed states ``(K, 3)`` of ``(x, y, heading)`` and each one's parent index into
        them (-1 for a start)."""
        st, offs, shift = self._state.st, self._moves.offs, self._moves.shift
        starts = [v for v in sorted(self._virtual) if self._state.vdone[v - self._n_states]]
        closed = np.concatenate([np.array(starts, np.int64), K.lattice_closed(st)])
        cells, heads = self._decode(closed)
        where = {int(s): i for i, s in enumerate(closed)}
        parents = np.array([where.get(int(K.lattice_parent(st, s, offs, shift)), -1)
                            for s in closed], np.int64)
        return np.column_stack([cells, heads]), parents
