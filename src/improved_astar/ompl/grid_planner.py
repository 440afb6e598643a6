"""The grid searches of :func:`improved_astar.search.plan` as an ``ompl.base.Planner``, so basic
A*, improved A* (paper or exact mode), Theta*, improved Theta* and the visibility search run
through ``ompl.tools.Benchmark`` beside OMPL's planners and land in the same log.

A point robot on the occupancy grid: the start and goal states are snapped to their cells, the
path is the search's cell-centre (or any-angle) polyline in world coordinates. ``plan`` runs to
completion (it is fast on the grids this targets); the termination condition is checked
before it starts, so an already expired condition gives TIMEOUT.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from ompl import base as ob

from ..errors import PlanningError
from ..maps import GridMap
from ..search.plan import plan
from .spaces import array_to_path, space_kind, state_to_array

__all__ = ["GridSearchPlanner"]

_Status = ob.PlannerStatus.PlannerStatusType


class GridSearchPlanner(ob.Planner):
    """``search.plan(grid, start, goal, **plan_kwargs)`` behind OMPL's planner interface.

    Parameters
    ----------
    si
        Space information over ``grid`` (``make_space_information(grid, ...)``, SE2 or R2).
    grid
        The occupancy grid the search runs on.
    name
        Planner name in benchmark logs.
    plan_kwargs
        Keyword arguments of :func:`improved_astar.search.plan` (``method``, ``k``, ...).

    After a run, ``last_error`` holds the message of an exception raised by the search (the
    run then reports CRASH instead of tearing down the benchmark), else None.
    """

    def __init__(self, si: ob.SpaceInformation, grid: GridMap, name: str = "GridSearch",
                 **plan_kwargs: Any):
        super().__init__(si, name)
        space_kind(si)  # rejects unsupported spaces early, with a clear error
        self._grid = grid
        self._kwargs = dict(plan_kwargs)
        self.last_error: str | None = None

    def _cell(self, state) -> tuple[int, int] | None:
        x, y = state_to_array(state)[:2]
        mx, my = self._grid.to_map(np.array([[x, y]]))[0]
        if not (math.isfinite(mx) and math.isfinite(my)):
            return None
        cx, cy = int(math.floor(mx)), int(math.floor(my))
        return (cx, cy) if self._grid.is_free(cx, cy) else None

    def solve(self, ptc) -> ob.PlannerStatus:
        self.last_error = None
        try:
            pdef = self.getProblemDefinition()
            start_state = self.getPlannerInputStates().nextStart()
            if start_state is None:
                return ob.PlannerStatus(_Status.INVALID_START)
            start = self._cell(start_state)
            if start is None:
                return ob.PlannerStatus(_Status.INVALID_START)
            goal_obj = pdef.getGoal()
            if not isinstance(goal_obj, ob.GoalState):
                return ob.PlannerStatus(_Status.UNRECOGNIZED_GOAL_TYPE)
            goal = self._cell(goal_obj.getState())
            if goal is None:
                return ob.PlannerStatus(_Status.INVALID_GOAL)
            if ptc():
                return ob.PlannerStatus(_Status.TIMEOUT)
            try:
                result = plan(self._grid, start, goal, **self._kwargs)
            except PlanningError as exc:
                self.last_error = str(exc)
                return ob.PlannerStatus(_Status.CRASH)
            if not result.found:
                return ob.PlannerStatus(_Status.INFEASIBLE)
            world = self._grid.to_world(result.path)
            path = array_to_path(self.getSpaceInformation(), world)
            pdef.addSolutionPath(path)
            return ob.PlannerStatus(_Status.EXACT_SOLUTION)
        except Exception as exc:  # a bug must fail this run, not the whole sweep
            self.last_error = f"{type(exc).__name__}: {exc}"
            return ob.PlannerStatus(_Status.CRASH)

    def clear(self) -> None:
        # super().clear() resets the planner input states; without it the next benchmark
        # run sees no start state (see docs on the OMPL wheel)
        super().clear()
