"""Benchmark problems: a map with a start and a goal cell, named by a plain spec string.

Spec strings (what jobs carry; :func:`expand_specs` turns ranges into single specs):

* ``paper:<name>``: a paper map shipped with the package (``improved_astar/data/maps``, the
  same files as the repository's ``examples/maps``), ``<name>.yaml`` with the start/goal of
  its line in ``paper.scen``; ``paper`` alone = every map listed there.
* ``movingai:<map>:<i>``: scenario ``i`` (0-based line of the ``.scen`` file) on MovingAI map
  ``<map>`` (a file stem in the data directory, e.g. ``arena``; the directory is ``data_dir``,
  else ``$IMPROVED_ASTAR_MOVINGAI``); ``<i>`` may be a range ``0-9``.
* ``random:<W>x<H>:<density>:<seed>``: a generated map, ``density`` the obstacle fraction in
  [0, 1), start cell ``(0, 0)``, goal ``(W-1, H-1)``; ``<seed>`` may be a range ``0-499``.
* ``map:<path>:<sx>,<sy>:<gx>,<gy>``: any map file :func:`improved_astar.maps.load_map` reads.

A problem is always solvable: generated maps are redrawn until the goal is reachable (4-connected,
which is exactly reachability under the no-corner-cutting rule), and loaded maps are checked.
"""

from __future__ import annotations

import functools
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..data import paper_maps_dir
from ..errors import ImprovedAStarError
from ..maps import GridMap, load_map, load_scenarios

__all__ = ["Problem", "ProblemError", "expand_specs", "load_problem", "random_map",
           "default_data_dir", "default_paper_dir"]

_MAX_DRAWS = 1000


class ProblemError(ImprovedAStarError, ValueError):
    """A problem spec that cannot be resolved; the message names the spec."""


@dataclass(frozen=True, eq=False)
class Problem:
    """A map and a start/goal pair of cells ``(x, y)``."""

    spec: str
    grid: GridMap
    start: tuple[int, int]
    goal: tuple[int, int]

    @property
    def family(self) -> str:
        """What a summary groups by: ``random:20x20:0.3``, ``movingai:arena``, ``paper:<name>``."""
        kind, _, rest = self.spec.partition(":")
        if kind in ("random", "movingai"):
            return kind + ":" + rest.rsplit(":", 1)[0]
        return self.spec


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
def _range(text: str, spec: str) -> list[int]:
    m = re.fullmatch(r"(\d+)(?:-(\d+))?", text)
    if not m:
        raise ProblemError(f"{spec}: expected an index or a range like 0-9, got '{text}'")
    lo = int(m[1])
    hi = int(m[2]) if m[2] is not None else lo
    if hi < lo:
        raise ProblemError(f"{spec}: empty range '{text}'")
    return list(range(lo, hi + 1))


def expand_specs(specs, *, paper_dir: str | Path | None = None) -> list[str]:
    """Expand ranges (``random:20x20:0.3:0-499``) and ``paper`` into single problem specs,
    validating the syntax; order is kept and duplicates dropped."""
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
            name, _, idx = rest.rpartition(":")
            if not name:
                raise ProblemError(f"{spec}: expected movingai:<map>:<index or a-b>")
            out += [f"movingai:{name}:{i}" for i in _range(idx, spec)]
        elif kind in ("paper", "map"):
            out.append(spec)
        else:
            raise ProblemError(f"{spec}: unknown problem kind '{kind}' "
                               "(paper, movingai, random, map)")
    return list(dict.fromkeys(out))


def _cell(text: str, spec: str) -> tuple[int, int]:
    m = re.fullmatch(r"(-?\d+),(-?\d+)", text)
    if not m:
        raise ProblemError(f"{spec}: expected a cell 'x,y', got '{text}'")
    return int(m[1]), int(m[2])


def _checked(spec: str, grid: GridMap, start, goal) -> Problem:
    for what, (x, y) in (("start", start), ("goal", goal)):
        if not grid.is_free(x, y):
            raise ProblemError(f"{spec}: {what} cell ({x}, {y}) is outside the map or blocked")
    if not reachable(grid.occupancy, start, goal):
        raise ProblemError(f"{spec}: the goal is not reachable from the start")
    return Problem(spec, grid, tuple(start), tuple(goal))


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
    """A worker runs many jobs on one map: read it once (again if the file changes)."""
    return _load_map_at(_stamp(path))


def _cached_scenarios(path: str):
    return _load_scenarios_at(_stamp(path))


def _movingai_files(name: str, data_dir: Path) -> tuple[Path, Path]:
    given = Path(name)
    map_path = given if given.suffix == ".map" else data_dir / f"{name}.map"
    if not map_path.is_file():
        raise ProblemError(f"movingai:{name}: map file {map_path} not found")
    stem = map_path.stem
    scens = sorted(map_path.parent.glob(f"{stem}.map.scen")) or sorted(
        map_path.parent.glob(f"{stem}-*.scen"))
    if not scens:
        raise ProblemError(f"movingai:{name}: no scenario file {stem}*.scen beside the map")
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
        data = Path(data_dir) if data_dir is not None else default_data_dir()
        map_path, scen_path = _movingai_files(name, data)
        scenarios = _cached_scenarios(str(scen_path))
        i = int(idx)
        if i >= len(scenarios):
            raise ProblemError(f"{spec}: {scen_path.name} has only {len(scenarios)} scenarios")
        grid = _cached_map(str(map_path))
        return _checked(spec, grid, scenarios[i].start, scenarios[i].goal)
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
    raise ProblemError(f"{spec}: unknown problem kind '{kind}' (paper, movingai, random, map)")
