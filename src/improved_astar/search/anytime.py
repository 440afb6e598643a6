"""Anytime exact mode: a first path fast, then better ones with their proven bounds.

:func:`plan_anytime` is restarting weighted A* (Richter, Thayer & Ruml 2010; an alternative
to ARA*, Likhachev et al. 2003, that they found as good or better): a weighted search with
bound epsilon, then the same search again with a smaller one, down to 1 (optimal) or until
the budget ends. Each round reuses what the earlier ones computed (the backward distance
search that gives the heuristic, and with a lazy lattice the validity found out) and starts
the forward search afresh. A round's path has J at most epsilon times the optimum, so the
best path so far is within the bound of the last round finished.

Rounds with a bound of :data:`EXACT_DISTANCES_BELOW` or more use the octile distance in the
heuristic, not the exact obstacle-aware one: a strongly weighted search runs straight at the
goal, and the backward search for exact distances would cost more than the whole round (on
the 1000² random map, bound 3: 7 ms against 95 ms, and a better path; bound 1.25: 149 ms
with exact distances against 442 ms without).

The schedule halves the excess: ``1 + (epsilon - 1) / 2`` after each round, 1 once that is
below :data:`LAST_STEP` (3, 2, 1.5, 1.25, 1.125, 1 from 3).
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass

from ..errors import ParameterError
from ..maps import GridMap
from .options import DEFAULT_ANYTIME_EPSILON, DEFAULT_K, Diagonal, Method, Mode, SearchOptions
from .plan import PlanResult, check_problem, exact_result, exact_search

__all__ = ["EXACT_DISTANCES_BELOW", "LAST_STEP", "AnytimeSolution", "epsilon_schedule",
           "plan_anytime"]

#: Below this bound the next round is the optimal one.
LAST_STEP = 1.1
#: Rounds with a smaller bound use the exact distances in the heuristic.
EXACT_DISTANCES_BELOW = 1.5
_CHUNK = 20_000  # expansions between looks at the clock


@dataclass(frozen=True)
class AnytimeSolution:
    """One round of :func:`plan_anytime`.

    Attributes
    ----------
    result : PlanResult
        The best path so far (exact mode's result; ``cost`` is its J).
    bound : float
        The round's epsilon, proven: ``result.cost`` is at most ``bound`` times the optimal
        J (1: optimal).
    elapsed_s : float
        Wall time since the call started, seconds.
    expansions : int
        What every round so far expanded: lattice states and the backward distance
        search's cells (the work ``max_expansions`` counts).
    """

    result: PlanResult
    bound: float
    elapsed_s: float
    expansions: int


def epsilon_schedule(initial: float) -> list[float]:
    """The bounds of the rounds from ``initial`` down to 1 (see the module docstring)."""
    eps = SearchOptions.check("epsilon", initial)
    out = [eps]
    while eps > 1.0:
        eps = 1.0 + (eps - 1.0) / 2
        if eps < LAST_STEP:
            eps = 1.0
        out.append(eps)
    return out


def plan_anytime(grid: GridMap, start: tuple[int, int], goal: tuple[int, int], *,
                 k: float = DEFAULT_K, diagonal: Diagonal | str = SearchOptions.diagonal,
                 epsilon: float = DEFAULT_ANYTIME_EPSILON, seconds: float | None = None,
                 max_expansions: int | None = None) -> Iterator[AnytimeSolution]:
    """Exact mode, anytime: yields an :class:`AnytimeSolution` after every round that ends
    within the budget, each with a tighter bound (the last one, if the budget allows, is the
    optimum with bound 1).

    Parameters
    ----------
    grid, start, goal, k, diagonal
        As for :func:`~improved_astar.search.plan.plan` (exact mode).
    epsilon
        The first round's bound (>= 1; default :data:`DEFAULT_ANYTIME_EPSILON`).
    seconds, max_expansions
        The budget (wall time from the call; lattice expansions over all rounds, backward
        ones included); None: no limit. A round the budget cuts short yields nothing.

    Yields nothing when the goal is unreachable. Raises what :func:`plan` raises for bad
    input.

    Examples
    --------
    >>> import numpy as np
    >>> from improved_astar import GridMap
    >>> grid = GridMap(np.zeros((20, 30), bool))
    >>> rounds = list(plan_anytime(grid, (0, 0), (29, 19), epsilon=2.0))
    >>> [r.bound for r in rounds]
    [2.0, 1.5, 1.25, 1.125, 1.0]
    >>> rounds[-1].result.cost <= rounds[0].result.cost
    True
    """
    opts = SearchOptions(Method.IMPROVED, k, Mode.EXACT, diagonal, epsilon=epsilon)
    if seconds is not None and not (isinstance(seconds, int | float) and seconds >= 0):
        raise ParameterError(f"seconds must be a number >= 0 or None, got {seconds!r}")
    if max_expansions is not None and not (isinstance(max_expansions, int)
                                           and max_expansions >= 0):
        raise ParameterError(f"max_expansions must be an integer >= 0 or None, got "
                             f"{max_expansions!r}")
    s, g = check_problem(grid, start, goal)
    t0 = time.perf_counter()
    deadline = math.inf if seconds is None else t0 + seconds
    search = None
    best: PlanResult | None = None
    for eps in epsilon_schedule(opts.epsilon):
        exact = eps < EXACT_DISTANCES_BELOW
        if search is None:
            search = exact_search(grid, s, g, opts, exact_distances=exact)
        else:
            search.restart(eps, exact_distances=exact)
            search.add_start(*s)
        round_t0 = time.perf_counter()
        status = "running"
        while status == "running":
            chunk = None if seconds is None and max_expansions is None else _CHUNK
            if max_expansions is not None:
                left = max_expansions - search.total_expansions - search.backward_expansions
                if left <= 0:
                    return
                chunk = min(chunk, left)
            if time.perf_counter() >= deadline:
                return
            # (a bounded run computes the successors' distances before each expansion, which
            # costs more backward expansions: without a budget the search runs unbounded)
            status = search.run(max_expansions=chunk)
        if status == "failed":
            return  # unreachable: every round would say so
        now = time.perf_counter()
        res = exact_result(search, now - round_t0, opts)
        if best is None or res.cost < best.cost:
            best = res
        yield AnytimeSolution(best, eps, now - t0,
                              search.total_expansions + search.backward_expansions)
