"""``ImprovedAStar``: the improved A* as an OMPL planner over a discretised SE2 lattice.

The contract is OMPL's:

* It asks the space information at plan time and lazily: a lattice state (cell centre,
  heading) is checked with ``si.isValid`` when the search first reads it, a motion with
  ``si.checkMotion`` (and a dense check of our own at a tenth of OMPL's resolution) when it
  lies on a path about to be returned; each at most once per problem
  (:class:`~improved_astar.ompl.lattice.LatticeValidity`). Our own checkers answer for the
  whole lattice at once, vectorised, with the same answers.
* ``clear()`` forgets everything; so does a change of the space information (its checker or
  bounds) or of the problem (its start and goal states). Otherwise consecutive ``solve()``
  calls continue the same work. Each run of ``ot.Benchmark`` starts from a cleared planner.
* It honours the termination condition (``solve(ptc)``, or ``solve(seconds)``, from Python and
  from C++): polled between chunks of the search and, inside them, every ``POLL_EVERY`` state
  checks (however slow the user's checker); only the check of the path it returns is not cut
  short. It logs through OMPL's logging.
* Resolution: a user-set ``resolution`` fixes the lattice; otherwise it starts from
  :func:`~improved_astar.ompl.lattice.default_resolution` and halves it while the lattice has
  no path (resolution completeness), up to ``MAX_CELLS`` cells.
* A motion found invalid is removed from the lattice and the search repeats over everything
  it learned (like OMPL's LazyPRM); the termination condition is the only limit.
* No exact path: the best approximate one, to the explored state nearest the goal, traced
  through the search tree (status APPROXIMATE_SOLUTION, with a warning).

Paths are pure rotations in place and pure translations, yaw along the motion (the space's
own interpolation between their states); the planner refuses SE2 spaces with motions of their
own (Dubins, Reeds-Shepp). Settings that change results are part of the default name
(``ImprovedAStar(k=2,headings=8,resolution=auto)``), so two configurations never merge in a
benchmark database.

Limits of the ompl 2.0.1 wheel: ``ParamSet`` and ``PlannerSpecs`` are not bound, so the
parameters cannot be declared and ``printProperties()`` keeps OMPL's default specs (it says
"no approximate solutions"; overriding it in Python makes C++ callers such as
``ot.Benchmark`` fail with ``std::bad_cast``); a Python override of ``getPlannerData``
crashes when C++ calls it, so the explored lattice is
:meth:`ImprovedAStar.lattice_planner_data`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from .._enum import choice
from ..errors import InvalidStart, ParameterError
from ..search.anytime import epsilon_schedule
from ..search.lattice import LatticeResult, LatticeSearch
from ..search.moves import heading_yaws, lattice_moves
from ..search.options import (
    DEFAULT_ANYTIME_EPSILON,
    DEFAULT_EPSILON,
    DEFAULT_K,
    Diagonal,
    penalty_scale,
    suboptimality_bound,
)
from .lattice import Lattice, LatticeValidity, SearchInterrupted, default_resolution
from .spaces import array_to_path, set_state, space_kind

__all__ = ["MAX_CELLS", "ImprovedAStar", "LatticeAStar", "SolveStats"]

_STATUS = ob.PlannerStatus
#: Refinement stops before a lattice of more cells (each costs ~9 bytes per heading).
MAX_CELLS = 4_000_000
_CHUNK_SECONDS = 0.01  # the search runs in chunks of about this long between ptc polls


@dataclass
class SolveStats:
    """What the planner has done for the current problem (times in seconds): ``levels`` the
    resolutions searched, ``state_checks`` / ``motion_checks`` the calls to ``si.isValid`` /
    ``si.checkMotion`` it made, ``repairs`` the motions it removed, ``bound`` the proven
    suboptimality bound of the lattice path returned (1: optimal on the lattice), ``progress``
    one ``(seconds, best cost)`` per better lattice path reported: when (time in solve() for
    this problem) and the lowest cost of the paths reported so far under the problem's
    optimization objective (length without one, OMPL's default), the solution OMPL's problem
    definition holds as its best (a path with a lower lattice cost can be longer). The
    benchmark harness records it as OMPL's ``best cost`` progress property (the wheel cannot
    register one: bench/ompl_log.py)."""

    total_s: float = 0.0
    expansions: int = 0
    repairs: int = 0
    state_checks: int = 0
    motion_checks: int = 0
    levels: list[float] = field(default_factory=list)
    lattice_cost: float = math.inf
    lattice_length: float = math.inf
    bound: float = math.inf
    status: str = ""
    notes: list[str] = field(default_factory=list)
    progress: list[tuple[float, float]] = field(default_factory=list)


@dataclass
class _Start:
    pose: tuple[float, float, float]
    cell: tuple[int, int]
    heading: int


@dataclass
class _Goal:
    cell: tuple[int, int]
    anchor: tuple[float, float, float] | None  # the exact goal state to finish at, or None
    yaw: float | None  # the yaw to turn to at the cell centre (None: keep the arrival yaw)


class _Level:
    """One lattice resolution of one problem: its validity, starts, goals and search."""

    def __init__(self, planner: ImprovedAStar, lattice: Lattice, raw_starts, goal):
        self.planner = planner
        self.lattice = lattice
        si = planner.getSpaceInformation()
        self.validity = LatticeValidity(si, lattice)
        self.starts = self._starts(raw_starts)
        self.goals = self._goals(si, goal)
        self.search: LatticeSearch | None = None
        self.status = "running"
        self.new_search()

    # -- starts and goals --
    def _starts(self, raw_starts) -> list[_Start | None]:
        lat, out = self.lattice, []
        for pose in raw_starts:
            cell = lat.cell_of(pose[0], pose[1])
            if cell is None:
                continue
            heading = -1
            if lat.se2 and self.planner.turn_from_start_yaw:
                heading = _nearest_heading(lat.headings, pose[2])
            out.append(_Start(pose, cell, heading))
        return out

    def _goals(self, si, goal) -> list[_Goal | None]:
        lat, out, seen = self.lattice, [], set()
        anchors = []
        if isinstance(goal, ob.GoalStates):
            anchors = [goal.getState(i) for i in range(goal.getStateCount())]
        elif isinstance(goal, ob.GoalState):
            anchors = [goal.getState()]
        probe = si.allocState()
        if anchors:
            threshold = goal.getThreshold()
            # cells around an anchor whose centre (with its yaw) may satisfy the goal
            r = int(math.ceil(threshold / lat.resolution)) + 1 if threshold > 1e-9 else 0
            for a in anchors:
                if not (si.satisfiesBounds(a) and si.isValid(a)):
                    continue
                pose = _pose_of(a, lat.se2)
                cell = lat.cell_of(pose[0], pose[1])
                if cell is not None and cell not in seen:
                    out.append(_Goal(cell, pose, None))
                    seen.add(cell)
                ax, ay = cell or (-10**9, -10**9)
                for yy in range(max(0, ay - r), min(lat.height, ay + r + 1)):
                    for xx in range(max(0, ax - r), min(lat.width, ax + r + 1)):
                        if (xx, yy) in seen:
                            continue
                        set_state(probe, *lat.centre(xx, yy), pose[2], se2=lat.se2)
                        if goal.isSatisfied(probe):
                            out.append(_Goal((xx, yy), None, pose[2] if lat.se2 else None))
                            seen.add((xx, yy))
            return out
        # any other goal: the cell centres that satisfy it with some heading (validity is
        # the search's business)
        yaws = [lat.yaw(h) for h in range(lat.headings)] if lat.se2 else [0.0]
        for y in range(lat.height):
            for x in range(lat.width):
                for yaw in yaws:
                    set_state(probe, *lat.centre(x, y), yaw, se2=lat.se2)
                    if goal.isSatisfied(probe):
                        out.append(_Goal((x, y), None, yaw if lat.se2 else None))
                        break
        return out

    def new_search(self) -> None:
        """(Re)start the search over what is known: the starts and goals still usable."""
        goal_cells = sorted({g.cell for g in self.goals if g is not None})
        usable = [s for s in self.starts if s is not None]
        if not goal_cells or not usable:
            self.search, self.status = None, "failed"
            return
        p = self.planner
        if self.search is None:
            self.search = LatticeSearch(self.validity.layers, np.array(goal_cells, np.int64),
                                        headings=p.headings, k=p.k, diagonal=p.diagonal,
                                        validity=self.validity.state_valid,
                                        exact_distances=not self.validity.lazy,
                                        epsilon=p.round_epsilon)
        else:
            self.search.restart(p.round_epsilon)
        added = 0
        for s in usable:
            try:
                self.search.add_start(s.cell[0], s.cell[1], s.heading)
                added += 1
            except InvalidStart:
                continue
        self.status = "running" if added else "failed"

    # -- the search --
    def run(self, ptc) -> None:
        """Search in chunks of about ``_CHUNK_SECONDS`` until it ends or ``ptc`` fires."""
        chunk = 2000
        self.validity.stop_when(ptc)  # a chunk of slow checks stops when ptc fires
        try:
            while self.status == "running" and not ptc():
                t = time.perf_counter()
                self.status = self.search.run(max_expansions=chunk)
                dt = time.perf_counter() - t
                if dt < _CHUNK_SECONDS / 2:
                    chunk *= 2
                elif dt > 2 * _CHUNK_SECONDS and chunk > 250:
                    chunk //= 2
        except SearchInterrupted:
            pass  # the search stays where it was: the next solve() resumes it
        finally:
            self.validity.stop_when(None)

    # -- paths --
    def poses(self, res: LatticeResult, with_goal: bool = True):
        """The poses ``(x, y, yaw)`` of a lattice path, one per elementary motion, and for
        each the lattice element whose motion leads into it (for repairs)."""
        lat, cells, headings = self.lattice, res.cells.tolist(), res.headings.tolist()
        first = (cells[0][0], cells[0][1])
        index = next(i for i, s in enumerate(self.starts) if s is not None and s.cell == first
                     and (s.heading == headings[0] or headings[0] < 0))
        start = self.starts[index]
        poses, tags = [start.pose], [("start", index)]
        x, y = lat.centre(*cells[0])
        yaw = start.pose[2]
        if abs(x - start.pose[0]) > 1e-12 or abs(y - start.pose[1]) > 1e-12:
            poses.append((x, y, yaw))
            tags.append(("start", index))
        heading = start.heading if start.heading >= 0 else None
        for i in range(1, len(cells)):
            h = headings[i]
            cx, cy = cells[i - 1]
            if lat.se2 and h != heading:
                for pose, unit in _rotation(lat, x, y, yaw, h, heading):
                    poses.append(pose)
                    tags.append(("rot", cx, cy, unit) if unit is not None else ("start", index))
                yaw = lat.yaw(h)
            heading = h
            x, y = lat.centre(*cells[i])
            poses.append((x, y, yaw if lat.se2 else 0.0))
            tags.append(("move", cells[i][0], cells[i][1], h))
        if with_goal:
            end = (cells[-1][0], cells[-1][1])
            g_idx = next(i for i, g in enumerate(self.goals) if g is not None and g.cell == end)
            g = self.goals[g_idx]
            target = g.yaw
            if g.anchor is not None:
                if abs(g.anchor[0] - x) > 1e-12 or abs(g.anchor[1] - y) > 1e-12:
                    poses.append((g.anchor[0], g.anchor[1], yaw))
                    tags.append(("goal", g_idx))
                x, y, target = g.anchor
            if lat.se2 and target is not None and \
                    abs(math.remainder(target - yaw, 2 * math.pi)) > 1e-12:
                for pose in _turn_to(lat.headings, x, y, yaw, target):
                    poses.append(pose)
                    tags.append(("goal", g_idx))
        return poses, tags

    def check_path(self, poses, tags) -> tuple[int | None, list]:
        """Check a path's motions: ``(index of the first invalid one or None, the valid
        prefix to return)``. A straight run (collinear moves at one yaw) is checked as one
        motion and returned as one; its elementary motions are checked only when the whole
        is not valid, to find the element to remove (or keep the run in pieces)."""
        valid = self.validity.motion_valid
        keep, i, n = [0], 0, len(poses)
        while i < n - 1:
            j = i + 1
            while j + 1 < n and tags[j][0] == "move" and tags[j + 1][0] == "move" and \
                    tags[j][3] == tags[j + 1][3]:
                j += 1
            if j > i + 1 and valid(poses[i], poses[j]):
                keep.append(j)
            else:
                for m in range(i + 1, j + 1):
                    if not valid(poses[m - 1], poses[m]):
                        return m, [poses[k] for k in keep]
                    keep.append(m)
            i = j
        return None, [poses[k] for k in keep]

    def remove(self, tag) -> None:
        """Take the element whose motion was found invalid out of the lattice."""
        kind = tag[0]
        if kind == "start":
            self.starts[tag[1]] = None
        elif kind == "goal":
            self.goals[tag[1]] = None
        elif kind == "move":
            self.search.remove_translation(*tag[1:])
        else:
            self.search.remove_rotation(*tag[1:])


class ImprovedAStar(ob.Planner):
    """The improved A* (angle-change penalty, exact lattice mode) as an ``ob.Planner``.

    Parameters
    ----------
    si
        A ``SpaceInformation`` over ``SE2StateSpace`` or ``RealVectorStateSpace(2)``
        (:class:`~improved_astar.errors.ParameterError` otherwise). Any validity checker.
    k
        Penalty scale of the angle-change cost (>= 0; 0 is plain A* on the lattice).
    headings
        8 or 16 lattice headings.
    diagonal
        ``"no-corner-cutting"`` (default) or ``"corner-cutting"`` (see
        :class:`~improved_astar.search.options.Diagonal`).
    resolution
        Lattice cell size in metres, fixed; default None: from the problem, refined while the
        lattice has no path (see the module docstring).
    turn_from_start_yaw
        SE2 only: the first move pays the turn from the start yaw's nearest heading (True)
        or turns for free (False, like :func:`~improved_astar.search.plan.plan`).
    epsilon
        Suboptimality bound on the lattice (default 1: optimal): weighted A*, a path whose
        lattice cost is at most epsilon times the lattice optimum, with fewer states
        expanded.
    anytime
        Return better paths until the termination condition: a first path with bound
        ``epsilon`` (:data:`~improved_astar.search.options.DEFAULT_ANYTIME_EPSILON` if
        epsilon is 1), then rounds with tighter bounds (the schedule of
        :func:`~improved_astar.search.anytime.epsilon_schedule`), each better path added to
        the problem definition, until the lattice optimum (``solve()`` then returns) or the
        termination condition. ``stats.bound`` is the proven bound reached.
    name
        Planner name; default ``"ImprovedAStar(k=..,headings=..,resolution=..)"`` with every
        non-default setting that changes results.
    """

    def __init__(self, si: ob.SpaceInformation, k: float = DEFAULT_K, headings: int = 8, *,
                 diagonal: Diagonal | str = Diagonal.NO_CORNER_CUTTING,
                 resolution: float | None = None, turn_from_start_yaw: bool = True,
                 epsilon: float = DEFAULT_EPSILON, anytime: bool = False,
                 name: str | None = None):
        kf = penalty_scale(k)
        self.epsilon = suboptimality_bound(epsilon)
        self.anytime = bool(anytime)
        first = (DEFAULT_ANYTIME_EPSILON if self.anytime and self.epsilon == DEFAULT_EPSILON
                 else self.epsilon)
        self._schedule = epsilon_schedule(first) if self.anytime else [self.epsilon]
        lattice_moves(headings)  # ParameterError for anything but 8 or 16
        rule = choice(Diagonal, diagonal, "diagonal")
        if resolution is not None and not (isinstance(resolution, int | float)
                                           and math.isfinite(resolution) and resolution > 0):
            raise ParameterError(f"resolution must be a positive number, got {resolution!r}")
        space_kind(si)  # ParameterError for unsupported spaces, naming them
        self.k = kf
        self.headings = int(headings)
        self.diagonal = rule
        self.resolution = None if resolution is None else float(resolution)
        self.turn_from_start_yaw = bool(turn_from_start_yaw)
        super().__init__(si, name or self._default_name())
        self._forget()

    def _default_name(self) -> str:
        parts = [f"k={self.k:g}", f"headings={self.headings}",
                 f"resolution={'auto' if self.resolution is None else f'{self.resolution:g}'}"]
        if self.diagonal is not Diagonal.NO_CORNER_CUTTING:
            parts.append(str(self.diagonal))
        if not self.turn_from_start_yaw:
            parts.append("turn_from_start_yaw=False")
        if self.epsilon != DEFAULT_EPSILON:
            parts.append(f"epsilon={self.epsilon:g}")
        if self.anytime:
            parts.append("anytime")
        return f"{type(self).__name__}({','.join(parts)})"

    def _forget(self) -> None:
        self._levels: list[_Level] = []
        self._key = None
        self._solution: list | None = None
        self._round = 0  # index into the bounds' schedule
        self._finished = False  # the last round is done: the same answer from now on
        self.stats = SolveStats()
        self.last_result: LatticeResult | None = None

    @property
    def round_epsilon(self) -> float:
        """The bound of the current round (the only one unless ``anytime``)."""
        return self._schedule[self._round]

    # -- OMPL interface -----------------------------------------------------------------
    def clear(self) -> None:
        """Forget everything: the next ``solve()`` starts from scratch (OMPL's contract)."""
        # super().clear() resets the planner input states; without it a benchmark's next
        # run sees no start state
        super().clear()
        self._forget()

    def solve(self, ptc_or_seconds, check_interval: float = 0.0) -> ob.PlannerStatus:
        """``solve(ptc)`` (a termination condition, also when OMPL calls it) or
        ``solve(seconds)``."""
        if isinstance(ptc_or_seconds, int | float) and not isinstance(ptc_or_seconds, bool):
            ptc = ob.timedPlannerTerminationCondition(float(ptc_or_seconds))
        elif isinstance(ptc_or_seconds, ob.PlannerTerminationCondition):
            ptc = ptc_or_seconds
        elif callable(ptc_or_seconds):
            ptc = ob.PlannerTerminationCondition(ptc_or_seconds, check_interval) \
                if check_interval > 0 else ob.PlannerTerminationCondition(ptc_or_seconds)
        else:
            raise ParameterError("solve() takes a termination condition or seconds, got "
                                 f"{ptc_or_seconds!r}")
        self._solve_t0 = t0 = time.perf_counter()
        status = self._solve(ptc)
        self.stats.total_s += time.perf_counter() - t0
        self.stats.status = status.asString()
        return status

    # -- the solve ------------------------------------------------------------------------
    def _log(self, text: str, warn: bool = False) -> None:
        self.stats.notes.append(text)
        (ou.OMPL_WARN if warn else ou.OMPL_INFORM)(f"{self.getName()}: {text}")

    def _problem(self, si, pdef):
        """The starts (valid ones, from the planner input states) and what identifies the
        problem: a change of any of it starts over."""
        se2 = space_kind(si) == "se2"
        pis = self.getPlannerInputStates()
        pis.restart()
        starts = []
        while (st := pis.nextStart()) is not None:
            starts.append(_pose_of(st, se2))
        goal = pdef.getGoal()
        goal_key = None
        if isinstance(goal, ob.GoalStates):
            goal_key = tuple(_pose_of(goal.getState(i), se2)
                             for i in range(goal.getStateCount())) + (goal.getThreshold(),)
        elif isinstance(goal, ob.GoalState):
            goal_key = (_pose_of(goal.getState(), se2), goal.getThreshold())
        bounds = si.getStateSpace().getBounds()
        # The objects themselves (compared with ``is``; holding them keeps their wrappers,
        # so OMPL hands out the same ones again), then the values.
        key = ((si, si.getStateValidityChecker(), pdef, goal),
               (tuple(bounds.low), tuple(bounds.high),
                si.getStateValidityCheckingResolution(), goal_key, tuple(starts)))
        return starts, goal, key

    def _solve(self, ptc) -> ob.PlannerStatus:
        si = self.getSpaceInformation()
        pdef = self.getProblemDefinition()
        if pdef is None:
            self._log("no problem definition", warn=True)
            return _STATUS(_STATUS.ABORT)
        if pdef.getGoal() is None:
            self._log("no goal", warn=True)
            return _STATUS(_STATUS.INVALID_GOAL)
        starts, goal, key = self._problem(si, pdef)
        if not starts:
            self._log("no valid start state", warn=True)
            return _STATUS(_STATUS.INVALID_START)
        if not _same_problem(key, self._key):  # a new problem, or a changed one: start over
            self._forget()
            self._key = key
        if self._finished:  # solved already: the same answer again
            self._report_exact(si, pdef)
            return _STATUS(_STATUS.EXACT_SOLUTION)
        if not self._levels:
            res = self.resolution if self.resolution is not None else default_resolution(si)
            self._add_level(Lattice.over(si, res, self.headings), starts, goal)
        while not ptc():
            level = self._levels[-1]
            level.run(ptc)
            self._count()
            if level.status == "running":
                continue  # the termination condition fired
            if level.status == "found":
                res = level.search.result()
                poses, tags = level.poses(res)
                bad, valid_poses = level.check_path(poses, tags)
                self._count()
                if bad is None:
                    if res.cost < self.stats.lattice_cost:  # a better path: report it
                        self.last_result = res
                        self.stats.lattice_cost = res.cost
                        self.stats.lattice_length = res.length * level.lattice.resolution
                        self._solution = valid_poses
                        path = self._report_exact(si, pdef)
                        objective = pdef.getOptimizationObjective()
                        cost = (path.cost(objective).value() if objective is not None
                                else path.length())
                        found_at = self.stats.total_s + time.perf_counter() - self._solve_t0
                        before = self.stats.progress[-1][1] if self.stats.progress else math.inf
                        self.stats.progress.append((found_at, min(float(cost), before)))
                    self.stats.bound = self.round_epsilon
                    if self._round + 1 == len(self._schedule):
                        self._finished = True
                        return _STATUS(_STATUS.EXACT_SOLUTION)
                    self._round += 1
                    self._log(f"lattice cost {self.stats.lattice_cost:.6g} within "
                              f"{self.stats.bound:g} of the optimum; next bound "
                              f"{self.round_epsilon:g}")
                    level.new_search()
                    continue
                level.remove(tags[bad])
                self.stats.repairs += 1
                level.new_search()
                continue
            # no path on this lattice
            if not self._refine(si, starts, goal):
                break
        if self._solution is not None:  # an anytime search stopped between rounds
            return _STATUS(_STATUS.EXACT_SOLUTION)
        return self._report_inexact(si, pdef, goal, timed_out=bool(ptc()))

    def _add_level(self, lattice: Lattice, starts, goal) -> None:
        self._levels.append(_Level(self, lattice, starts, goal))
        self.stats.levels.append(lattice.resolution)

    def _refine(self, si, starts, goal) -> bool:
        """A finer lattice after one without a path; False when none is allowed."""
        current = self._levels[-1].lattice
        if self.resolution is not None:
            self._log(f"no path on the lattice at the fixed resolution {current.resolution:g}")
            return False
        finer = current.refined(si)
        if finer.cells > MAX_CELLS:
            self._log(f"no path down to resolution {current.resolution:g}; a finer lattice "
                      f"would have {finer.cells} cells (more than {MAX_CELLS})", warn=True)
            return False
        self._log(f"no path at resolution {current.resolution:g}: refining to "
                  f"{finer.resolution:g}")
        self._add_level(finer, starts, goal)
        return True

    def _count(self) -> None:
        st = self.stats
        st.state_checks = sum(lv.validity.state_checks for lv in self._levels)
        st.motion_checks = sum(lv.validity.motion_checks for lv in self._levels)
        st.expansions = sum(lv.search.total_expansions for lv in self._levels
                            if lv.search is not None)

    def _report_exact(self, si, pdef) -> og.PathGeometric:
        """Add the solution to ``pdef`` as an exact one; returns the path added."""
        path = array_to_path(si, np.asarray(self._solution, float))
        pdef.addSolutionPath(path, False, 0.0, self.getName())
        return path

    def _report_inexact(self, si, pdef, goal, timed_out: bool) -> ob.PlannerStatus:
        best = self._approximate()
        if best is not None:
            path = array_to_path(si, np.asarray(best, float))
            last = path.getState(path.getStateCount() - 1)
            gap = float(goal.distanceGoal(last)) if hasattr(goal, "distanceGoal") else -1.0
            pdef.addSolutionPath(path, True, gap, self.getName())
            self._log(f"approximate solution, {gap:.3g} from the goal "
                      f"({'time is up' if timed_out else 'no path on the lattice'})", warn=True)
            return _STATUS(_STATUS.APPROXIMATE_SOLUTION)
        if timed_out:
            self._log("no solution found in the time given", warn=True)
            return _STATUS(_STATUS.TIMEOUT)
        if not any(g is not None for lv in self._levels for g in lv.goals):
            self._log("no lattice cell reaches the goal", warn=True)
            return _STATUS(_STATUS.INVALID_GOAL)
        self._log("no path on the lattice", warn=True)
        return _STATUS(_STATUS.INFEASIBLE)

    def _approximate(self):
        """The valid prefix of the path to the explored state nearest the goal, over every
        level searched (nearest in metres)."""
        best, best_gap = None, math.inf
        for level in self._levels:
            if level.search is None:
                continue
            res = level.search.result()
            if len(res.cells) == 0:
                continue
            try:
                poses, tags = level.poses(res, with_goal=False)
            except StopIteration:
                continue
            _, poses = level.check_path(poses, tags)
            if len(poses) < 2:
                continue
            gap = _gap_to_goals(level, poses[-1])
            if gap < best_gap - 1e-9:
                best, best_gap = poses, gap
        return best

    # -- planner data -----------------------------------------------------------------------
    def lattice_planner_data(self, data: ob.PlannerData | None = None,
                             max_vertices: int = 200_000) -> ob.PlannerData:
        """The explored lattice of the finest level searched as ``ob.PlannerData`` (vertices:
        closed states at cell centres with their heading's yaw; edges: search-tree parent
        links; start and goal vertices marked). At most ``max_vertices`` vertices (the first
        closed). Use this instead of ``getPlannerData`` (see the module notes)."""
        si = self.getSpaceInformation()
        if data is None:
            data = ob.PlannerData(si)
        level = next((lv for lv in reversed(self._levels) if lv.search is not None), None)
        if level is None:
            return data
        lat = level.lattice
        states, parents = level.search.explored()
        states, parents = states[:max_vertices], parents[:max_vertices]
        goal_set = {g.cell for g in level.goals if g is not None}
        index = np.empty(len(states), np.int64)
        # PlannerData keys vertices by state address and does not copy them until
        # decoupleFromPlanner(): keep every state alive until then.
        alive = []
        for i, (x, y, h) in enumerate(states.tolist()):
            st = si.allocState()
            alive.append(st)
            set_state(st, *lat.centre(x, y), lat.yaw(h) if h >= 0 else 0.0, se2=lat.se2)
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
        super().__init__(si, 0.0, headings, **kwargs)

    def _default_name(self) -> str:
        return super()._default_name().replace("k=0,", "")


# -- helpers ---------------------------------------------------------------------------------
def _same_problem(a, b) -> bool:
    if a is None or b is None:
        return False
    return all(x is y for x, y in zip(a[0], b[0], strict=True)) and a[1] == b[1]


def _pose_of(state, se2: bool) -> tuple[float, float, float]:
    if se2:
        return (float(state.getX()), float(state.getY()), float(state.getYaw()))
    return (float(state[0]), float(state[1]), 0.0)


def _nearest_heading(headings: int, yaw: float) -> int:
    d = np.abs(np.angle(np.exp(1j * (heading_yaws(headings) - yaw))))
    return int(np.argmin(d))


def _rotation(lat: Lattice, x, y, from_yaw: float, to_heading: int, from_heading: int | None):
    """Poses rotating in place at (x, y) from ``from_yaw`` to heading ``to_heading`` through
    every lattice heading in between, along the arc the lattice validated (the shorter one; a
    reversal turns counter-clockwise), each with its unit rotation (the lower heading of the
    two; None for the turn onto the lattice from a start's own yaw)."""
    m = lat.headings
    a = from_heading if from_heading is not None else _nearest_heading(m, from_yaw)
    out = []
    if from_heading is None and abs(math.remainder(from_yaw - lat.yaw(a), 2 * math.pi)) > 1e-12:
        out.append(((x, y, lat.yaw(a)), None))  # onto the lattice first
    steps = (to_heading - a) % m
    if 2 * steps > m:
        steps, step = m - steps, -1
    else:
        step = 1
    h = a
    for _ in range(steps):
        unit = h if step == 1 else (h - 1) % m
        h = (h + step) % m
        out.append(((x, y, lat.yaw(h)), unit))
    return out


def _turn_to(headings: int, x, y, yaw: float, target: float):
    """Rotate in place from ``yaw`` to ``target`` in steps no larger than one heading."""
    diff = math.remainder(target - yaw, 2 * math.pi)
    n = max(1, int(math.ceil(abs(diff) / (2 * math.pi / headings) - 1e-9)))
    return [(x, y, yaw + diff * i / n) for i in range(1, n)] + [(x, y, target)]


def _gap_to_goals(level: _Level, pose) -> float:
    """Straight-line distance (metres) from ``pose`` to the nearest goal cell centre."""
    lat = level.lattice
    gaps = [math.dist(pose[:2], g.anchor[:2] if g.anchor is not None else lat.centre(*g.cell))
            for g in level.goals if g is not None]
    return min(gaps) if gaps else math.inf
