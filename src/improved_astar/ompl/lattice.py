"""The heading lattice laid over an OMPL space, and what the space information says of it.

:class:`Lattice` is the geometry: square cells of side ``resolution`` covering the space's
bounds entirely (``ceil(extent / resolution)`` cells per axis, the grid centred on the bounds,
so every cell centre lies inside them and no strip along an edge is dropped), and the poses of
its states ``(cell, heading)``: the cell centre with the heading's yaw (SE2) or the cell
centre alone (RealVector(2)).

:class:`LatticeValidity` answers, for the lattice search, whether states are valid, and for
the planner whether motions are:

* states lazily, through ``si.satisfiesBounds`` and ``si.isValid`` at their poses, each at
  most once (the search asks only for the states it reads; see
  :class:`~improved_astar.search.lattice.LatticeSearch`). A validity checker that knows the
  whole lattice at once (``lattice_layers(lattice) -> (L, H, W) bool``, which ours have:
  vectorised over the grid, FCL only near obstacles) fills every state in advance instead,
  the same answers;
* motions through ``si.checkMotion`` and, because OMPL samples a motion at its state validity
  checking resolution and can step over a thin obstacle, a dense check of our own at a tenth of
  that resolution along the space's own interpolation; each motion at most once.

Everything here belongs to one problem: the planner drops it on ``clear()`` and whenever the
space information or the problem definition changes.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from ompl import base as ob

from ..errors import ParameterError
from ..maps import GridMap
from ..search.lattice import UNKNOWN
from ..search.moves import heading_yaws
from .spaces import set_state, space_bounds, space_kind

__all__ = ["DENSE_FRACTION", "Lattice", "LatticeValidity", "default_resolution"]

#: Motions are checked densely at this fraction of OMPL's state validity checking resolution.
DENSE_FRACTION = 0.1


def default_resolution(si: ob.SpaceInformation) -> float:
    """The lattice's first resolution when the user sets none (metres).

    The cells of the checker's own grid when it has one (``GridValidityChecker``, or an
    ``FCLValidityChecker`` whose world came from a grid); else the space's longest valid
    segment length as OMPL reports it (``space.getLongestValidSegmentLength()``: the state
    validity checking resolution, 1 % by default, times the space's maximum extent; for SE2
    that extent is the bounds' diagonal plus the yaw's weighted half turn, so 0.157 m in a
    10 x 10 m room, about 90 cells across, where the position alone would give 0.141 m). The
    planner refines (halves) it while the lattice has no path.
    """
    grid = _checker_grid(si)
    if grid is not None:
        return float(grid.resolution)
    step = float(si.getStateSpace().getLongestValidSegmentLength())
    if not (math.isfinite(step) and step > 0):
        (x0, y0), (x1, y1) = space_bounds(si)
        step = max(x1 - x0, y1 - y0) / 100.0
    return step


def _checker_grid(si: ob.SpaceInformation) -> GridMap | None:
    checker = si.getStateValidityChecker()
    grid = getattr(checker, "lattice_grid", None)
    return grid if isinstance(grid, GridMap) else None


@dataclass(frozen=True)
class Lattice:
    """Square cells over the space's bounds, and ``headings`` lattice headings.

    ``origin`` is the world position of the lower-left corner of cell (0, 0); the grid of
    ``width`` x ``height`` cells of side ``resolution`` is centred on the bounds. In SE2 a
    state's validity depends on its heading (``layers == headings``); RealVector(2) states
    have no yaw (one layer).
    """

    origin: tuple[float, float]
    resolution: float
    width: int
    height: int
    headings: int
    se2: bool

    @classmethod
    def over(cls, si: ob.SpaceInformation, resolution: float, headings: int) -> Lattice:
        se2 = space_kind(si) == "se2"
        (x0, y0), (x1, y1) = space_bounds(si)
        if not (math.isfinite(resolution) and resolution > 0):
            raise ParameterError(f"resolution must be a positive number, got {resolution!r}")
        width = max(1, int(math.ceil((x1 - x0) / resolution - 1e-9)))
        height = max(1, int(math.ceil((y1 - y0) / resolution - 1e-9)))
        ox = (x0 + x1) / 2 - width * resolution / 2
        oy = (y0 + y1) / 2 - height * resolution / 2
        return cls((ox, oy), float(resolution), width, height, headings, se2)

    @property
    def cells(self) -> int:
        return self.width * self.height

    @property
    def layers(self) -> int:
        return self.headings if self.se2 else 1

    @property
    def grid(self) -> GridMap:
        """An empty :class:`GridMap` with the lattice's cells (for vectorised checkers)."""
        return GridMap(np.zeros((self.height, self.width), bool), self.resolution, self.origin)

    @functools.cached_property
    def yaws(self) -> tuple[float, ...]:
        """The yaw of each heading (0 for RealVector(2) spaces)."""
        if not self.se2:
            return (0.0,) * self.headings
        return tuple(float(v) for v in heading_yaws(self.headings))

    def yaw(self, heading: int) -> float:
        return self.yaws[heading]

    def centre(self, x: int, y: int) -> tuple[float, float]:
        return (self.origin[0] + (x + 0.5) * self.resolution,
                self.origin[1] + (y + 0.5) * self.resolution)

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        cx = int(math.floor((x - self.origin[0]) / self.resolution))
        cy = int(math.floor((y - self.origin[1]) / self.resolution))
        if 0 <= cx < self.width and 0 <= cy < self.height:
            return cx, cy
        return None

    def refined(self, si: ob.SpaceInformation) -> Lattice:
        """The same lattice at half the resolution."""
        return Lattice.over(si, self.resolution / 2, self.headings)


#: The search's state checks poll the termination condition this often (a condition costs
#: about a tenth of a plain Python check; at 1 ms a check the search stops within 16 ms).
POLL_EVERY = 16


class SearchInterrupted(Exception):
    """The termination condition held during a state check (``LatticeValidity.stop_when``)."""


class LatticeValidity:
    """What ``si`` says of the states and motions of one lattice (see the module docstring).

    ``layers`` is what :class:`~improved_astar.search.lattice.LatticeSearch` starts from:
    every state known (a checker with ``lattice_layers``) or all :data:`UNKNOWN`, with
    ``state_valid`` to find them out. ``state_checks`` and ``motion_checks`` count the calls
    made to ``si.isValid`` and to ``si.checkMotion``.
    """

    def __init__(self, si: ob.SpaceInformation, lattice: Lattice):
        self.si = si
        self.lattice = lattice
        self._checks = [0]  # calls to si.isValid (a list: the closure of state_valid counts)
        self._stop = [None, 0]  # the condition state_valid polls, checks to the next poll
        self.motion_checks = 0
        self._motions: dict[tuple, bool] = {}
        self._state = si.allocState()
        self._other = si.allocState()
        self._between = si.allocState()
        space = si.getStateSpace()
        self._space = space
        self._dense_step = (DENSE_FRACTION * si.getStateValidityCheckingResolution()
                            * space.getMaximumExtent())
        checker = si.getStateValidityChecker()
        layers_of = getattr(checker, "lattice_layers", None)
        if layers_of is not None:
            self.layers = np.asarray(layers_of(lattice.grid, lattice.headings), bool)
            if not lattice.se2:
                self.layers = self.layers[:1]
            self.lazy = False
        else:
            self.layers = np.full((lattice.layers, lattice.height, lattice.width), UNKNOWN,
                                  np.uint8)
            self.lazy = True
        self.state_valid = self._state_valid()

    @property
    def state_checks(self) -> int:
        """Calls made to ``si.isValid`` (the search's and the dense motion checks')."""
        return self._checks[0]

    def stop_when(self, condition) -> None:
        """Make ``state_valid`` poll ``condition`` (a termination condition, or None: never)
        every :data:`POLL_EVERY` checks, the first after POLL_EVERY (so every solve() makes
        progress), and raise :class:`SearchInterrupted` once it holds: the compiled search,
        which calls ``state_valid`` itself, then stops where it is (and resumes there),
        however slow the user's checker."""
        self._stop[:] = [condition, POLL_EVERY]

    # -- states --
    def _state_valid(self):
        """``state_valid(layer, x, y) -> bool``: whether the state of heading ``layer`` at cell
        ``(x, y)`` is valid (the search's ``validity``; cell centres lie inside the bounds by
        construction: only ``si.isValid`` is asked). A closure over what it reads: the search
        calls it for every state it checks, and attribute lookups were a tenth of a call."""
        lat, state, is_valid, checks = self.lattice, self._state, self.si.isValid, self._checks
        stop = self._stop
        (ox, oy), res, yaws, se2 = lat.origin, lat.resolution, lat.yaws, lat.se2
        set_xy, set_yaw = (state.setXY, state.setYaw) if se2 else (None, None)

        def state_valid(layer: int, x: int, y: int) -> bool:
            stop[1] -= 1
            if stop[1] <= 0 and stop[0] is not None:
                stop[1] = POLL_EVERY
                if stop[0]():
                    raise SearchInterrupted
            checks[0] += 1
            px, py = ox + (x + 0.5) * res, oy + (y + 0.5) * res
            if se2:
                set_xy(px, py)
                set_yaw(yaws[layer])
            else:
                state[0], state[1] = px, py
            return is_valid(state)
        return state_valid

    # -- motions --
    def motion_valid(self, a, b) -> bool:
        """Whether the motion from pose ``a`` to pose ``b`` (``(x, y, yaw)``, the space's own
        interpolation) is valid: ``si.checkMotion`` and a dense check at
        :data:`DENSE_FRACTION` of its resolution. Each motion is checked once."""
        key = (tuple(round(float(v), 9) for v in a), tuple(round(float(v), 9) for v in b))
        known = self._motions.get(key)
        if known is not None:
            return known
        sa, sb, between = self._state, self._other, self._between
        se2 = self.lattice.se2
        set_state(sa, *a, se2=se2)
        set_state(sb, *b, se2=se2)
        self.motion_checks += 1
        ok = bool(self.si.isValid(sb) and self.si.checkMotion(sa, sb))
        if ok:
            interpolate, is_valid = self._space.interpolate, self.si.isValid
            steps = int(math.ceil(self._space.distance(sa, sb) / self._dense_step))
            for i in range(1, steps):
                interpolate(sa, sb, i / steps, between)
                if not is_valid(between):
                    ok = False
                    break
            self._checks[0] += i if steps > 1 else 0  # the samples checked
            set_state(sa, *a, se2=se2)  # (interpolate left sa as it was; keep it exact)
        self._motions[key] = ok
        return ok
