"""OMPL state validity checkers: :class:`GridValidityChecker` (a point robot on a grid's
cells, the default of :func:`~improved_astar.ompl.space_information.make_space_information`)
and :class:`FCLValidityChecker` (a real robot footprint against an FCL
:class:`~improved_astar.ompl.collision.CollisionWorld`, with a real ``clearance()``).

Neither keeps a reference to the space information (it owns them); bounds are copied. Both
also answer for a whole lattice at once (``lattice_layers``: the same answers as ``isValid``
at every cell centre and heading, vectorised) and name the grid they know (``lattice_grid``),
which :class:`~improved_astar.ompl.planner.ImprovedAStar` uses instead of asking state by
state.
"""

from __future__ import annotations

import numpy as np
from ompl import base as ob

from ..errors import ParameterError
from ..maps import GridMap
from .collision import CollisionWorld, Footprint
from .occupancy import free_layers
from .spaces import space_bounds, space_kind

__all__ = ["FCLValidityChecker", "GridValidityChecker"]


class GridValidityChecker(ob.StateValidityChecker):
    """A point robot on a :class:`GridMap`: a state is valid when it is inside the map and its
    cell is free. The default checker of :func:`make_space_information`; for real footprints
    use :class:`FCLValidityChecker`.
    """

    def __init__(self, si: ob.SpaceInformation, grid: GridMap):
        super().__init__(si)
        grid.check_unrotated("GridValidityChecker")  # cells by (x - origin) / resolution
        # No reference to ``si`` is kept: si owns this checker.
        self._grid = grid
        self._se2 = space_kind(si) == "se2"

    def isValid(self, state: ob.State) -> bool:
        if self._se2:
            x, y = state.getX(), state.getY()
        else:
            x, y = state[0], state[1]
        g = self._grid
        mx = (x - g.origin[0]) / g.resolution
        my = (y - g.origin[1]) / g.resolution
        if not (0.0 <= mx < g.width and 0.0 <= my < g.height):
            return False
        return not bool(g.occupancy[int(my), int(mx)])

    @property
    def lattice_grid(self) -> GridMap:
        return self._grid

    def lattice_layers(self, lattice: GridMap, headings: int) -> np.ndarray:
        """``(1, H, W)``: :meth:`isValid` at every cell centre of ``lattice`` (any yaw)."""
        g = self._grid
        xs = lattice.origin[0] + (np.arange(lattice.width) + 0.5) * lattice.resolution
        ys = lattice.origin[1] + (np.arange(lattice.height) + 0.5) * lattice.resolution
        mx = (xs - g.origin[0]) / g.resolution
        my = (ys - g.origin[1]) / g.resolution
        inside = ((my >= 0) & (my < g.height))[:, None] & ((mx >= 0) & (mx < g.width))[None, :]
        ix = np.clip(np.floor(mx).astype(np.int64), 0, g.width - 1)
        iy = np.clip(np.floor(my).astype(np.int64), 0, g.height - 1)
        return (inside & ~g.occupancy[iy[:, None], ix[None, :]])[None]


class FCLValidityChecker(ob.StateValidityChecker):
    """An OMPL validity checker: ``footprint`` posed by the state, tested against ``world``.

    Works for SE2 states, and for RealVector(2) states with a point or circle footprint.
    A state whose (x, y) is outside the space's bounds is invalid. ``clearance(state)`` is
    the distance in metres to the nearest obstacle (0 in collision), so PathGeometric
    ``clearance()`` and benchmark logs report real values.

    Note: ``StateValidityCheckerSpecs`` cannot be set from Python in the ompl 2.0.1 wheel
    (``getSpecs()`` returns a copy), so OMPL's ``clearanceComputationType`` stays ``NONE``;
    OMPL still calls :meth:`clearance` for path clearance and benchmark logs.
    """

    def __init__(self, si: ob.SpaceInformation, world: CollisionWorld, footprint: Footprint):
        super().__init__(si)
        kind = space_kind(si)
        if kind == "r2" and not footprint.rotation_invariant:
            raise ParameterError(
                f"a {footprint.kind} footprint needs an SE2 space (its validity depends on yaw)"
            )
        # No reference to si is kept (si owns this checker); the bounds are copied.
        (self._x0, self._y0), (self._x1, self._y1) = space_bounds(si)
        self._se2 = kind == "se2"
        self.world = world
        self.footprint = footprint
        self._robot = world.robot(footprint)

    def _pose(self, state: ob.State) -> tuple[float, float, float] | None:
        if self._se2:
            x, y, yaw = state.getX(), state.getY(), state.getYaw()
        else:
            x, y, yaw = state[0], state[1], 0.0
        if not (self._x0 <= x <= self._x1 and self._y0 <= y <= self._y1):
            return None
        return x, y, yaw

    def isValid(self, state: ob.State) -> bool:
        pose = self._pose(state)
        return pose is not None and not self._robot.collides(*pose)

    def clearance(self, state: ob.State) -> float:
        pose = self._pose(state)
        return 0.0 if pose is None else self._robot.distance(*pose)

    @property
    def lattice_grid(self) -> GridMap | None:
        return self.world.grid

    def lattice_layers(self, lattice: GridMap, headings: int) -> np.ndarray:
        """``(L, H, W)``: :meth:`isValid` at every cell centre of ``lattice`` and heading (L = 1
        for point and circle footprints), from :func:`free_layers` (FCL only near
        obstacles)."""
        own = self.world.grid
        same = own is not None and own.shape == lattice.shape and np.isclose(
            own.resolution, lattice.resolution) and np.allclose(own.origin, lattice.origin)
        layers = free_layers(self.world, self.footprint, headings,
                             grid=own if same else lattice)
        xs = lattice.origin[0] + (np.arange(lattice.width) + 0.5) * lattice.resolution
        ys = lattice.origin[1] + (np.arange(lattice.height) + 0.5) * lattice.resolution
        inside = (((ys >= self._y0) & (ys <= self._y1))[:, None]
                  & ((xs >= self._x0) & (xs <= self._x1))[None, :])
        return layers & inside[None]
