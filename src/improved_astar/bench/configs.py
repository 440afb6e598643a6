"""Planner and pipeline configurations: one small TOML file each, the single place a
configuration gets its name.

Layout (``./planners`` when it exists, else the copy shipped in the package,
``improved_astar/data/planners``, which a test keeps identical to the repository's
``planners/``)::

    planners/<name>.toml             a planner configuration (or a sweep of them)
    planners/pipelines/<name>.toml   a smoothing pipeline

A planner file::

    description = "Improved A*, k = 2, exact lattice mode"
    type = "grid"              # grid: improved_astar.search.plan on the occupancy grid
                               # lattice: improved_astar.ompl.ImprovedAStar (SE2 lattice)
                               # ompl: an ompl.geometric planner, by class name
    [params]                   # keyword arguments of plan() / ImprovedAStar, or OMPL
    method = "improved"        # parameters by their OMPL names (range -> setRange)
    k = 2.0
    mode = "exact"

(``type = "ompl"`` also needs ``planner = "RRTstar"``.) The file stem is the configuration's
name. A sweep is one file with a ``[matrix]`` of parameter lists and a ``name`` template: one
configuration per combination, each list's value added to ``params`` and filled into
``name`` and ``description`` (numbers as ``{:g}``)::

    name = "improved_k{k}_{mode}"
    [matrix]
    k = [0.0, 1.0, 2.0]
    mode = ["exact", "paper"]

A pipeline file::

    description = "reduceVertices, then the RK4 smoother"
    stages = ["reduceVertices", "rk4"]

Every error raised here is a :class:`ConfigError` whose message starts with the file and the
key, e.g. ``planners/rrtstar.toml: params.rnage: unknown parameter (did you mean 'range'?)``.
"""

from __future__ import annotations

import difflib
import inspect
import itertools
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..data import planners_dir
from ..errors import ImprovedAStarError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = [
    "ConfigError",
    "PipelineConfig",
    "PlannerConfig",
    "default_config_dir",
    "load_pipeline",
    "load_pipelines",
    "load_planner",
    "load_planner_file",
    "load_planners",
]

PLANNER_TYPES = ("grid", "lattice", "ompl")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$")
_PLANNER_KEYS = ("description", "type", "planner", "params", "name", "matrix")
_PIPELINE_KEYS = ("description", "stages")


class ConfigError(ImprovedAStarError, ValueError):
    """A bad configuration file; the message names the file and the key."""

    def __init__(self, path: str | Path, key: str | None, message: str):
        where = f"{path}: {key}" if key else f"{path}"
        super().__init__(f"{where}: {message}")
        self.path = str(path)
        self.key = key


@dataclass(frozen=True)
class PlannerConfig:
    """A named planner configuration (plain data: it travels inside jobs)."""

    name: str
    type: str
    params: dict[str, Any] = field(default_factory=dict)
    planner: str = ""  # OMPL class name for type "ompl"
    description: str = ""
    source: str = ""

    @property
    def deterministic(self) -> bool:
        """Grid and lattice searches return the same path on every run; OMPL's sample."""
        return self.type != "ompl"

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "type": self.type, "planner": self.planner,
                "params": dict(self.params), "description": self.description}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PlannerConfig:
        return cls(d["name"], d["type"], dict(d.get("params", {})), d.get("planner", ""),
                   d.get("description", ""))


@dataclass(frozen=True)
class PipelineConfig:
    """A named smoothing pipeline: stage names run in order (empty = the raw path)."""

    name: str
    stages: tuple[str, ...] = ()
    description: str = ""
    source: str = ""

    @property
    def key(self) -> str:
        """The name made safe as an SQL column prefix (``reduceVertices+rk4`` ->
        ``reduceVertices_rk4``)."""
        return re.sub(r"[^A-Za-z0-9_]", "_", self.name)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "stages": list(self.stages), "description": self.description}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PipelineConfig:
        return cls(d["name"], tuple(d.get("stages", ())), d.get("description", ""))


def default_config_dir() -> Path:
    """``./planners`` when it exists (the user's own, editable), else the packaged ones."""
    here = Path.cwd() / "planners"
    if here.is_dir():
        return here
    return planners_dir()


# -- loading -------------------------------------------------------------------------------
def _read_toml(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise ConfigError(path, None, "no such configuration file")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(path, None, f"invalid TOML ({exc})") from None


def _unknown(path: Path, key: str, known, what: str = "key", value: str | None = None
             ) -> ConfigError:
    """'unknown <what>' with the closest known name to ``value`` (default: the key's last
    part) as a suggestion."""
    probe = value if value is not None else key.split(".")[-1]
    close = difflib.get_close_matches(probe, list(known), n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else f" (known: {', '.join(known)})"
    return ConfigError(path, key, f"unknown {what}{hint}")


def _check_name(path: Path) -> str:
    name = path.stem
    if not _NAME.match(name):
        raise ConfigError(path, None, f"file name '{name}' is not a valid configuration name "
                                      "(letters, digits, _ . + -)")
    return name


def _read_config(path: Path, keys: tuple[str, ...]) -> tuple[dict[str, Any], str]:
    """A configuration file's table (only ``keys`` allowed) and its stem (the name)."""
    data = _read_toml(path)
    name = _check_name(path)
    for key in data:
        if key not in keys:
            raise _unknown(path, key, keys)
    return data, name


def load_planner_file(path: str | Path) -> list[PlannerConfig]:
    """Read and validate one planner file: its configuration, or every configuration of its
    ``[matrix]`` sweep, in the matrix's order."""
    p = Path(path)
    data, stem = _read_config(p, _PLANNER_KEYS)
    if "type" not in data:
        raise ConfigError(p, "type", f"missing (one of {', '.join(PLANNER_TYPES)})")
    ptype = data["type"]
    if ptype not in PLANNER_TYPES:
        raise _unknown(p, "type", PLANNER_TYPES, what=f"planner type '{ptype}'", value=str(ptype))
    params = data.get("params", {})
    if not isinstance(params, dict):
        raise ConfigError(p, "params", "must be a table of parameters")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ConfigError(p, "description", "must be a string")
    planner = data.get("planner", "")
    if ptype != "ompl" and "planner" in data:
        raise ConfigError(p, "planner", f"only used with type = \"ompl\" (this is {ptype!r})")
    if ptype == "ompl" and not planner:
        raise ConfigError(p, "planner", "missing: the ompl.geometric class name, e.g. RRTstar")
    out = []
    for name, values in _variants(p, stem, data):
        merged = {**params, **values}
        try:
            text = description.format(**{k: _show(v) for k, v in values.items()})
        except (KeyError, IndexError, ValueError) as exc:
            raise ConfigError(p, "description", f"bad placeholder ({exc})") from None
        if ptype == "ompl":
            _validate_ompl(p, planner, merged)
        elif ptype == "grid":
            _validate_grid(p, merged)
        else:
            _validate_lattice(p, merged)
        out.append(PlannerConfig(name, ptype, merged, planner, text, str(p)))
    return out


def load_planner(path: str | Path) -> PlannerConfig:
    """Read and validate a planner file of one configuration (a sweep: ``ConfigError``)."""
    configs = load_planner_file(path)
    if len(configs) != 1:
        raise ConfigError(path, "matrix", f"a sweep of {len(configs)} configurations; use "
                                          "load_planner_file()")
    return configs[0]


def _show(value) -> str:
    """A matrix value as it appears in names: numbers as ``{:g}``, anything else as str."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{value:g}"
    return str(value)


def _variants(path: Path, stem: str, data: dict[str, Any]) -> list[tuple[str, dict]]:
    """``(name, matrix values)`` of each configuration a file describes."""
    matrix = data.get("matrix")
    template = data.get("name")
    if matrix is None:
        if template is not None:
            raise ConfigError(path, "name", "only used with a [matrix] (the file stem is the "
                                            "name)")
        return [(stem, {})]
    if not isinstance(matrix, dict) or not matrix or not all(
            isinstance(v, list) and v for v in matrix.values()):
        raise ConfigError(path, "matrix", "must be a table of non-empty lists of values")
    if not isinstance(template, str):
        raise ConfigError(path, "name", "missing: a template naming each configuration, e.g. "
                                        "\"improved_k{k}\"")
    missing = [k for k in matrix if "{" + k + "}" not in template]
    if missing:
        raise ConfigError(path, "name", f"the template must use every matrix key; missing "
                                        f"{', '.join(missing)}")
    out, seen = [], set()
    for combo in itertools.product(*matrix.values()):
        values = dict(zip(matrix, combo, strict=True))
        try:
            name = template.format(**{k: _show(v) for k, v in values.items()})
        except (KeyError, IndexError, ValueError) as exc:
            raise ConfigError(path, "name", f"bad placeholder ({exc})") from None
        if not _NAME.match(name):
            raise ConfigError(path, "name", f"'{name}' is not a valid configuration name "
                                            "(letters, digits, _ . + -)")
        if name in seen:
            raise ConfigError(path, "name", f"two configurations named '{name}'")
        seen.add(name)
        out.append((name, values))
    return out


def load_pipeline(path: str | Path) -> PipelineConfig:
    """Read and validate one pipeline file; the file stem is the pipeline's name."""
    p = Path(path)
    data, name = _read_config(p, _PIPELINE_KEYS)
    if "stages" not in data:
        raise ConfigError(p, "stages", "missing (a list of stage names; [] for none)")
    stages = data["stages"]
    if not isinstance(stages, list) or not all(isinstance(s, str) for s in stages):
        raise ConfigError(p, "stages", "must be a list of stage names")
    from ..ompl.pipelines import STAGES as known  # the stages simplify_path runs
    for i, stage in enumerate(stages):
        if stage not in known:
            raise _unknown(p, f"stages[{i}]", known, what=f"stage '{stage}'", value=stage)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ConfigError(p, "description", "must be a string")
    return PipelineConfig(name, tuple(stages), description, str(p))


def _load_dir(directory: Path, names, loader, what: str):
    """Configurations of ``directory``'s files by name (``loader`` reads a file into a list),
    all of them in file order when ``names`` is None."""
    directory = Path(directory)
    if not directory.is_dir():
        raise ConfigError(directory, None, f"no such directory of {what}s")
    found: dict[str, Any] = {}
    for f in sorted(directory.glob("*.toml")):
        for cfg in loader(f):
            if cfg.name in found:
                raise ConfigError(f, None, f"{what} '{cfg.name}' is also defined in "
                                           f"{found[cfg.name].source}")
            found[cfg.name] = cfg
    if names is None:
        return list(found.values())
    out = []
    for n in names:
        if n not in found:
            close = difflib.get_close_matches(n, list(found), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(directory / f"{n}.toml", None, f"no {what} named '{n}'{hint}")
        out.append(found[n])
    return out


def load_planners(directory: str | Path | None = None, names=None) -> list[PlannerConfig]:
    """Load the named planner configurations (all of them when ``names`` is None)."""
    d = Path(directory) if directory is not None else default_config_dir()
    return _load_dir(d, names, load_planner_file, "planner configuration")


def load_pipelines(directory: str | Path | None = None, names=None) -> list[PipelineConfig]:
    """Load the named pipelines from ``<directory>/pipelines`` (all when ``names`` is None)."""
    d = Path(directory) if directory is not None else default_config_dir()
    return _load_dir(d / "pipelines", names, lambda f: [load_pipeline(f)], "pipeline")


# -- validation against the code the configuration will call -------------------------------
def _validate_grid(path: Path, params: dict[str, Any]) -> None:
    from dataclasses import fields

    from ..errors import ParameterError
    from ..search.options import SearchOptions

    known = [f.name for f in fields(SearchOptions)]
    for key in params:
        if key not in known:
            raise _unknown(path, f"params.{key}", known, what="parameter")
    for key, value in params.items():
        try:
            SearchOptions.check(key, value)
        except ParameterError as exc:
            raise ConfigError(path, f"params.{key}", f"bad value {value!r}: {exc}") from None
    try:
        SearchOptions(**params)
    except ParameterError as exc:  # a combination that does not go together
        raise ConfigError(path, "params", str(exc)) from None


def _validate_lattice(path: Path, params: dict[str, Any]) -> None:
    try:
        from ..ompl.planner import ImprovedAStar
    except ImportError as exc:  # pragma: no cover - planner.py is another module's job
        raise ConfigError(path, "type", f"lattice planner unavailable ({exc})") from None
    sig = inspect.signature(ImprovedAStar)
    known = [n for n in sig.parameters if n not in ("si", "self")]
    for key in params:
        if key not in known:
            raise _unknown(path, f"params.{key}", known, what="parameter")


def ompl_setter(param: str) -> str:
    """OMPL parameter name -> setter: ``goal_bias`` -> ``setGoalBias``."""
    return "set" + "".join(w[:1].upper() + w[1:] for w in param.split("_"))


def _validate_ompl(path: Path, planner: str, params: dict[str, Any]) -> None:
    import ompl.base as ob
    import ompl.geometric as og

    cls = getattr(og, planner, None)
    if not (isinstance(cls, type) and issubclass(cls, ob.Planner)):
        known = sorted(n for n in dir(og) if isinstance(getattr(og, n), type)
                       and issubclass(getattr(og, n), ob.Planner) and n != "Planner")
        raise _unknown(path, "planner", known, what=f"OMPL planner '{planner}'",
                       value=planner)
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    instance = cls(ob.SpaceInformation(space))
    settable = sorted(
        re.sub(r"(?<!^)([A-Z])", r"_\1", m[3:]).lower() for m in dir(instance)
        if m.startswith("set") and m not in ("setup", "setName", "setProblemDefinition"))
    for key, value in params.items():
        setter = getattr(instance, ompl_setter(key), None)
        if setter is None or key not in settable:
            raise _unknown(path, f"params.{key}", settable, what=f"{planner} parameter")
        try:
            setter(value)
        except (TypeError, ValueError) as exc:
            raise ConfigError(path, f"params.{key}", f"bad value {value!r}: {exc}") from None
