"""OMPL spaces for grid maps, and conversions between OMPL states/paths and NumPy.

* :func:`make_space` builds an ``SE2StateSpace`` or ``RealVectorStateSpace(2)`` bounded by a
  :class:`~improved_astar.maps.GridMap`'s world extent.
* :func:`path_to_array` / :func:`array_to_path` convert between ``og.PathGeometric`` and
  NumPy arrays of world coordinates ``[x, y]`` or ``[x, y, yaw]``.
"""

from __future__ import annotations

import math

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from ..errors import ParameterError
from ..maps import GridMap

__all__ = [
    "array_to_path",
    "make_space",
    "make_state",
    "path_to_array",
    "set_state",
    "space_bounds",
    "space_kind",
    "state_to_array",
]

# -- spaces -------------------------------------------------------------------------------
def make_space(grid: GridMap, kind: str = "se2") -> ob.StateSpace:
    """A state space bounded by ``grid``'s world extent.

    ``kind="se2"``: ``SE2StateSpace`` (x, y in metres, yaw in radians, yaw in [-pi, pi));
    ``kind="r2"``: ``RealVectorStateSpace(2)`` (x, y in metres). The bounds are
    ``origin`` to ``origin + resolution * (width, height)``.
    """
    if kind == "se2":
        space = ob.SE2StateSpace()
    elif kind == "r2":
        space = ob.RealVectorStateSpace(2)
    else:
        raise ParameterError(f"kind must be 'se2' or 'r2', got {kind!r}")
    grid.check_unrotated("make_space")  # RealVectorBounds are axis-aligned
    ox, oy = grid.origin
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, ox)
    bounds.setHigh(0, ox + grid.resolution * grid.width)
    bounds.setLow(1, oy)
    bounds.setHigh(1, oy + grid.resolution * grid.height)
    space.setBounds(bounds)
    return space


def space_kind(space_or_si: ob.StateSpace | ob.SpaceInformation) -> str:
    """``"se2"`` or ``"r2"`` for the spaces this library supports: ``SE2StateSpace`` (not the
    bound subclasses with motions of their own: Dubins, Reeds-Shepp, trochoid) and
    ``RealVectorStateSpace(2)``; :class:`~improved_astar.errors.ParameterError` naming the
    space otherwise."""
    space = space_or_si
    if isinstance(space_or_si, ob.SpaceInformation):
        space = space_or_si.getStateSpace()
    kind = type(space)
    if isinstance(space, ob.SE2StateSpace):
        if kind is not ob.SE2StateSpace and kind.__module__.startswith("ompl"):
            raise ParameterError(
                f"{kind.__name__} has motions of its own (curves, not the straight "
                "translations and rotations in place that improved_astar plans and "
                "smooths); use SE2StateSpace or RealVectorStateSpace(2)")
        return "se2"
    if isinstance(space, ob.RealVectorStateSpace) and space.getDimension() == 2:
        return "r2"
    raise ParameterError(
        f"unsupported state space {kind.__name__}: expected SE2StateSpace or "
        "RealVectorStateSpace(2)"
    )


def space_bounds(space_or_si: ob.StateSpace | ob.SpaceInformation) -> np.ndarray:
    """``[[xmin, ymin], [xmax, ymax]]`` of a supported space, in metres."""
    space = space_or_si
    if isinstance(space_or_si, ob.SpaceInformation):
        space = space_or_si.getStateSpace()
    space_kind(space)
    b = space.getBounds()
    return np.array([list(b.low)[:2], list(b.high)[:2]], dtype=float)


# -- states and paths ---------------------------------------------------------------------
def make_state(si: ob.SpaceInformation, x: float, y: float, yaw: float = 0.0) -> ob.State:
    """A new state of ``si`` at world ``(x, y)`` (metres) with ``yaw`` (radians, SE2 only)."""
    state = si.allocState()
    set_state(state, x, y, yaw, se2=space_kind(si) == "se2")
    return state


def set_state(state: ob.State, x: float, y: float, yaw: float = 0.0, *, se2: bool) -> None:
    """Write ``(x, y[, yaw])`` into an SE2 (``se2=True``) or RealVector(2) state."""
    if se2:
        state.setXY(float(x), float(y))
        # SE2 yaw lives in [-pi, pi]; wrap (only when needed, to keep exact values)
        if not -math.pi <= yaw <= math.pi:
            yaw = math.atan2(math.sin(yaw), math.cos(yaw))
        state.setYaw(float(yaw))
    else:
        state[0] = float(x)
        state[1] = float(y)


def state_to_array(state: ob.State) -> np.ndarray:
    """``[x, y, yaw]`` of an SE2 state or ``[x, y]`` of a RealVector(2) state (world units)."""
    if isinstance(state, ob.SE2StateType):
        return np.array([state.getX(), state.getY(), state.getYaw()])
    return np.array([state[0], state[1]])


def path_to_array(path: og.PathGeometric) -> np.ndarray:
    """The states of ``path`` as float world coordinates.

    Returns ``(N, 3)`` ``[x, y, yaw]`` for SE2 paths, ``(N, 2)`` ``[x, y]`` for RealVector(2)
    paths (``N`` = ``path.getStateCount()``; an empty path gives shape ``(0, 2)``).
    """
    n = path.getStateCount()
    if n == 0:
        return np.zeros((0, 2))
    return np.array([state_to_array(path.getState(i)) for i in range(n)], dtype=float)


def array_to_path(si: ob.SpaceInformation, array: np.ndarray) -> og.PathGeometric:
    """A ``PathGeometric`` of ``si`` through the world points of ``array``.

    ``array`` is ``(N, 2)`` ``[x, y]`` or ``(N, 3)`` ``[x, y, yaw]``. For an SE2 space and
    ``(N, 2)`` input, each state's yaw is the direction of its outgoing segment (the last
    state keeps the previous yaw; repeated points keep the previous yaw too). For a
    RealVector(2) space a yaw column is ignored.
    """
    pts = np.asarray(array, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ParameterError(f"array must have shape (N, 2) or (N, 3), got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ParameterError("array contains NaN or infinite values")
    se2 = space_kind(si) == "se2"
    if se2 and pts.shape[1] == 2:
        yaw = _yaw_along(pts)
    elif se2:
        yaw = pts[:, 2]
    else:
        yaw = np.zeros(len(pts))
    path = og.PathGeometric(si)
    state = si.allocState()
    for (x, y), a in zip(pts[:, :2], yaw, strict=True):
        set_state(state, x, y, a, se2=se2)
        path.append(state)  # append copies the state
    return path


def _yaw_along(pts: np.ndarray) -> np.ndarray:
    """Yaw (radians) of each point's outgoing segment; zero-length segments keep the last."""
    n = len(pts)
    yaw = np.zeros(n)
    last = 0.0
    seen = False
    d = np.diff(pts[:, :2], axis=0)
    for i in range(n - 1):
        if np.hypot(*d[i]) > 1e-12:
            last = math.atan2(d[i, 1], d[i, 0])
            if not seen:
                yaw[:i] = last  # leading repeated points face the first motion
                seen = True
        yaw[i] = last
    if n:
        yaw[n - 1] = last
    return yaw
