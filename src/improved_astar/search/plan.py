"""``plan()``: one call for every grid search of the library, on a
:class:`~improved_astar.maps.GridMap` (8-connected; cells ``(x, y)``, x = column, y = row).

``method="astar"``
    Basic A*, paper eq. 1-2 (:mod:`.astar`): the exact shortest 8-connected path (jump point
    search without corner cutting: the canonical path, diagonal runs first).
``method="textbook"``
    Basic A* as textbooks write it (:mod:`.astar`): every cell a state, open and closed
    lists, ties on f toward the larger g. The same optimal length as ``astar``; which of the
    equally short paths it returns (and so its turns) follows its expansion order.
``method="improved", mode="exact"`` (default)
    The angle-change penalty made exact (:mod:`.lattice`): optimal for
    ``J = length + k * sum of (angleCost(cos theta) - angleCost(1))`` over (cell, heading).
    The shift of eq. 5 keeps every edge cost positive; it differs from the literal sum of
    eq. 5 by ``k * (1 - 2/e)`` per junction, so the literal objective would reward paths for
    having *more* cells, which is not what the penalty is for.
``method="improved", mode="paper"``
    Eq. 3-5 read literally (:mod:`.paper`): the penalty in the priority only.
``method="theta*"``
    Any-angle Theta* (:mod:`.thetastar`).
``method="improved-theta*"``
    Theta* with the angle-change penalty at each vertex of its any-angle path
    (:mod:`.improved_thetastar`): the same J as exact mode over real heading changes, found
    heuristically; Theta* itself at ``k = 0``.
``method="improved-visibility"``
    The same J solved exactly on the visibility graph of cell centres (:mod:`.visibility`),
    for maps of at most ``MAX_VISIBILITY_CELLS`` free cells.

Bad input raises :class:`~improved_astar.errors.PlanningError` (its subclasses
``ParameterError``, ``InvalidStart``, ``InvalidGoal``); an unreachable goal returns
``found=False``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidGoal, InvalidStart, ParameterError
from ..maps import GridMap
from .astar import basic_astar, textbook_astar
from .improved_thetastar import improved_theta_star
from .landmarks import landmarks_for
from .lattice import LatticeSearch, polyline_length
from .options import Diagonal, Heuristic, Method, Mode, SearchOptions
from .padded import cells_of, flat_index, padded_free
from .paper import paper_astar
from .thetastar import theta_star
from .visibility import visibility_search

__all__ = ["PlanResult", "plan"]

# the kernels' heuristic codes (see improved_astar._kernels.grid.estimate)
_HEURISTIC_CODE = {Heuristic.OCTILE: 0, Heuristic.EUCLIDEAN: 1, Heuristic.LANDMARKS: 2}


@dataclass(frozen=True)
class PlanResult:
    """What :func:`plan` returns.

    Attributes
    ----------
    found : bool
        Whether a path was found (also the truth value of the result).
    cells : ndarray, shape (N, 2), int64
        ``(x, y)`` cells from start to goal (waypoints for the Theta*s); ``(0, 2)`` if not
        found.
    path : ndarray, shape (N, 2), float
        The cell centres, map coordinates (cells).
    length : float
        Euclidean length of ``path``, cells (inf if not found).
    cost : float
        What the method minimised: the path length for astar, Theta* and paper mode, the
        objective J for exact mode, improved Theta* and improved-visibility (inf if not
        found).
    expansions : int
        Nodes closed: lattice states for exact mode (without the backward distance search),
        jump points for astar without corner cutting.
    time_s : float
        Wall time of the search, seconds (input validation excluded).
    method, mode, k
        The options used (``mode`` is None unless ``method="improved"``).
    headings : ndarray, shape (N,), int64, or None
        Exact mode: the incoming heading index per cell (-1 at the start).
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

    @classmethod
    def none(cls, method: str, mode: str | None, k: float, expansions: int = 0,
             time_s: float = 0.0) -> PlanResult:
        """The result of a search that found no path."""
        empty = np.zeros((0, 2), np.int64)
        return cls(False, empty, empty.astype(float), math.inf, math.inf, expansions, time_s,
                   method, mode, k)


def _check_cell(grid: GridMap, cell, name: str) -> tuple[int, int]:
    error = InvalidStart if name == "start" else InvalidGoal
    try:
        x, y = cell
    except (TypeError, ValueError):
        raise error(f"{name} must be an (x, y) pair of integers, got {cell!r}") from None
    out = []
    for v in (x, y):
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer, float,
                                                                  np.floating)):
            raise error(f"{name} must be an (x, y) pair of integers, got {cell!r}")
        if isinstance(v, (float, np.floating)) and not (math.isfinite(v) and v == int(v)):
            raise error(f"{name} must be integer cell coordinates, got {cell!r}")
        out.append(int(v))
    x, y = out
    if not grid.in_bounds(x, y):
        raise error(f"{name} ({x}, {y}) is outside the {grid.width} x {grid.height} map")
    if grid.occupancy[y, x]:
        raise error(f"{name} ({x}, {y}) is on an obstacle")
    return x, y


def check_problem(grid: GridMap, start, goal) -> tuple[tuple[int, int], tuple[int, int]]:
    """``(start, goal)`` as integer cells of ``grid``, or the error saying what is wrong."""
    if not isinstance(grid, GridMap):
        raise ParameterError(f"grid must be a GridMap, got {type(grid).__name__}")
    return _check_cell(grid, start, "start"), _check_cell(grid, goal, "goal")


def exact_search(grid: GridMap, start: tuple[int, int], goal: tuple[int, int],
                 opts: SearchOptions, exact_distances: bool = True) -> LatticeSearch:
    """Exact mode's search on ``grid`` (cells checked), its start added."""
    search = LatticeSearch(grid.free[None], [goal], headings=8, k=opts.k,
                           diagonal=opts.diagonal, epsilon=opts.epsilon,
                           exact_distances=exact_distances)
    search.add_start(*start)
    return search


def exact_result(search: LatticeSearch, elapsed: float, opts: SearchOptions) -> PlanResult:
    """What exact mode's ``search`` found, as a :class:`PlanResult` (no partial paths)."""
    res = search.result()
    done = dict(method=Method.IMPROVED.value, mode=Mode.EXACT.value, k=opts.k)
    if not res.found:
        return PlanResult.none(**done, expansions=res.expansions, time_s=elapsed)
    return PlanResult(True, res.cells, res.cells.astype(float) + 0.5, res.length, res.cost,
                      res.expansions, elapsed, headings=res.headings, **done)


def plan(
    grid: GridMap,
    start: tuple[int, int],
    goal: tuple[int, int],
    *,
    method: Method | str = SearchOptions.method,
    k: float = SearchOptions.k,
    mode: Mode | str = SearchOptions.mode,
    diagonal: Diagonal | str = SearchOptions.diagonal,
    heuristic: Heuristic | str = SearchOptions.heuristic,
    epsilon: float = SearchOptions.epsilon,
) -> PlanResult:
    """Plan from ``start`` to ``goal`` (cells ``(x, y)``) on ``grid``.

    Parameters
    ----------
    grid
        The occupancy grid.
    start, goal
        Free cells ``(x, y)`` of ``grid``.
    method, k, mode, diagonal, heuristic, epsilon
        See :class:`~improved_astar.search.options.SearchOptions`: ``astar``, ``improved``
        (the paper's k = 2 by default; ``mode`` ``exact`` or ``paper``), ``textbook`` (basic
        A* over every cell), ``theta*``, ``improved-theta*`` (Theta* with the penalty, scaled
        by ``k``) or ``improved-visibility`` (the same, optimal, for small maps);
        the diagonal rule; ``octile``, ``euclidean`` or ``landmarks`` (astar, textbook and
        paper mode: a per-map differential heuristic built on first use, for maps queried
        many times);
        exact mode's suboptimality bound (J at most epsilon times the optimum).

    Returns
    -------
    PlanResult

    Raises
    ------
    ParameterError, InvalidStart, InvalidGoal
        (all :class:`~improved_astar.errors.PlanningError`) for bad input; an unreachable goal
        is ``found=False``, not an error.

    Examples
    --------
    >>> import numpy as np
    >>> from improved_astar import GridMap
    >>> grid = GridMap(np.zeros((3, 4), bool))
    >>> r = plan(grid, (0, 0), (3, 2), method="astar")
    >>> r.cells.tolist(), round(r.length, 3)
    ([[0, 0], [1, 1], [2, 2], [3, 2]], 3.828)
    """
    opts = SearchOptions(method, k, mode, diagonal, heuristic, epsilon)
    (sx, sy), (gx, gy) = check_problem(grid, start, goal)
    used_mode = opts.mode.value if opts.method is Method.IMPROVED else None
    done = dict(method=opts.method.value, mode=used_mode, k=opts.k)
    free = padded_free(grid)
    wp = free.shape[1]
    t0 = time.perf_counter()

    if opts.method is Method.IMPROVED and opts.mode is Mode.EXACT:
        search = exact_search(grid, (sx, sy), (gx, gy), opts)
        search.run()
        return exact_result(search, time.perf_counter() - t0, opts)

    flat = free.ravel()
    s_idx, g_idx = flat_index(sx, sy, wp), flat_index(gx, gy, wp)
    cut = opts.corner_cutting
    hcode = _HEURISTIC_CODE[opts.heuristic]
    lm = lmg = None
    if opts.heuristic is Heuristic.LANDMARKS:
        marks = landmarks_for(grid, diagonal=opts.diagonal)
        lm, lmg = marks.distances, marks.goal_distances(g_idx)
    if opts.method is Method.TEXTBOOK:
        idx, cost, expansions = textbook_astar(flat, wp, s_idx, g_idx, corner_cutting=cut,
                                               heuristic=hcode, landmarks=lm, landmark_goal=lmg)
    elif opts.method is Method.ASTAR:
        idx, cost, expansions = basic_astar(flat, wp, s_idx, g_idx, corner_cutting=cut,
                                            heuristic=hcode, landmarks=lm, landmark_goal=lmg)
    elif opts.method is Method.THETA_STAR:
        idx, cost, expansions = theta_star(flat, wp, s_idx, g_idx, corner_cutting=cut)
    elif opts.method is Method.IMPROVED_THETA_STAR:
        idx, cost, expansions = improved_theta_star(flat, wp, s_idx, g_idx, corner_cutting=cut,
                                                    k=opts.k)
    elif opts.method is Method.IMPROVED_VISIBILITY:
        idx, cost, expansions = visibility_search(flat, wp, s_idx, g_idx, corner_cutting=cut,
                                                  k=opts.k)
    else:
        idx, cost, expansions = paper_astar(flat, wp, s_idx, g_idx, corner_cutting=cut,
                                            heuristic=hcode, k=opts.k, landmarks=lm,
                                            landmark_goal=lmg)
    elapsed = time.perf_counter() - t0
    cells = cells_of(idx, wp)
    path = cells.astype(float) + 0.5
    found = len(cells) > 0
    length = polyline_length(path) if found else math.inf
    cost = float(cost) if found else math.inf
    if opts.method is Method.IMPROVED:
        cost = length  # paper mode's g is the plain path length
    return PlanResult(found, cells, path, length, cost, int(expansions), elapsed, **done)
