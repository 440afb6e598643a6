"""Grid search: basic A*, the improved A* of the paper (paper and exact modes), Theta*, and
the heading lattice that the OMPL planner searches.

Methods (all on the 8-connected grid of a :class:`~improved_astar.maps.GridMap`):

``method="astar"``
    Paper eq. 1-2: f = g + h, cardinal step 1, diagonal step sqrt(2). Returns the exact
    shortest 8-connected path (the MovingAI optimum under ``diagonal="no-corner-cutting"``).
``method="improved", mode="paper"``
    Paper eq. 3-5 read literally: the state is a cell and ``k * angleCost`` is added to the
    priority F only, never to g. It reorders the search toward straight continuations but
    does not make turning paths cost more, so it optimises nothing exactly.
``method="improved", mode="exact"`` (default)
    The same penalty made exact: A* over (cell, incoming heading) - a discretised SE2 lattice
    with 8 headings - with the penalty accumulated into the path cost. The result minimises

        J = length + k * sum over turns of (angleCost(cos theta) - angleCost(1))

    i.e. eq. 5 shifted so that going straight costs 0 instead of the reward
    2/e - 1 = -0.264. The shift keeps every edge cost positive for every k >= 0 (so Dijkstra/A*
    apply and the heuristic below stays admissible); it differs from the literal sum of eq. 5
    by k * (1 - 2/e) per junction, so the literal objective would reward paths for having
    *more* cells, which is not what the penalty is for. A 45-degree turn then costs 0.250 k,
    90 degrees 1.264 k, 135 degrees 1.971 k, a reversal 2.264 k.
    Heuristic: the exact 2-D obstacle-aware distance to the goal (a resumable backward search
    that expands only what is asked of it) plus an exact lower bound on the turning still
    needed to face the goal on an empty grid. Both parts are consistent, so A* is optimal.
``method="theta*"``
    Any-angle Theta* (Nash et al. 2007) with line of sight through free cells; paths are not
    restricted to the 8 grid directions.

Coordinates: cells are ``(x, y)`` with x = column, y = row; see :mod:`improved_astar.maps`.
"""

from __future__ import annotations

import functools
import math
import time
import weakref
from dataclasses import dataclass
from typing import Literal

import numpy as np

from . import _kernels as K
from .landmarks import landmarks_for
from .maps import GridMap

__all__ = [
    "PlanningError",
    "PlanResult",
    "LatticeResult",
    "LatticeSearch",
    "angle_cost",
    "lattice_moves",
    "plan",
]

Method = Literal["astar", "improved", "theta*"]
Mode = Literal["exact", "paper"]
Diagonal = Literal["no-corner-cutting", "corner-cutting"]
Heuristic = Literal["octile", "euclidean", "landmarks"]

_DIAGONALS = ("no-corner-cutting", "corner-cutting")
_HEURISTICS = ("octile", "euclidean", "landmarks")
_METHODS = ("astar", "improved", "theta*")
_MODES = ("exact", "paper")


class PlanningError(ValueError):
    """Bad planning input: start/goal outside the map or blocked, or bad parameters."""


def angle_cost(cos_theta: np.ndarray | float) -> np.ndarray | float:
    """Paper eq. 5: ``2 e^(-cos t) - 1`` for ``0 < cos t <= 1``, ``1 - cos t`` for
    ``-1 <= cos t <= 0``. Continuous at 0 (value 1); -0.264 straight on, 2 for a reversal."""
    c = np.asarray(cos_theta, dtype=float)
    out = np.where(c > 0, 2.0 * np.exp(-c) - 1.0, 1.0 - c)
    return float(out) if out.ndim == 0 else out


# -- results ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class PlanResult:
    """What :func:`plan` returns.

    ``cells`` ``(N, 2)`` int64 ``(x, y)`` from start to goal; ``path`` ``(N, 2)`` float, the
    cell centres in map coordinates; ``length`` the Euclidean length of ``path`` in cells;
    ``cost`` the value the method minimised (path length for astar/theta*/paper mode, the
    objective J for exact mode; inf when not found); ``expansions`` nodes closed (for exact
    mode, lattice states, not counting the backward distance search; for astar without
    corner cutting, which runs as jump point search, the jump points);
    ``time_s`` wall time of the search (excluding input validation); ``headings`` the
    incoming heading index per cell for exact mode (-1 at the start), else None.
    """

    found: bool
    cells: np.ndarray
    path: np.ndarray
    length: float
    cost: float
    expansions: int
    time_s: float
    method: str
    mode: str | None
    k: float
    headings: np.ndarray | None = None

    def __bool__(self) -> bool:
        return self.found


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


# -- lattice geometry -------------------------------------------------------------------------
_MOVES8 = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]


def lattice_moves(headings: int = 8) -> np.ndarray:
    """Move vectors ``(headings, 2)`` of ``(dx, dy)``, counter-clockwise from +x.

    8 headings: the 8-connected moves. 16 headings: those plus the knight moves (2, 1),
    (1, 2), ... in between. Heading j's yaw is ``atan2(dy, dx)`` of move j.
    """
    if headings == 8:
        return np.array(_MOVES8, dtype=np.int64)
    if headings == 16:
        out = []
        for i, (dx, dy) in enumerate(_MOVES8):
            nx, ny = _MOVES8[(i + 1) % 8]
            out.append((dx, dy))
            out.append((dx + nx, dy + ny) if i % 2 == 0 else (nx + dx, ny + dy))
        return np.array(out, dtype=np.int64)
    raise PlanningError(f"headings must be 8 or 16, got {headings!r}")


def _sweeps(moves: np.ndarray, corner_cutting: bool) -> tuple[np.ndarray, np.ndarray]:
    """Cells (offsets from the source) that a move passes through besides its end cells."""
    sweep = np.zeros((len(moves), 2, 2), dtype=np.int64)
    count = np.zeros(len(moves), dtype=np.int64)
    for j, (dx, dy) in enumerate(moves):
        if abs(dx) == 1 and abs(dy) == 1:
            if not corner_cutting:  # the MovingAI rule: both side cells free
                sweep[j] = [(dx, 0), (0, dy)]
                count[j] = 2
        elif abs(dx) + abs(dy) == 3:  # knight move: it crosses two cells' interiors
            if abs(dx) == 2:
                sweep[j] = [(dx // 2, 0), (dx // 2, dy)]
            else:
                sweep[j] = [(0, dy // 2), (dx, dy // 2)]
            count[j] = 2
    return sweep, count


def _turn_costs(moves: np.ndarray, k: float) -> np.ndarray:
    """``(M + 1, M)``: k * shifted eq. 5 for heading a -> move j; row M (no heading) is 0."""
    unit = moves / np.linalg.norm(moves, axis=1)[:, None]
    cos = np.clip(unit @ unit.T, -1.0, 1.0)
    pen = np.asarray(angle_cost(cos)) - angle_cost(1.0)
    pen[np.isclose(cos, 1.0)] = 0.0
    out = np.zeros((len(moves) + 1, len(moves)))
    out[:-1] = k * pen
    return out


@functools.lru_cache(maxsize=32)
def _turn_tables(headings: int, k: float) -> tuple[np.ndarray, np.ndarray]:
    """``(_turn_costs, _turn_lower_bounds)`` per (headings, k), shared by every search (the
    bounds take milliseconds in Python, more than a small search); never mutated."""
    moves = lattice_moves(headings)
    turn = _turn_costs(moves, k)
    return turn, _turn_lower_bounds(moves, turn)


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


# -- padded grids -------------------------------------------------------------------------------
_PADDED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _padded_free(grid: GridMap) -> np.ndarray:
    """The grid's free mask as padded uint8 ``(H + 2P, W + 2P)``, cached per map."""
    cached = _PADDED.get(grid)
    if cached is None:
        cached = np.pad(grid.free.astype(np.uint8), K.PAD, constant_values=0)
        cached.setflags(write=False)
        _PADDED[grid] = cached
    return cached


def _check_cell(grid: GridMap, cell, name: str) -> tuple[int, int]:
    try:
        x, y = cell
    except (TypeError, ValueError):
        raise PlanningError(f"{name} must be an (x, y) pair of integers, got {cell!r}") from None
    out = []
    for v in (x, y):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer, float,
                                                                  np.floating)):
            raise PlanningError(f"{name} must be an (x, y) pair of integers, got {cell!r}")
        if isinstance(v, (float, np.floating)) and not (math.isfinite(v) and v == int(v)):
            raise PlanningError(f"{name} must be integer cell coordinates, got {cell!r}")
        out.append(int(v))
    x, y = out
    if not grid.in_bounds(x, y):
        raise PlanningError(f"{name} ({x}, {y}) is outside the {grid.width} x {grid.height} map")
    if grid.occupancy[y, x]:
        raise PlanningError(f"{name} ({x}, {y}) is on an obstacle")
    return x, y


def _check_k(k) -> float:
    try:
        kf = float(k)
    except (TypeError, ValueError):
        raise PlanningError(f"k must be a number, got {k!r}") from None
    if not math.isfinite(kf) or kf < 0:
        raise PlanningError(f"k must be a finite number >= 0, got {k!r}")
    return kf


def _choice(value, allowed, name):
    if value not in allowed:
        raise PlanningError(f"{name} must be one of {', '.join(map(repr, allowed))}; "
                            f"got {value!r}")
    return value


def _polyline_length(points: np.ndarray) -> float:
    if len(points) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


# -- the public call ------------------------------------------------------------------------------
def plan(
    grid: GridMap,
    start: tuple[int, int],
    goal: tuple[int, int],
    *,
    method: Method = "improved",
    k: float = 2.0,
    mode: Mode = "exact",
    diagonal: Diagonal = "no-corner-cutting",
    heuristic: Heuristic = "octile",
) -> PlanResult:
    """Plan from ``start`` to ``goal`` (cells ``(x, y)``) on ``grid``.

    Parameters
    ----------
    method
        ``"astar"`` (basic A*), ``"improved"`` (angle-change penalty) or ``"theta*"``.
    k
        Penalty scale for ``"improved"`` (>= 0; the paper recommends 2). Ignored otherwise.
    mode
        For ``"improved"``: ``"exact"`` (heading lattice, optimal for J) or ``"paper"``
        (eq. 3-5 literally). Ignored otherwise.
    diagonal
        ``"no-corner-cutting"`` (default; a diagonal step needs both cells beside it free,
        the MovingAI rule) or ``"corner-cutting"`` (a diagonal step needs only its target).
    heuristic
        ``"octile"`` (default, the exact empty-grid distance) or ``"euclidean"`` (the paper's
        eq. 2), both admissible, used by astar and paper mode (exact mode uses its own); or
        ``"landmarks"`` (astar and paper mode): the larger of octile and the map's
        differential heuristic (:mod:`improved_astar.landmarks`, 4 landmarks built on the
        first such call and kept with the map), for maps that are queried many times.

    Raises :class:`PlanningError` for bad input; an unreachable goal returns ``found=False``.
    """
    _choice(method, _METHODS, "method")
    _choice(diagonal, _DIAGONALS, "diagonal")
    _choice(heuristic, _HEURISTICS, "heuristic")
    kf = _check_k(k)
    if method == "improved":
        _choice(mode, _MODES, "mode")
    if heuristic == "landmarks" and (method == "theta*" or (method == "improved" and
                                                             mode == "exact")):
        raise PlanningError("heuristic='landmarks' is for method='astar' and paper mode only")
    if not isinstance(grid, GridMap):
        raise PlanningError(f"grid must be a GridMap, got {type(grid).__name__}")
    sx, sy = _check_cell(grid, start, "start")
    gx, gy = _check_cell(grid, goal, "goal")
    free = _padded_free(grid)
    wp = free.shape[1]
    flat = free.ravel()
    s_idx = (sy + K.PAD) * wp + sx + K.PAD
    g_idx = (gy + K.PAD) * wp + gx + K.PAD
    cut = diagonal == "corner-cutting"
    hkind = _HEURISTICS.index(heuristic)
    headings = None
    used_mode = mode if method == "improved" else None

    t0 = time.perf_counter()
    lm = lmg = None
    if heuristic == "landmarks":
        marks = landmarks_for(grid, diagonal=diagonal)
        lm, lmg = marks.distances, marks.goal_distances(g_idx)
    if method == "astar" and not cut:  # jump point search: same optimum, fewer nodes
        idx, cost, expansions = K.astar_jps(flat, wp, s_idx, g_idx, hkind, lm, lmg)
    elif method == "astar":
        idx, cost, expansions = K.astar_cells(flat, wp, s_idx, g_idx, cut, hkind, lm, lmg)
    elif method == "theta*":
        idx, cost, expansions = K.theta_star(flat, wp, s_idx, g_idx, cut)
    elif mode == "paper":
        idx, cost, expansions = K.astar_paper(flat, wp, s_idx, g_idx, cut, hkind, kf, lm, lmg)
    else:
        search = LatticeSearch(grid.free[None], [(gx, gy)], headings=8, k=kf, diagonal=diagonal)
        search.add_start(sx, sy)
        search.run()
        res = search.result()
        elapsed = time.perf_counter() - t0
        if not res.found:  # plan() reports no partial paths; LatticeSearch does
            empty = np.zeros((0, 2), np.int64)
            return PlanResult(False, empty, empty.astype(float), math.inf, math.inf,
                              res.expansions, elapsed, method, used_mode, kf, None)
        return PlanResult(True, res.cells, res.cells.astype(float) + 0.5, res.length, res.cost,
                          res.expansions, elapsed, method, used_mode, kf, res.headings)
    elapsed = time.perf_counter() - t0
    idx = np.asarray(idx)
    cells = np.stack([idx % wp - K.PAD, idx // wp - K.PAD], axis=1).astype(np.int64)
    path = cells.astype(float) + 0.5
    found = len(idx) > 0
    length = _polyline_length(path) if found else math.inf
    cost = float(cost) if found else math.inf
    if method == "improved":
        cost = length  # paper mode's g is the plain path length
    return PlanResult(found, cells, path, length, cost, int(expansions), elapsed, method,
                      used_mode, kf, headings)


# -- the heading lattice --------------------------------------------------------------------------
def _aligned_empty(n: int, align: int = 64) -> np.ndarray:
    """Uninitialised float64 ``(n,)`` starting on an ``align``-byte boundary (a cell's 8
    lattice costs then fill exactly one cache line)."""
    buf = np.empty(n + align // 8, np.float64)
    skip = (-buf.ctypes.data % align) // 8
    return buf[skip:skip + n]


class LatticeSearch:
    """A* over (cell, incoming heading): the improved A*'s exact mode and the OMPL planner's
    search. Resumable: :meth:`run` with ``max_expansions`` returns ``"running"`` and continues
    where it stopped on the next call, so a caller can poll a termination condition.

    Parameters
    ----------
    free_layers
        Boolean ``(L, H, W)``: ``L == 1`` (validity independent of heading) or
        ``L == headings`` (layer j: a robot centred in cell (x, y) with heading j's yaw is
        collision-free).
    goals
        ``(G, 2)`` goal cells ``(x, y)``; any heading at a goal cell ends the search.
    headings
        8 or 16 (see :func:`lattice_moves`).
    k
        Penalty scale of the shifted eq. 5 turn cost (>= 0).
    diagonal
        The diagonal rule (see :func:`plan`); knight moves always need the two cells they cross.

    A move j from cell c with incoming heading a to c + d_j is valid when its target and
    swept cells are free in layer j and, with per-heading layers, c is free in every layer on
    the shorter arc from a to j (a rotation in place; a reversal turns counter-clockwise).
    """

    def __init__(self, free_layers: np.ndarray, goals, *, headings: int = 8, k: float = 2.0,
                 diagonal: Diagonal = "no-corner-cutting"):
        layers = np.asarray(free_layers)
        if layers.ndim == 2:
            layers = layers[None]
        if layers.ndim != 3 or layers.shape[1] < 1 or layers.shape[2] < 1:
            raise PlanningError(f"free_layers must be (L, H, W), got shape {layers.shape}")
        moves = lattice_moves(headings)
        m = len(moves)
        if layers.shape[0] not in (1, m):
            raise PlanningError(f"free_layers must have 1 or {m} layers, got {layers.shape[0]}")
        self.k = _check_k(k)
        _choice(diagonal, _DIAGONALS, "diagonal")
        self.headings = m
        self.height, self.width = layers.shape[1:]
        self._moves = moves
        padded = np.pad(layers.astype(bool), ((0, 0), (K.PAD, K.PAD), (K.PAD, K.PAD)))
        self._wp = wp = padded.shape[2]
        self._layers = np.ascontiguousarray(padded.reshape(len(padded), -1).astype(np.uint8))
        self._free_any = np.ascontiguousarray(self._layers.max(axis=0))
        self._per_heading = self._layers.shape[0] == m and m > 1 and not np.array_equal(
            self._layers.min(axis=0), self._free_any)
        goals = np.asarray(goals, dtype=np.int64).reshape(-1, 2)
        if len(goals) == 0:
            raise PlanningError("at least one goal cell is needed")
        for gx, gy in goals:
            if not (0 <= gx < self.width and 0 <= gy < self.height):
                raise PlanningError(f"goal ({gx}, {gy}) is outside the {self.width} x "
                                    f"{self.height} map")
        self._goal_flat = (goals[:, 1] + K.PAD) * wp + goals[:, 0] + K.PAD
        self._goal_mask = np.zeros(self._free_any.shape, np.uint8)
        self._goal_mask[self._goal_flat] = 1
        self._goal_xy = (int(goals[0, 0] + K.PAD), int(goals[0, 1] + K.PAD))
        self._use_lb = len(goals) == 1

        sweep, sweep_n = _sweeps(moves, diagonal == "corner-cutting")
        self._offs = moves[:, 1] * wp + moves[:, 0]
        self._mdx = np.ascontiguousarray(moves[:, 0])
        self._mdy = np.ascontiguousarray(moves[:, 1])
        self._sweep = sweep[:, :, 1] * wp + sweep[:, :, 0]
        self._sweep_n = sweep_n
        self._lens = np.linalg.norm(moves, axis=1)
        self._turn, self._lb = _turn_tables(m, self.k)

        n_cells = self._free_any.shape[0]
        self._shift = m.bit_length() - 1  # state = cell * m + heading, m a power of two
        self._n_states = n_states = n_cells * m
        # np.zeros maps lazily-zeroed pages: only the states the search touches cost anything
        self._st = np.zeros(n_states, np.uint8)
        self._g = _aligned_empty(n_states)
        self._vdone = np.zeros(n_cells, np.uint8)
        self._bstate = np.zeros(n_cells, np.uint8)
        self._bg = np.empty(n_cells, np.float64)
        self._heap = K.new_heap()
        self._bheap = K.new_heap()
        self._counters = np.zeros(7, np.int64)
        self._stack = np.empty(256, np.int64)  # the lattice's fast stack, kept between runs
        self._f_last = np.array([-np.inf])
        self._counters[4] = -1
        self._counters[5] = -1
        self._best = np.array([np.inf])
        self._target = None  # the backward search aims at the first start
        self._status = "running"
        self._virtual: set[int] = set()  # ids of the starts without heading
        self._pending_goals = [g for g in self._goal_flat if self._free_any[g]]

    # -- setup --
    def add_start(self, x: int, y: int, heading: int = -1) -> None:
        """Add a start cell; ``heading`` is the incoming heading index or -1 for none."""
        if not (0 <= x < self.width and 0 <= y < self.height):
            raise PlanningError(f"start ({x}, {y}) is outside the {self.width} x {self.height} map")
        if not (-1 <= heading < self.headings):
            raise PlanningError(f"start heading must be -1 or in [0, {self.headings}), got "
                                f"{heading}")
        c = (y + K.PAD) * self._wp + x + K.PAD
        layer = heading if (self._per_heading and heading >= 0) else 0
        if self._layers[layer, c] == 0 and (heading >= 0 or self._free_any[c] == 0):
            raise PlanningError(f"start ({x}, {y}) is in collision")
        if self._target is None:
            self._target = (c % self._wp, c // self._wp)
            self._seed_backward()
        if heading < 0:
            s = self._n_states + c  # no state of the array: see _kernels.FROM_START
            if s in self._virtual:
                return
            self._virtual.add(s)
        else:
            s = (c << self._shift) + heading
            if self._st[s] != K.UNSEEN:
                return
            self._g[s] = 0.0
            self._st[s] = (K.IS_START << 2) | K.OPEN
        # Key 0: a start is expanded first anyway, and its distance to the goal is left to
        # run(), which computes distances within its budget (the backward search to a far
        # start is most of a search's work).
        self._heap, self._counters[0] = K.heap_push(self._heap, self._counters[0], 0.0, -0.0, s)
        dist = K._octile(c % self._wp - self._goal_xy[0], c // self._wp - self._goal_xy[1])
        if dist < self._best[0]:
            self._best[0] = dist
            self._counters[5] = s

    def _seed_backward(self) -> None:
        tx, ty = self._target
        for gflat in self._pending_goals:
            self._bg[gflat] = 0.0
            self._bstate[gflat] = K.OPEN
            h = K._octile(gflat % self._wp - tx, gflat // self._wp - ty)
            self._bheap, self._counters[1] = K.heap_push(self._bheap, self._counters[1], h,
                                                         -0.0, gflat)

    # -- search --
    def run(self, max_expansions: int | None = None) -> str:
        """Expand up to ``max_expansions`` states (all needed if None).

        Returns ``"found"``, ``"failed"`` (no path exists) or ``"running"`` (budget used up).
        """
        if self._target is None:
            raise PlanningError("add_start() must be called before run()")
        if self._status != "running":
            return self._status
        budget = -1 if max_expansions is None else max(int(max_expansions), 1)
        status, self._heap, self._bheap, self._stack = K.lattice_run(
            budget, self._layers, self._free_any, self._wp, self._goal_mask,
            self._goal_xy[0], self._goal_xy[1], self._use_lb, self._offs, self._mdx, self._mdy,
            self._lens, self._sweep, self._sweep_n, self._turn, self._lb, self._per_heading,
            self._shift, self._st, self._g, self._vdone, self._heap, self._stack, self._f_last,
            self._bstate, self._bg,
            self._bheap, self._counters, self._best, self._target[0], self._target[1])
        self._status = {K.RUNNING: "running", K.FOUND: "found", K.FAILED: "failed"}[status]
        return self._status

    @property
    def expansions(self) -> int:
        """Lattice states closed so far."""
        return int(self._counters[2])

    @property
    def backward_expansions(self) -> int:
        """Cells closed so far by the backward search for the exact distances to the goal."""
        return int(self._counters[3])

    def _decode(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        states = np.asarray(states, np.int64)
        virtual = states >= self._n_states
        c = np.where(virtual, states - self._n_states, states >> self._shift)
        h = np.where(virtual, -1, states & (self.headings - 1))
        cells = np.stack([c % self._wp - K.PAD, c // self._wp - K.PAD], axis=1).astype(np.int64)
        return cells, h.astype(np.int64)

    def result(self) -> LatticeResult:
        """The path found, or the best partial path (``approximate=True``), or empty."""
        found = self._status == "found"
        end = self._counters[4] if found else self._counters[5]
        if end < 0:
            empty = np.zeros((0, 2), np.int64)
            return LatticeResult(False, False, empty, np.zeros(0, np.int64), math.inf, math.inf,
                                 self.expansions)
        states = K.lattice_trace(self._st, end, self._offs, self._shift)
        cells, heads = self._decode(states)
        length = _polyline_length(cells.astype(float))
        if not found:
            cost = math.inf
        else:
            cost = 0.0 if end >= self._n_states else float(self._g[end])
        return LatticeResult(found, not found, cells, heads, cost, length, self.expansions)

    def explored(self) -> tuple[np.ndarray, np.ndarray]:
        """Closed states ``(K, 3)`` of ``(x, y, heading)`` and each one's parent index into
        them (-1 for a start)."""
        starts = [v for v in sorted(self._virtual) if self._vdone[v - self._n_states]]
        closed = np.concatenate([np.array(starts, np.int64), K.lattice_closed(self._st)])
        cells, heads = self._decode(closed)
        where = {int(s): i for i, s in enumerate(closed)}
        parents = np.array([where.get(int(K.lattice_parent(self._st, s, self._offs, self._shift)),
                                      -1) for s in closed], np.int64)
        return np.column_stack([cells, heads]), parents
