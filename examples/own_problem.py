"""Your own OMPL problem in the benchmark harness: a 20 m x 20 m yard with round and
rectangular obstacles given analytically (no grid), a 0.3 m disc robot on SE2.

Benchmark it beside our planners (from the repository root)::

    improved-astar bench --problems examples/own_problem.py:problem \
        --planners improved_lattice_k2 rrtconnect rrtstar prm \
        --pipelines none reduceVertices rk4 reduceVertices+rk4 --runs 5 --out results/own

``problem()`` returns what the harness needs: an ``og.SimpleSetup`` ready to solve, and the
world for the harness's metrics, here a clearance function (the exact distance to the
nearest obstacle). Without it the run still works; the clearance columns are then NULL.
``python examples/own_problem.py`` solves it once with RRTConnect.
"""

from __future__ import annotations

import numpy as np
from ompl import base as ob
from ompl import geometric as og

SIZE = 20.0  # metres, the yard is [0, SIZE]^2
ROBOT_RADIUS = 0.3
#: discs: centre x, centre y, radius (m)
DISCS = np.array([[5.0, 4.0, 2.0], [10.0, 11.0, 3.0], [15.5, 5.0, 1.6], [4.5, 13.5, 2.2],
                  [15.0, 16.0, 1.8]])
#: axis-aligned boxes: x0, y0, x1, y1 (m)
BOXES = np.array([[8.0, 0.0, 9.0, 6.5], [12.0, 17.0, 20.0, 17.8]])
START = (1.0, 1.0, 0.0)  # x, y, yaw
GOAL = (19.0, 19.0, 0.0)


def clearance(points) -> np.ndarray:
    """Exact distance (m) from each point ``(N, 2)`` to the nearest obstacle, negative inside
    one: the minimum of the discs' and boxes' signed distances (a 1-Lipschitz function)."""
    p = np.atleast_2d(np.asarray(points, float))[:, :2]
    disc = np.linalg.norm(p[:, None, :] - DISCS[None, :, :2], axis=2) - DISCS[None, :, 2]
    centre = (BOXES[:, :2] + BOXES[:, 2:]) / 2
    half = (BOXES[:, 2:] - BOXES[:, :2]) / 2
    q = np.abs(p[:, None, :] - centre[None]) - half[None]  # the box signed distance
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=2)
    inside = np.minimum(q.max(axis=2), 0.0)
    return np.minimum(disc.min(axis=1), (outside + inside).min(axis=1))


def _disc_free(x: float, y: float) -> bool:
    """The validity check of one state, in plain Python (OMPL calls it thousands of times:
    NumPy's per-call overhead would dominate)."""
    r = ROBOT_RADIUS
    for cx, cy, radius in _DISCS:
        if (x - cx) ** 2 + (y - cy) ** 2 <= (radius + r) ** 2:
            return False
    for x0, y0, x1, y1 in _BOXES:
        dx = max(x0 - x, 0.0, x - x1)
        dy = max(y0 - y, 0.0, y - y1)
        if dx * dx + dy * dy <= r * r:
            return False
    return True


_DISCS = DISCS.tolist()
_BOXES = BOXES.tolist()


def problem():
    """The problem, ready to solve, and the clearance function for the metrics."""
    space = ob.SE2StateSpace()
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(SIZE)
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    # the disc is free when its centre is farther than its radius from every obstacle
    setup.setStateValidityChecker(lambda state: _disc_free(state.getX(), state.getY()))
    # Motions are checked at OMPL's default spacing, 1 % of the space's extent (0.3 m): far
    # below the thinnest obstacle (0.8 m), and between two valid states a motion can cut at
    # most r - sqrt(r^2 - (0.15 m)^2) = 4 cm into the disc's clearance at a box corner (at
    # 2 %, 0.6 m, it could cut 27 cm of the 30).
    start, goal = space.allocState(), space.allocState()
    for state, (x, y, yaw) in ((start, START), (goal, GOAL)):
        state.setXY(x, y)
        state.setYaw(yaw)
    setup.setStartAndGoalStates(start, goal)
    return setup, clearance


def main() -> None:
    """Solve the problem once with RRTConnect (the objects stay local: OMPL objects holding a
    Python checker left in module globals make the wheel report leaks at exit)."""
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    ss, _ = problem()
    ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
    if ss.solve(1.0):
        path = ss.getSolutionPath()
        print(f"RRTConnect: {path.getStateCount()} states, {path.length():.2f} m")


if __name__ == "__main__":
    main()
