"""``ImprovedAStar``: the improved A* as an OMPL planner over a discretised SE2 lattice.

The planner searches :class:`~improved_astar.search.LatticeSearch` (cells x incoming
headings, the angle-change penalty in the path cost) and returns an ``og.PathGeometric``
whose every segment is a pure translation (yaw along the motion) or a pure rotation in
place, which is exactly what the lattice validated. Every segment is then re-checked with
``si.checkMotion``; a lattice move or rotation that fails is removed from the lattice and
the search repeated, so a returned exact path always passes ``path.check()``.

Lattice geometry: the cells of the checker's grid for :class:`FCLValidityChecker` worlds
built from a grid and for :class:`GridValidityChecker`, else a grid over the space's bounds
with cell size ``resolution``. Occupancy per heading comes from
:func:`~improved_astar.ompl.occupancy.free_layers` (FCL only near obstacles) for our checker, or
from ``si.isValid`` at every cell centre and heading for any other checker.

OMPL wheel limits (ompl 2.0.1): a Python ``getPlannerData`` override crashes the
interpreter when C++ (SimpleSetup, Benchmark) calls it, so the explored lattice is available
from :meth:`ImprovedAStar.lattice_planner_data` instead; planner parameters cannot be
declared (``ParamSet`` is not bound), so ``k`` and ``headings`` are part of the planner's
name and thus of benchmark logs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from .._enum import choice
from ..errors import InvalidGoal, InvalidStart, ParameterError
from ..maps import GridMap
from ..search.lattice import LatticeResult, LatticeSearch
from ..search.moves import heading_yaws, lattice_moves
from ..search.options import DEFAULT_K, Diagonal, penalty_scale
from .occupancy import free_layers
from .spaces import array_to_path, space_bounds, space_kind
from .validity import FCLValidityChecker, GridValidityChecker

__all__ = ["ImprovedAStar", "LatticeAStar"]

_STATUS = ob.PlannerStatus
_GENERIC_CELLS = 128  # cells along the longer side when nothing defines the lattice


@dataclass
class SolveStats:
    """What the last :meth:`ImprovedAStar.solve` did (times in seconds)."""

    precompute_s: float = 0.0
    search_s: float = 0.0
    total_s: float = 0.0
    expansions: int = 0
    repairs: int = 0
    lattice_cost: float = math.inf
    lattice_length: float = math.inf
    status: str = ""
    lattice_cells: tuple[int, int] = (0, 0)
    layers: int = 0
    notes: list[str] = field(default_factory=list)


@dataclass
class _Start:
    state: np.ndarray  # [x, y, yaw]
    cell: tuple[int, int]
    heading: int


@dataclass
class _Goal:
    cell: tuple[int, int]
    anchor: np.ndarray | None  # exact goal state [x, y, yaw] to finish at, or None
    yaw: float | None  # yaw to rotate to at the cell centre (None: keep the arrival yaw)


class ImprovedAStar(ob.Planner):
    """The improved A* (angle-change penalty, exact lattice mode) as an ``ob.Planner``.

    Parameters
    ----------
    si
        An ``SpaceInformation`` over ``SE2StateSpace`` or ``RealVectorStateSpace(2)``
        (:class:`~improved_astar.errors.ParameterError` otherwise). Any validity checker works.
    k
        Penalty scale of the angle-change cost (>= 0; 0 is plain A* on the lattice).
    headings
        8 or 16 lattice headings.
    diagonal
        ``"no-corner-cutting"`` (default) or ``"corner-cutting"`` (see :func:`plan`).
    resolution
        Lattice cell size in metres; default: the checker's grid cells, else the longer
        side of the bounds / 128.
    turn_from_start_yaw
        SE2 only: the first move pays the turn from the start yaw's nearest heading (True)
        or turns for free (False, like :func:`plan`).
    max_repairs
        How many lattice elements a solve may remove after ``checkMotion`` rejections.
    name
        Planner name; default ``"ImprovedAStar(k=..,headings=..)"``.
    """

    def __init__(self, si: ob.SpaceInformation, k: float = DEFAULT_K, headings: int = 8, *,
                 diagonal: Diagonal | str = Diagonal.NO_CORNER_CUTTING,
                 resolution: float | None = None, turn_from_start_yaw: bool = True,
                 max_repairs: int = 64, name: str | None = None):
        kf = penalty_scale(k)
        lattice_moves(headings)  # ParameterError for anything but 8 or 16
        diagonal = choice(Diagonal, diagonal, "diagonal")
        if resolution is not None and not (math.isfinite(resolution) and resolution > 0):
            raise ParameterError(f"resolution must be a positive number, got {resolution!r}")
        kind = space_kind(si)  # ParameterError for unsupported spaces
        super().__init__(si, name or self._default_name(kf, headings))
        self.k = kf
        self.headings = int(headings)
        self.diagonal = diagonal
        self.resolution = resolution
        self.turn_from_start_yaw = bool(turn_from_start_yaw)
        self.max_repairs = int(max_repairs)
        self._se2 = kind == "se2"
        self._yaws = heading_yaws(self.headings)
        self._moves = lattice_moves(self.headings)
        self._cache_checker = None
        self._grid: GridMap | None = None
        self._layers: np.ndarray | None = None
        self._search: LatticeSearch | None = None
        self._goal_cells: np.ndarray | None = None
        self.last_result: LatticeResult | None = None
        self.stats = SolveStats()

    @staticmethod
    def _default_name(k: float, headings: int) -> str:
        return f"ImprovedAStar(k={k:g},headings={headings})"

    # -- OMPL interface -----------------------------------------------------------------
    def clear(self) -> None:
        # super().clear() resets the planner input states; without it a benchmark's next
        # run sees no start state. The lattice occupancy depends only on si: kept.
        super().clear()
        self._search = None
        self._goal_cells = None
        self.last_result = None

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        t0 = time.perf_counter()
        self.stats = SolveStats()
        try:
            status = self._solve(ptc)
        except (InvalidStart, InvalidGoal) as err:  # inputs the lattice cannot take
            self.stats.notes.append(str(err))
            status = _STATUS(_STATUS.INVALID_START if isinstance(err, InvalidStart) else
                             _STATUS.INVALID_GOAL)
        self.stats.total_s = time.perf_counter() - t0
        self.stats.status = status.asString()
        return status

    @property
    def layers(self) -> np.ndarray | None:
        """The cached lattice occupancy, bool ``(L, H, W)`` (None before precomputation)."""
        return self._layers

    @property
    def lattice_grid(self) -> GridMap | None:
        """The grid whose cells are the lattice's (None before precomputation)."""
        return self._grid

    # -- precomputation -----------------------------------------------------------------
    def precompute(self, ptc=None) -> bool:
        """Build the lattice occupancy now (also done by the first solve). ``ptc`` (any
        callable returning True to stop) is polled; returns False when it stopped."""
        si = self.getSpaceInformation()
        checker = si.getStateValidityChecker()
        if self._layers is not None and checker is self._cache_checker:
            return True
        t0 = time.perf_counter()
        stop = (lambda: bool(ptc())) if ptc is not None else None
        grid, layers = self._build_layers(si, checker, stop)
        self.stats.precompute_s = time.perf_counter() - t0
        if layers is None:
            return False
        self._grid, self._layers, self._cache_checker = grid, layers, checker
        return True

    def _build_layers(self, si, checker, stop):
        yaws = self._yaws if self._se2 else np.zeros(1)
        if self.resolution is None and isinstance(checker, FCLValidityChecker) and \
                checker.world.grid is not None:
            grid = checker.world.grid
            layers = free_layers(checker.world, checker.footprint, self.headings, grid=grid,
                                 should_stop=stop)
        elif self.resolution is None and isinstance(checker, GridValidityChecker):
            grid = checker._grid
            layers = grid.free[None].copy()
        else:
            grid = self._bounds_grid(si)
            if isinstance(checker, FCLValidityChecker):
                layers = free_layers(checker.world, checker.footprint, self.headings,
                                     grid=grid, should_stop=stop)
            else:
                layers = self._layers_from_checker(si, grid, yaws, stop)
        if layers is None:
            return grid, None
        return grid, layers & self._inside_bounds(si, grid)[None]

    def _bounds_grid(self, si) -> GridMap:
        (x0, y0), (x1, y1) = space_bounds(si)
        res = self.resolution or max(x1 - x0, y1 - y0) / _GENERIC_CELLS
        w = max(1, int(math.floor((x1 - x0) / res + 1e-9)))
        h = max(1, int(math.floor((y1 - y0) / res + 1e-9)))
        return GridMap(np.zeros((h, w), bool), resolution=res, origin=(x0, y0))

    @staticmethod
    def _inside_bounds(si, grid: GridMap) -> np.ndarray:
        (x0, y0), (x1, y1) = space_bounds(si)
        cx = grid.origin[0] + (np.arange(grid.width) + 0.5) * grid.resolution
        cy = grid.origin[1] + (np.arange(grid.height) + 0.5) * grid.resolution
        return ((cy >= y0) & (cy <= y1))[:, None] & ((cx >= x0) & (cx <= x1))[None, :]

    def _layers_from_checker(self, si, grid: GridMap, yaws, stop):
        """Ask si.isValid at every cell centre (and heading, for SE2): any checker works."""
        layers = np.zeros((len(yaws), grid.height, grid.width), bool)
        state = si.allocState()
        n = 0
        for y in range(grid.height):
            cy = grid.origin[1] + (y + 0.5) * grid.resolution
            for x in range(grid.width):
                cx = grid.origin[0] + (x + 0.5) * grid.resolution
                for j, yaw in enumerate(yaws):
                    self._set(state, cx, cy, yaw)
                    layers[j, y, x] = si.isValid(state)
                n += 1
                if stop is not None and n % 256 == 0 and stop():
                    return None
        return layers

    # -- the solve ------------------------------------------------------------------------
    def _solve(self, ptc) -> ob.PlannerStatus:
        si = self.getSpaceInformation()
        pdef = self.getProblemDefinition()
        if pdef is None:
            self.stats.notes.append("no problem definition")
            return _STATUS(_STATUS.ABORT)
        goal = pdef.getGoal()
        if goal is None:
            self.stats.notes.append("no goal")
            return _STATUS(_STATUS.INVALID_GOAL)
        # The planner input states hand out valid, in-bounds starts; restart() makes every
        # solve see all of them. (pdef.getStartState() must not be used: in this wheel its
        # result owns the state and freeing it corrupts the problem definition.)
        pis = self.getPlannerInputStates()
        pis.restart()
        raw_starts = []
        while (st := pis.nextStart()) is not None:
            raw_starts.append(st)
        if not raw_starts:
            self.stats.notes.append("no valid start state")
            return _STATUS(_STATUS.INVALID_START)
        if ptc() or not self.precompute(ptc):
            return _STATUS(_STATUS.TIMEOUT)
        grid, layers = self._grid, self._layers.copy()  # repairs edit the copy only
        self.stats.lattice_cells = (grid.width, grid.height)
        self.stats.layers = len(layers)

        starts = self._snap_starts(si, grid, layers, raw_starts)
        if not starts:
            self.stats.notes.append("no start state connects to a free lattice cell")
            return _STATUS(_STATUS.INVALID_START)
        goals = self._goal_cells_of(si, goal, grid, layers, ptc)
        if goals is None:
            return _STATUS(_STATUS.TIMEOUT)
        if not goals:
            self.stats.notes.append("no valid goal state or goal cell")
            return _STATUS(_STATUS.INVALID_GOAL)

        t_search = time.perf_counter()
        timed_out = False
        best_prefix: list | None = None
        while True:
            search = self._new_search(layers, starts, goals)
            if search is None:
                break
            self._search = search
            timed_out = self._run(search, ptc)
            res = search.result()
            self.last_result = res
            self.stats.expansions += res.expansions
            if timed_out or not res.found:
                best_prefix = self._partial(si, grid, res, starts)
                break
            poses, tags = self._poses(grid, res, starts, goals)
            bad = self._first_invalid_motion(si, poses)
            if bad is None:
                path = self._merged_path(si, poses, tags)
                if path is not None and path.check() and goal.isSatisfied(path.getState(
                        path.getStateCount() - 1)):
                    self.stats.search_s = time.perf_counter() - t_search
                    self.stats.lattice_cost = res.cost
                    self.stats.lattice_length = res.length * grid.resolution
                    pdef.addSolutionPath(path, False, 0.0, self.getName())
                    return _STATUS(_STATUS.EXACT_SOLUTION)
                bad = len(poses) - 1  # cannot happen with a consistent checker; be safe
            if self.stats.repairs >= self.max_repairs or ptc():
                best_prefix = poses[:bad]
                timed_out = ptc()
                break
            self._repair(tags[bad], layers, starts, goals)
            self.stats.repairs += 1
        self.stats.search_s = time.perf_counter() - t_search
        if best_prefix is not None and len(best_prefix) >= 2:
            path = array_to_path(si, np.asarray(best_prefix))
            last = path.getState(path.getStateCount() - 1)
            diff = goal.distanceGoal(last) if hasattr(goal, "distanceGoal") else -1.0
            pdef.addSolutionPath(path, True, float(diff), self.getName())
            return _STATUS(_STATUS.APPROXIMATE_SOLUTION)
        return _STATUS(_STATUS.TIMEOUT if timed_out else _STATUS.INFEASIBLE)

    def _new_search(self, layers, starts, goals) -> LatticeSearch | None:
        usable = [s for s in starts if s is not None]
        goal_cells = [g.cell for g in goals if g is not None]
        if not usable or not goal_cells:
            return None
        search = LatticeSearch(layers, np.array(sorted(set(goal_cells)), np.int64),
                               headings=self.headings, k=self.k, diagonal=self.diagonal)
        added = 0
        for s in usable:
            try:
                search.add_start(s.cell[0], s.cell[1], s.heading)
                added += 1
            except InvalidStart:
                continue  # this start's cell was removed by a repair
        if not added:
            return None
        self._goal_cells = np.array(goal_cells, np.int64)
        return search

    @staticmethod
    def _run(search: LatticeSearch, ptc) -> bool:
        """Run in chunks sized to about 10 ms, polling ptc in between; True if it fired."""
        chunk = 2000
        while True:
            if ptc():
                return True
            t = time.perf_counter()
            status = search.run(max_expansions=chunk)
            dt = time.perf_counter() - t
            if status != "running":
                return False
            if dt < 0.005:
                chunk *= 2
            elif dt > 0.02 and chunk > 250:
                chunk //= 2

    # -- starts and goals ---------------------------------------------------------------------
    def _cell_of(self, grid: GridMap, x: float, y: float) -> tuple[int, int] | None:
        cx = int(math.floor((x - grid.origin[0]) / grid.resolution))
        cy = int(math.floor((y - grid.origin[1]) / grid.resolution))
        if 0 <= cx < grid.width and 0 <= cy < grid.height:
            return cx, cy
        return None

    def _centre(self, grid: GridMap, cell) -> tuple[float, float]:
        return (grid.origin[0] + (cell[0] + 0.5) * grid.resolution,
                grid.origin[1] + (cell[1] + 0.5) * grid.resolution)

    def _pose_of(self, state) -> np.ndarray:
        if self._se2:
            return np.array([state.getX(), state.getY(), state.getYaw()])
        return np.array([state[0], state[1], 0.0])

    def _set(self, state, x, y, yaw) -> None:
        if self._se2:
            state.setXY(x, y)
            if not -math.pi <= yaw <= math.pi:  # wrap only when needed: keep exact yaws
                yaw = math.atan2(math.sin(yaw), math.cos(yaw))
            state.setYaw(yaw)
        else:
            state[0] = x
            state[1] = y

    def _motion_ok(self, si, a: np.ndarray, b: np.ndarray) -> bool:
        sa, sb = si.allocState(), si.allocState()
        self._set(sa, *a)
        self._set(sb, *b)
        return si.isValid(sb) and si.checkMotion(sa, sb)

    def _nearest_heading(self, yaw: float) -> int:
        d = np.abs(np.angle(np.exp(1j * (self._yaws - yaw))))
        return int(np.argmin(d))

    def _snap_starts(self, si, grid, layers, raw_starts) -> list[_Start | None]:
        starts = []
        for st in raw_starts:
            pose = self._pose_of(st)
            cell = self._cell_of(grid, pose[0], pose[1])
            if cell is None:
                continue
            heading = -1
            if self._se2 and self.turn_from_start_yaw:
                heading = self._nearest_heading(pose[2])
            cx, cy = self._centre(grid, cell)
            # slide (constant yaw) from the start to its cell centre
            if not self._motion_ok(si, pose, np.array([cx, cy, pose[2]])):
                continue
            starts.append(_Start(pose, cell, heading))
        return starts

    def _goal_cells_of(self, si, goal, grid, layers, ptc) -> list[_Goal | None] | None:
        """Goal cells with how to finish in each; None if ptc fired meanwhile."""
        free_any = layers.any(axis=0)
        out: list[_Goal | None] = []
        anchors = []
        if isinstance(goal, ob.GoalStates):
            anchors = [goal.getState(i) for i in range(goal.getStateCount())]
        elif isinstance(goal, ob.GoalState):
            anchors = [goal.getState()]
        if anchors:
            threshold = goal.getThreshold()
            seen = set()
            for a in anchors:
                if not (si.satisfiesBounds(a) and si.isValid(a)):
                    continue
                pose = self._pose_of(a)
                cell = self._cell_of(grid, pose[0], pose[1])
                if cell is not None and free_any[cell[1], cell[0]]:
                    out.append(_Goal(cell, pose, None))
                    seen.add(cell)
                # cells whose centre (with the anchor's yaw) already satisfies the goal
                if threshold > 1e-9:
                    r = int(math.ceil(threshold / grid.resolution)) + 1
                    ax = int((pose[0] - grid.origin[0]) // grid.resolution)
                    ay = int((pose[1] - grid.origin[1]) // grid.resolution)
                    probe = si.allocState()
                    for yy in range(max(0, ay - r), min(grid.height, ay + r + 1)):
                        for xx in range(max(0, ax - r), min(grid.width, ax + r + 1)):
                            if (xx, yy) in seen or not free_any[yy, xx]:
                                continue
                            self._set(probe, *self._centre(grid, (xx, yy)), pose[2])
                            if goal.isSatisfied(probe) and si.isValid(probe):
                                out.append(_Goal((xx, yy), None, pose[2]))
                                seen.add((xx, yy))
            return out
        # any other goal: every free cell centre that satisfies it (with some heading)
        probe = si.allocState()
        yaws = self._yaws if self._se2 else [0.0]
        ys, xs = np.nonzero(free_any)
        for i, (x, y) in enumerate(zip(xs.tolist(), ys.tolist(), strict=True)):
            if i % 4096 == 0 and ptc():
                return None
            cx, cy = self._centre(grid, (x, y))
            for yaw in yaws:
                self._set(probe, cx, cy, yaw)
                if goal.isSatisfied(probe) and si.isValid(probe):
                    out.append(_Goal((x, y), None, float(yaw) if self._se2 else None))
                    break
        return out

    # -- from lattice cells to poses ---------------------------------------------------------
    def _rotation(self, x, y, from_yaw: float, to_heading: int, from_heading: int | None):
        """Poses rotating in place at (x, y) from ``from_yaw`` to heading ``to_heading`` through
        every lattice heading in between, along the arc the lattice validated (the shorter
        one; a reversal turns counter-clockwise)."""
        if not self._se2:
            return []
        m = self.headings
        a = from_heading if from_heading is not None else self._nearest_heading(from_yaw)
        steps = (to_heading - a) % m
        direction = 1 if steps <= m // 2 else -1
        count = steps if direction == 1 else m - steps
        out = []
        if from_heading is None and abs(math.remainder(from_yaw - self._yaws[a], 2 * math.pi)) \
                > 1e-12:
            out.append(((x, y, float(self._yaws[a])), ("rot", a)))  # onto the lattice first
        for i in range(1, count + 1):
            j = (a + direction * i) % m
            out.append(((x, y, float(self._yaws[j])), ("rot", j)))
        return out

    def _poses(self, grid, res: LatticeResult, starts, goals, with_goal: bool = True):
        """Poses [x, y, yaw] of the solution, one per elementary motion, and for each the
        lattice element that validated the motion into it (for repairs)."""
        cells = res.cells
        first = (int(cells[0][0]), int(cells[0][1]))
        candidates = [i for i, s in enumerate(starts) if s is not None and s.cell == first]
        start_idx = next((i for i in candidates if starts[i].heading == res.headings[0]),
                         candidates[0])
        start = starts[start_idx]
        poses = [tuple(start.state)]
        tags = [("start", start_idx)]
        x, y = self._centre(grid, cells[0])
        yaw = float(start.state[2])
        if abs(x - start.state[0]) > 1e-12 or abs(y - start.state[1]) > 1e-12:
            poses.append((x, y, yaw))
            tags.append(("start", start_idx))
        heading: int | None = None
        for i in range(1, len(cells)):
            h = int(res.headings[i])
            if self._se2 and h != heading:
                for pose, tag in self._rotation(x, y, yaw, h, heading):
                    poses.append(pose)
                    tags.append(("rot", int(cells[i - 1][0]), int(cells[i - 1][1]), tag[1]))
                yaw = float(self._yaws[h])
            heading = h
            x, y = self._centre(grid, cells[i])
            poses.append((x, y, yaw if self._se2 else 0.0))
            tags.append(("move", int(cells[i][0]), int(cells[i][1]), h))
        if with_goal:
            end = tuple(int(v) for v in cells[-1])
            g_idx = next(i for i, g in enumerate(goals) if g is not None and g.cell == end)
            g = goals[g_idx]
            if g.anchor is not None:
                if abs(g.anchor[0] - x) > 1e-12 or abs(g.anchor[1] - y) > 1e-12:
                    poses.append((float(g.anchor[0]), float(g.anchor[1]), yaw))
                    tags.append(("goal", g_idx))
                x, y = float(g.anchor[0]), float(g.anchor[1])
                target = float(g.anchor[2])
            else:
                target = g.yaw
            if self._se2 and target is not None and \
                    abs(math.remainder(target - yaw, 2 * math.pi)) > 1e-12:
                poses.extend(self._turn_to(x, y, yaw, target))
                tags.extend([("goal", g_idx)] * (len(poses) - len(tags)))
        return poses, tags

    def _turn_to(self, x, y, yaw: float, target: float):
        """Rotate in place from ``yaw`` to ``target`` in steps no larger than one heading."""
        diff = math.remainder(target - yaw, 2 * math.pi)
        n = max(1, int(math.ceil(abs(diff) / (2 * math.pi / self.headings) - 1e-9)))
        out = [(x, y, yaw + diff * i / n) for i in range(1, n)]
        return out + [(x, y, target)]  # exactly the target: GoalState thresholds are tiny

    def _first_invalid_motion(self, si, poses) -> int | None:
        sa, sb = si.allocState(), si.allocState()
        for i in range(1, len(poses)):
            self._set(sa, *poses[i - 1])
            self._set(sb, *poses[i])
            if not (si.isValid(sb) and si.checkMotion(sa, sb)):
                return i
        return None

    def _merged_path(self, si, poses, tags) -> og.PathGeometric | None:
        """Drop the inner poses of straight runs (same yaw, collinear moves), keeping a merged
        segment only if checkMotion accepts it as a whole."""
        keep = [0]
        i = 0
        n = len(poses)
        sa, sb = si.allocState(), si.allocState()
        while i < n - 1:
            j = i + 1
            while j + 1 < n and tags[j][0] == "move" and tags[j + 1][0] == "move" and \
                    tags[j][3] == tags[j + 1][3]:
                j += 1
            if j > i + 1:
                self._set(sa, *poses[i])
                self._set(sb, *poses[j])
                if si.checkMotion(sa, sb):
                    keep.append(j)
                else:
                    keep.extend(range(i + 1, j + 1))
            else:
                keep.append(j)
            i = j
        return array_to_path(si, np.asarray([poses[k] for k in keep], dtype=float))

    def _repair(self, tag, layers, starts, goals) -> None:
        """Remove from the lattice the element whose motion checkMotion rejected."""
        kind = tag[0]
        if kind == "start":
            starts[tag[1]] = None
        elif kind == "goal":
            goals[tag[1]] = None
        else:
            _, x, y, h = tag
            layer = h if len(layers) > 1 else 0
            if kind == "move" or len(layers) > 1:
                layers[layer, y, x] = False
            else:
                layers[:, y, x] = False

    def _partial(self, si, grid, res: LatticeResult, starts) -> list | None:
        """The valid prefix of the best partial path (for an approximate solution)."""
        if len(res.cells) == 0:
            return None
        try:
            poses, _ = self._poses(grid, res, starts, [], with_goal=False)
        except StopIteration:
            return None
        bad = self._first_invalid_motion(si, poses)
        return poses if bad is None else poses[:bad]

    # -- planner data -----------------------------------------------------------------------
    def lattice_planner_data(self, data: ob.PlannerData | None = None,
                             max_vertices: int = 200_000) -> ob.PlannerData:
        """The explored lattice of the last solve as ``ob.PlannerData`` (vertices: closed
        states at cell centres with their heading's yaw; edges: search-tree parent links;
        start and goal vertices marked). At most ``max_vertices`` vertices (the first
        closed). Use this instead of ``getPlannerData`` (see the module notes)."""
        si = self.getSpaceInformation()
        if data is None:
            data = ob.PlannerData(si)
        if self._search is None or self._grid is None:
            return data
        states, parents = self._search.explored()
        states, parents = states[:max_vertices], parents[:max_vertices]
        goal_set = set() if self._goal_cells is None else {tuple(c) for c in
                                                            self._goal_cells.tolist()}
        index = np.empty(len(states), np.int64)
        # PlannerData keys vertices by state address and does not copy them until
        # decoupleFromPlanner(): keep every state alive until then.
        alive = []
        for i, (x, y, h) in enumerate(states.tolist()):
            st = si.allocState()
            alive.append(st)
            cx, cy = self._centre(self._grid, (x, y))
            self._set(st, cx, cy, float(self._yaws[h]) if h >= 0 else 0.0)
            vertex = ob.PlannerDataVertex(st)
            if parents[i] < 0:
                index[i] = data.addStartVertex(vertex)
            elif (x, y) in goal_set:
                index[i] = data.addGoalVertex(vertex)
            else:
                index[i] = data.addVertex(vertex)
        for i, p in enumerate(parents.tolist()):
            if 0 <= p < len(states):
                data.addEdge(int(index[p]), int(index[i]))
        data.decoupleFromPlanner()  # PlannerData now owns copies of the states
        return data


class LatticeAStar(ImprovedAStar):
    """Basic A* on the same lattice (``k = 0``): the baseline for :class:`ImprovedAStar`."""

    def __init__(self, si: ob.SpaceInformation, headings: int = 8, **kwargs):
        kwargs.setdefault("name", f"LatticeAStar(headings={headings})")
        super().__init__(si, 0.0, headings, **kwargs)
