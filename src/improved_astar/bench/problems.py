"""Benchmark problems, named by a plain spec string: a map with a start and a goal cell, or a
user's own OMPL problem.

Spec strings (what jobs carry; :func:`expand_specs` turns ranges and selections into single
specs):

* ``paper:<name>``: a paper map shipped with the package (``improved_astar/data/maps``, the
  same files as the repository's ``examples/maps``), ``<name>.yaml`` with the start/goal of
  its line in ``paper.scen``; ``paper`` alone = every map listed there.
* ``movingai:<map>:<selection>``: MovingAI scenarios on map ``<map>`` (a file stem in the
  data directory, e.g. ``arena``, a glob of stems such as ``*`` or ``maze*``, or a path to a
  ``.map``; the directory is ``data_dir``, else ``$IMPROVED_ASTAR_MOVINGAI``). The selection
  is a scenario index ``i`` (0-based line of the ``.scen`` file) or a range ``0-9``, a bucket
  ``b3`` or a range of buckets ``b0-9`` (the ``.scen`` file's first column), or ``all``. Each
  problem keeps the published optimal length (``reference_length``), so the harness reports
  every planner's optimality gap against it.
* ``random:<W>x<H>:<density>:<seed>``: a generated map, ``density`` the obstacle fraction in
  [0, 1), start cell ``(0, 0)``, goal ``(W-1, H-1)``; ``<seed>`` may be a range ``0-499``.
* ``map:<path>:<sx>,<sy>:<gx>,<gy>``: any map file :func:`improved_astar.maps.load_map` reads.
* ``<module>:<function>`` or ``<path/file.py>:<function>``: a user's own problem, an OMPL
  ``SimpleSetup`` the function returns (the contract is below).

A grid problem is always solvable: generated maps are redrawn until the goal is reachable
(4-connected, which is exactly reachability under the no-corner-cutting rule), and loaded
maps are checked. Every :func:`load_problem` call returns a new :class:`GridMap` object (the
parsed file is read once per process): the caches kept with a map (distance fields,
landmarks, padded copies) are never carried from one run to the next.

User problems
-------------
The spec names a function of no arguments, importable from the user's path (``sys.path``,
and the current directory, as ``python -m`` would see it) or defined in a ``.py`` file. It
returns the problem ready to solve, in one of these forms::

    return ss                      # an og.SimpleSetup with its checker, start(s) and goal
    return si, pdef                # ob.SpaceInformation + ob.ProblemDefinition
    return ss, world               # either of the above, then the world for our metrics:
    return si, pdef, world         #   a GridMap, or a clearance function

The state space is ``SE2StateSpace`` or ``RealVectorStateSpace(2)`` (the metrics are planar);
the validity checker is the user's own, so ``--robot`` does not apply. The function is
called afresh for every run, so no run inherits another's objects.

``world`` is what our metrics (and the RK4 stage's repulsion) measure against; OMPL's own
columns (time, length, clearance through the checker, ...) never need it:

* a :class:`~improved_astar.maps.GridMap` in the problem's world frame: the metrics are then
  in cells exactly as for the built-in problems, the grid planners (``type = "grid"``) search
  its cells, and the paths are drawn over it;
* a clearance function ``clearance(points) -> distances``: ``points`` an ``(N, 2)`` array of
  world ``(x, y)``, the result ``(N,)`` distances to the nearest obstacle (<= 0 inside one),
  in the problem's units. It must be a distance (1-Lipschitz): then a path sampled every
  ``s`` with clearance above ``s / 2`` at every sample is proven collision-free as a
  continuous curve (the ``exact_free`` column), ``min_clearance`` is the smallest sample
  (at most ``s / 2`` above the true minimum, as :func:`improved_astar.metrics.min_clearance`),
  and the RK4 stage repels along its gradient. Metrics are then in the problem's units;
* nothing: the columns that need a world are NULL (``min_clearance``, ``exact_free``).

Without a grid the grid planners have nothing to search: the CLI leaves those
configurations out for that problem and says so; a job made by hand reports a clear error.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import functools
import hashlib
import importlib
import importlib.util
import os
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage

from ..data import paper_maps_dir
from ..errors import ImprovedAStarError
from ..maps import GridMap, load_map, load_scenarios

__all__ = ["CLEARANCE_SPACING", "Problem", "ProblemError", "clearance_repulsion",
           "default_data_dir", "default_paper_dir", "expand_specs", "is_user_spec",
           "load_problem", "load_user_problem", "path_clearance", "random_map"]

_MAX_DRAWS = 1000


class ProblemError(ImprovedAStarError, ValueError):
    """A problem spec that cannot be resolved; the message names the spec."""


@dataclass(frozen=True, eq=False)
class Problem:
    """A benchmark problem.

    A grid problem is a map and a start/goal pair of cells ``(x, y)``; a user problem is the
    user's OMPL ``setup`` (an ``og.SimpleSetup``) with, optionally, a ``grid`` (then
    ``start``/``goal`` are the cells of its first start and goal state) or a ``clearance``
    function (see the module docstring). ``reference_length`` is a published optimal length
    in cells (MovingAI scenarios), else None.
    """

    spec: str
    grid: GridMap | None
    start: tuple[int, int] | None
    goal: tuple[int, int] | None
    reference_length: float | None = None
    setup: Any = field(default=None, repr=False)
    clearance: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False)

    @property
    def family(self) -> str:
        """What a summary groups by: ``random:20x20:0.3``, ``movingai:arena``, ``paper:<name>``,
        a user problem's spec."""
        kind, _, rest = self.spec.partition(":")
        if kind in ("random", "movingai"):
            return kind + ":" + rest.rsplit(":", 1)[0]
        return self.spec

    @property
    def is_user(self) -> bool:
        """True for a user's own OMPL problem."""
        return self.setup is not None


#: The environment variable naming the MovingAI directory when no ``data_dir`` is given.
MOVINGAI_ENV = "IMPROVED_ASTAR_MOVINGAI"


def default_data_dir() -> Path:
    """``$IMPROVED_ASTAR_MOVINGAI``; :class:`ProblemError` when it is not set (MovingAI's maps
    are not shipped: pass ``--data-dir``)."""
    env = os.environ.get(MOVINGAI_ENV)
    if not env:
        raise ProblemError(f"movingai: no MovingAI directory given: pass --data-dir DIR (or "
                           f"data_dir=) or set {MOVINGAI_ENV}")
    return Path(env)


def default_paper_dir() -> Path:
    """The paper maps shipped with the package."""
    return paper_maps_dir()


# -- generated maps ------------------------------------------------------------------------
def reachable(occupancy: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> bool:
    """True when ``goal`` can be reached from ``start`` through 4-connected free cells."""
    labels, _ = ndimage.label(~occupancy)  # default structure = 4-connectivity
    a, b = labels[start[1], start[0]], labels[goal[1], goal[0]]
    return bool(a) and a == b


def random_map(width: int, height: int, density: float, seed: int) -> GridMap:
    """A ``height x width`` map with ``round(density * (W*H - 2))`` obstacle cells drawn
    uniformly (start ``(0, 0)`` and goal ``(W-1, H-1)`` always free), redrawn until the goal is
    reachable. Deterministic in ``(width, height, density, seed)`` on every platform (NumPy's
    PCG64 seeded by ``[seed, draw]``)."""
    if width < 2 or height < 2:
        raise ProblemError(f"random map needs width, height >= 2, got {width} x {height}")
    if not 0.0 <= density < 1.0:
        raise ProblemError(f"random map density must be in [0, 1), got {density}")
    n = width * height
    n_obstacles = int(round(density * (n - 2)))
    candidates = np.arange(1, n - 1)  # flat indices of every cell but start (0) and goal (n-1)
    for draw in range(_MAX_DRAWS):
        rng = np.random.default_rng([seed, draw])
        occ = np.zeros(n, bool)
        occ[rng.choice(candidates, size=n_obstacles, replace=False)] = True
        occ = occ.reshape(height, width)
        if reachable(occ, (0, 0), (width - 1, height - 1)):
            return GridMap(occ, name=f"random-{width}x{height}-{density:g}-{seed}")
    raise ProblemError(f"no connected {width} x {height} map at density {density} "
                       f"in {_MAX_DRAWS} draws (seed {seed}); lower the density")


# -- specs ---------------------------------------------------------------------------------
KINDS = ("paper", "movingai", "random", "map")
_KINDS_TEXT = "paper, movingai, random, map, or MODULE:FUNCTION / FILE.py:FUNCTION"


def _range(text: str, spec: str) -> list[int]:
    m = re.fullmatch(r"(\d+)(?:-(\d+))?", text)
    if not m:
        raise ProblemError(f"{spec}: expected an index or a range like 0-9, got '{text}'")
    lo = int(m[1])
    hi = int(m[2]) if m[2] is not None else lo
    if hi < lo:
        raise ProblemError(f"{spec}: empty range '{text}'")
    return list(range(lo, hi + 1))


def expand_specs(specs, *, paper_dir: str | Path | None = None,
                 data_dir: str | Path | None = None) -> list[str]:
    """Expand ranges (``random:20x20:0.3:0-499``), ``paper``, MovingAI selections (buckets,
    ``all``, map globs: these read the scenario files in ``data_dir``) into single problem
    specs, validating the syntax; order is kept and duplicates dropped. A user problem spec
    is checked for its form only (importing it is :func:`load_problem`'s job)."""
    paper = Path(paper_dir) if paper_dir is not None else default_paper_dir()
    out: list[str] = []
    for spec in specs:
        kind, _, rest = spec.partition(":")
        if kind == "paper" and not rest:
            out += [f"paper:{n}" for n in _paper_scenarios(paper)]
        elif kind == "random":
            m = re.fullmatch(r"(\d+)x(\d+):([0-9.]+):(\S+)", rest)
            if not m:
                raise ProblemError(f"{spec}: expected random:<W>x<H>:<density>:<seed or a-b>")
            out += [f"random:{m[1]}x{m[2]}:{float(m[3]):g}:{s}" for s in _range(m[4], spec)]
        elif kind == "movingai":
            out += _expand_movingai(spec, rest, data_dir)
        elif kind in ("paper", "map"):
            out.append(spec)
        elif is_user_spec(spec):
            out.append(spec)
        else:
            raise ProblemError(f"{spec}: unknown problem kind '{kind}' ({_KINDS_TEXT})")
    return list(dict.fromkeys(out))


def _expand_movingai(spec: str, rest: str, data_dir) -> list[str]:
    name, _, selection = rest.rpartition(":")
    if not name or not selection:
        raise ProblemError(f"{spec}: expected movingai:<map>:<index, a-b, bK, bK-L or all>")
    if re.fullmatch(r"\d+(?:-\d+)?", selection) and not _is_glob(name):
        return [f"movingai:{name}:{i}" for i in _range(selection, spec)]  # no file read
    if selection == "all":
        buckets = None
    elif selection.startswith("b"):
        buckets = set(_range(selection[1:], spec))
    elif re.fullmatch(r"\d+(?:-\d+)?", selection):
        buckets = None
    else:
        raise ProblemError(f"{spec}: unknown scenario selection '{selection}' (an index, a-b, "
                           "bK, bK-L or all)")
    data = Path(data_dir) if data_dir is not None else None
    names = _movingai_glob(name, spec, data) if _is_glob(name) else [name]
    out = []
    for map_name in names:
        _, scen_path = _movingai_files(map_name, _data_dir_for(map_name, data))
        scenarios = _cached_scenarios(str(scen_path))
        if selection.startswith("b") or selection == "all":
            out += [f"movingai:{map_name}:{i}" for i, s in enumerate(scenarios)
                    if buckets is None or s.bucket in buckets]
        else:
            out += [f"movingai:{map_name}:{i}" for i in _range(selection, spec)
                    if i < len(scenarios)]
    if not out:
        raise ProblemError(f"{spec}: no scenario matches '{selection}'")
    return out


def _is_glob(name: str) -> bool:
    return any(c in name for c in "*?[")


def _movingai_glob(pattern: str, spec: str, data_dir: Path | None) -> list[str]:
    """Stems of the ``.map`` files in the data directory matching ``pattern`` that have a
    scenario file, sorted."""
    directory = data_dir if data_dir is not None else default_data_dir()
    if not directory.is_dir():
        raise ProblemError(f"{spec}: MovingAI directory {directory} not found")
    stems = sorted(p.stem for p in directory.glob("*.map")
                   if fnmatch.fnmatchcase(p.stem, pattern) and _scenario_files(p))
    if not stems:
        raise ProblemError(f"{spec}: no map with scenarios matches '{pattern}' in {directory}")
    return stems


def _cell(text: str, spec: str) -> tuple[int, int]:
    m = re.fullmatch(r"(-?\d+),(-?\d+)", text)
    if not m:
        raise ProblemError(f"{spec}: expected a cell 'x,y', got '{text}'")
    return int(m[1]), int(m[2])


def _checked(spec: str, grid: GridMap, start, goal, reference: float | None = None) -> Problem:
    for what, (x, y) in (("start", start), ("goal", goal)):
        if not grid.is_free(x, y):
            raise ProblemError(f"{spec}: {what} cell ({x}, {y}) is outside the map or blocked")
    if not reachable(grid.occupancy, start, goal):
        raise ProblemError(f"{spec}: the goal is not reachable from the start")
    return Problem(spec, grid, tuple(start), tuple(goal), reference)


PAPER_SCENARIOS = "paper.scen"


def _paper_scenarios(paper_dir: Path) -> dict[str, tuple[tuple[int, int], tuple[int, int]]]:
    """``{map name: (start, goal)}`` from ``paper.scen`` (its map column names the YAML)."""
    scen = paper_dir / PAPER_SCENARIOS
    if not scen.is_file():
        raise ProblemError(f"paper: no scenario file {scen}")
    out = {}
    for s in _cached_scenarios(str(scen)):
        out.setdefault(Path(s.map_name).stem, (s.start, s.goal))
    return out


def _stamp(path: str) -> tuple[str, int, int]:
    st = Path(path).stat()
    return path, st.st_mtime_ns, st.st_size


@functools.lru_cache(maxsize=64)
def _load_map_at(stamp: tuple[str, int, int]) -> GridMap:
    return load_map(stamp[0])


@functools.lru_cache(maxsize=16)
def _load_scenarios_at(stamp: tuple[str, int, int]):
    return load_scenarios(stamp[0])


def _cached_map(path: str) -> GridMap:
    """A worker runs many jobs on one map: parse it once (again if the file changes), but
    hand every problem a new :class:`GridMap` object, so nothing a run caches with the map
    (distance fields, landmarks, padded copies, all keyed by the object) reaches the next
    run: each run pays the same per-map costs."""
    return dataclasses.replace(_load_map_at(_stamp(path)))


def _cached_scenarios(path: str):
    return _load_scenarios_at(_stamp(path))


def _scenario_files(map_path: Path) -> list[Path]:
    stem = map_path.stem
    return sorted(map_path.parent.glob(f"{stem}.map.scen")) or sorted(
        map_path.parent.glob(f"{stem}-*.scen"))


def _data_dir_for(name: str, data_dir) -> Path | None:
    """The MovingAI directory a map name needs: none for a path to a ``.map`` file."""
    if Path(name).suffix == ".map":
        return None
    return Path(data_dir) if data_dir is not None else default_data_dir()


def _movingai_files(name: str, data_dir: Path | None) -> tuple[Path, Path]:
    given = Path(name)
    map_path = given if given.suffix == ".map" else data_dir / f"{name}.map"
    if not map_path.is_file():
        raise ProblemError(f"movingai:{name}: map file {map_path} not found")
    scens = _scenario_files(map_path)
    if not scens:
        raise ProblemError(f"movingai:{name}: no scenario file {map_path.stem}*.scen beside "
                           "the map")
    return map_path, scens[0]


def load_problem(spec: str, *, data_dir: str | Path | None = None,
                 paper_dir: str | Path | None = None) -> Problem:
    """Resolve one (expanded) spec into a :class:`Problem`. Raises :class:`ProblemError`."""
    kind, _, rest = spec.partition(":")
    if kind == "random":
        m = re.fullmatch(r"(\d+)x(\d+):([0-9.]+):(\d+)", rest)
        if not m:
            raise ProblemError(f"{spec}: expected random:<W>x<H>:<density>:<seed>")
        w, h = int(m[1]), int(m[2])
        grid = random_map(w, h, float(m[3]), int(m[4]))
        return Problem(spec, grid, (0, 0), (w - 1, h - 1))
    if kind == "movingai":
        name, _, idx = rest.rpartition(":")
        if not name or not idx.isdigit():
            raise ProblemError(f"{spec}: expected movingai:<map>:<index>")
        map_path, scen_path = _movingai_files(name, _data_dir_for(name, data_dir))
        scenarios = _cached_scenarios(str(scen_path))
        i = int(idx)
        if i >= len(scenarios):
            raise ProblemError(f"{spec}: {scen_path.name} has only {len(scenarios)} scenarios")
        grid = _cached_map(str(map_path))
        s = scenarios[i]
        return _checked(spec, grid, s.start, s.goal, s.optimal_length)
    if kind == "paper":
        paper = Path(paper_dir) if paper_dir is not None else default_paper_dir()
        entries = _paper_scenarios(paper)
        path = paper / f"{rest}.yaml"
        if rest not in entries or not path.is_file():
            raise ProblemError(f"{spec}: no paper map '{rest}' (have: {', '.join(entries)})")
        start, goal = entries[rest]
        return _checked(spec, _cached_map(str(path)), start, goal)
    if kind == "map":
        parts = rest.rsplit(":", 2)
        if len(parts) != 3:
            raise ProblemError(f"{spec}: expected map:<path>:<sx>,<sy>:<gx>,<gy>")
        path = Path(parts[0])
        if not path.is_file():
            raise ProblemError(f"{spec}: map file {path} not found")
        return _checked(spec, _cached_map(str(path.resolve())), _cell(parts[1], spec),
                        _cell(parts[2], spec))
    if is_user_spec(spec):
        return load_user_problem(spec)
    raise ProblemError(f"{spec}: unknown problem kind '{kind}' ({_KINDS_TEXT})")


# -- user problems -------------------------------------------------------------------------
_IDENTIFIER = r"[A-Za-z_][A-Za-z0-9_]*"
_MODULE = re.compile(rf"{_IDENTIFIER}(?:\.{_IDENTIFIER})*")
_FUNCTION = re.compile(_IDENTIFIER)

#: Sample spacing along a path, as a fraction of the space's maximum extent (OMPL's
#: ``getMaximumExtent``), for the metrics of a clearance function: 1.5 cm for the 20 m x 20 m
#: SE2 yard of ``examples/own_problem.py`` (extent 29.9).
CLEARANCE_SPACING = 5e-4

FORMS = ("og.SimpleSetup", "(si, pdef)", "(setup, world)", "(si, pdef, world)")


def parse_user_spec(spec: str) -> tuple[str, str] | None:
    """``(module or file, function)`` when ``spec`` has the form ``module.name:function`` or
    ``path/file.py:function``; None otherwise."""
    target, sep, function = spec.rpartition(":")
    if not sep or not _FUNCTION.fullmatch(function):
        return None
    if target.endswith(".py") or _MODULE.fullmatch(target):
        return target, function
    return None


def is_user_spec(spec: str) -> bool:
    """True when ``spec`` names a user problem function (see :func:`parse_user_spec`)."""
    return parse_user_spec(spec) is not None


def _import_file(path: Path, spec: str):
    resolved = path.resolve()
    if not resolved.is_file():
        raise ProblemError(f"{spec}: no such file {path}")
    # one module per file and process, under a name of its own (two files called
    # problem.py do not collide)
    name = "_improved_astar_user_" + hashlib.sha1(str(resolved).encode()).hexdigest()[:12]
    if name in sys.modules:
        return sys.modules[name]
    loader_spec = importlib.util.spec_from_file_location(name, resolved)
    module = importlib.util.module_from_spec(loader_spec)
    sys.modules[name] = module
    try:
        loader_spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


def _import_module(name: str):
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        top = name.split(".")[0]
        if exc.name not in (top, name) or os.getcwd() in sys.path:
            raise
    # a console script's sys.path starts at its bin directory, not where the user stands
    sys.path.insert(0, os.getcwd())
    return importlib.import_module(name)


def _function(spec: str) -> Callable[[], Any]:
    parsed = parse_user_spec(spec)
    if parsed is None:
        raise ProblemError(f"{spec}: expected MODULE:FUNCTION or FILE.py:FUNCTION")
    target, name = parsed
    try:
        if target.endswith(".py"):
            module = _import_file(Path(target), spec)
        else:
            module = _import_module(target)
    except ProblemError:
        raise
    except ModuleNotFoundError as exc:
        raise ProblemError(f"{spec}: cannot import '{target}' ({exc}); run from the "
                               "directory that holds it, or give FILE.py:FUNCTION") from None
    except Exception as exc:  # the user's module failed while importing
        raise ProblemError(f"{spec}: importing '{target}' failed: "
                               f"{type(exc).__name__}: {exc}") from None
    fn = getattr(module, name, None)
    if not callable(fn):
        found = sorted(n for n, v in vars(module).items()
                       if callable(v) and not n.startswith("_")
                       and getattr(v, "__module__", None) == module.__name__)
        raise ProblemError(f"{spec}: '{target}' has no function '{name}'"
                               + (f" (functions: {', '.join(found)})" if found else ""))
    return fn


def _start_states(pdef) -> list:
    """The start states of ``pdef``, as views owned by it. (Never ``pdef.getStartState``: in
    the 2.0.1 wheel its result is owned by Python too, and the state is freed twice.)"""
    import ompl.base as ob

    inputs = ob.PlannerInputStates()
    inputs.use(pdef)
    out = []
    while (state := inputs.nextStart()) is not None:  # the valid ones, as a planner sees
        out.append(state)
    return out


def _setup_from(si, pdef, spec: str):
    """A ``SimpleSetup`` over ``si`` with ``pdef``'s starts, goal and objective (the wheel
    binds no ``setProblemDefinition``)."""
    import ompl.geometric as og

    setup = og.SimpleSetup(si)
    starts = _start_states(pdef)
    if not starts:
        raise ProblemError(f"{spec}: the problem definition has no valid start state")
    for state in starts:
        setup.addStartState(state)  # copied
    goal = pdef.getGoal()
    if goal is None:
        raise ProblemError(f"{spec}: the problem definition has no goal")
    setup.setGoal(goal)
    if pdef.hasOptimizationObjective():
        setup.setOptimizationObjective(pdef.getOptimizationObjective())
    return setup


def _cell_of(grid: GridMap, state) -> tuple[int, int] | None:
    from ..ompl.spaces import state_to_array

    mx, my = grid.to_map(state_to_array(state)[None, :2])[0]
    cell = (int(np.floor(mx)), int(np.floor(my)))
    return cell if grid.in_bounds(*cell) else None


def _normalise(value, spec: str) -> Problem:
    import ompl.base as ob
    import ompl.geometric as og

    from ..ompl.spaces import space_kind

    parts = list(value) if isinstance(value, tuple) else [value]
    world = None
    if len(parts) >= 2 and (parts[-1] is None or isinstance(parts[-1], GridMap) or (
            callable(parts[-1]) and not isinstance(parts[-1], (ob.ProblemDefinition,
                                                               og.SimpleSetup)))):
        world = parts.pop()  # None: no world given
    if len(parts) == 1 and isinstance(parts[0], og.SimpleSetup):
        setup = parts[0]
    elif (len(parts) == 2 and isinstance(parts[0], ob.SpaceInformation)
          and isinstance(parts[1], ob.ProblemDefinition)):
        setup = _setup_from(parts[0], parts[1], spec)
    else:
        got = ", ".join(type(p).__name__ for p in (value if isinstance(value, tuple)
                                                   else [value]))
        raise ProblemError(f"{spec}: the function returned ({got}); expected one of "
                               f"{', '.join(FORMS)}, world = a GridMap or a clearance "
                               "function")
    si = setup.getSpaceInformation()
    try:
        space_kind(si)
    except ImprovedAStarError as exc:
        raise ProblemError(f"{spec}: {exc}") from None
    if setup.getProblemDefinition().getStartStateCount() == 0:
        raise ProblemError(f"{spec}: the setup has no start state")
    if not setup.getProblemDefinition().getGoal():
        raise ProblemError(f"{spec}: the setup has no goal")
    if isinstance(world, GridMap):
        world.check_unrotated(spec)  # the OMPL layer works in an axis-aligned frame
        pdef = setup.getProblemDefinition()
        goal = pdef.getGoal()
        goal_cell = _cell_of(world, goal.getState()) if isinstance(goal, ob.GoalState) else None
        starts = _start_states(pdef)
        start_cell = _cell_of(world, starts[0]) if starts else None
        return Problem(spec, world, start_cell, goal_cell, setup=setup)
    return Problem(spec, None, None, None, setup=setup, clearance=world)


def load_user_problem(spec: str) -> Problem:
    """Import and call the function ``spec`` names; its result as a :class:`Problem` (with
    ``setup``, and ``grid`` or ``clearance`` when it gave one).
    Every failure (import, the call, a result of the wrong kind) is one
    :class:`ProblemError` naming the spec.

    Examples
    --------
    >>> p = load_user_problem("examples/own_problem.py:problem")  # doctest: +SKIP
    >>> p.is_user, p.grid is None, p.clearance is not None
    (True, True, True)
    """
    fn = _function(spec)
    try:
        value = fn()
    except Exception as exc:
        raise ProblemError(f"{spec}: calling {fn.__name__}() failed: "
                               f"{type(exc).__name__}: {exc}") from None
    return _normalise(value, spec)


def _clearance_values(clearance, points: np.ndarray) -> np.ndarray:
    d = np.asarray(clearance(points), dtype=float).reshape(-1)
    if d.shape != (len(points),):
        raise ProblemError(f"the clearance function returned {d.size} values for "
                               f"{len(points)} points; expected one distance per point")
    return d


def path_clearance(clearance, points: np.ndarray, spacing: float) -> tuple[float, bool]:
    """``(min_clearance, exact_free)`` of the polyline ``points`` ``(N, 2)`` under a
    clearance function: the smallest distance at samples at most ``spacing`` apart (every
    vertex included), and whether it exceeds ``spacing / 2`` everywhere, which for a
    1-Lipschitz distance proves the whole curve free."""
    from ..metrics import resample

    samples = resample(points, spacing)
    d = _clearance_values(clearance, samples)
    nearest = float(d.min())
    return nearest, bool(np.all(d > spacing / 2))


def clearance_repulsion(clearance, points: np.ndarray, radius: float, step: float
                        ) -> tuple[np.ndarray, np.ndarray]:
    """The RK4 smoother's repulsion from a clearance function: the distance (``inf`` beyond
    ``radius``, 0 inside an obstacle) and the unit direction away from the nearest obstacle,
    its gradient by central differences of ``step``."""
    p = np.asarray(points, float)
    d = _clearance_values(clearance, p)
    offsets = np.array([[step, 0.0], [-step, 0.0], [0.0, step], [0.0, -step]])
    probes = _clearance_values(clearance, (p[:, None, :] + offsets[None]).reshape(-1, 2))
    probes = probes.reshape(len(p), 4)
    grad = np.column_stack([probes[:, 0] - probes[:, 1], probes[:, 2] - probes[:, 3]])
    norm = np.linalg.norm(grad, axis=1)
    direction = np.zeros_like(p)
    ok = norm > 0
    direction[ok] = grad[ok] / norm[ok, None]
    out = np.where(d > radius, np.inf, np.maximum(d, 0.0))
    return out, direction
