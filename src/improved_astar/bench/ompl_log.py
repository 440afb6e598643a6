"""OMPL's benchmark log format: adding run properties to a log, and the log -> SQLite step.

Why this exists: in the ompl 2.0.1 wheel, properties a Python post-run event writes into the
``RunProperties`` it is handed are lost (the binding passes a copy), so they never reach
``saveResultsToFile`` nor the database. The harness therefore computes its metrics in the
post-run event, keeps them in Python, and splices them into the log text OMPL wrote: each
planner block lists ``P properties for each run`` (``name TYPE`` lines) followed by ``R runs``
lines of ``value; value; ...; ``. :func:`add_run_properties` appends our names to that list
and our values to every run line, so OMPL's own parser (``ompl.tools.readBenchmarkLog``)
turns them into ordinary columns of the ``runs`` table, exactly like OMPL's properties.

Progress properties are lost the same way: the wheel binds no way to register one
(``Planner.getPlannerProgressProperties`` only reads them), so a Python planner's progress
(ImprovedAStar's best cost per solution found) is spliced into its block by
:func:`add_progress`, in the format of OMPL's own progress data, for the ``progress`` table.
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import sqlite3
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["LogFormatError", "add_progress", "add_run_properties", "build_database",
           "format_value", "merge_logs"]

_TYPES = ("REAL", "INTEGER", "BOOLEAN")
_COUNT = re.compile(r"^(\d+) (planners|common properties|properties for each run|runs|"
                    r"progress properties for each run)$")


class LogFormatError(ValueError):
    """Text that does not follow OMPL's benchmark log format."""


def format_value(value, type_: str) -> str:
    """A Python value as OMPL writes it into a log (``nan`` becomes NULL in the database)."""
    if value is None:
        return "nan"
    if type_ == "BOOLEAN":
        return "1" if value else "0"
    if type_ == "INTEGER":
        return str(int(value))
    v = float(value)
    return repr(v) if math.isfinite(v) else "nan"


def _count(line: str, what: str) -> int:
    m = _COUNT.match(line.strip())
    if not m or m[2] != what:
        raise LogFormatError(f"expected '<n> {what}', got {line!r}")
    return int(m[1])


# -- the log's structure ----------------------------------------------------------
_EXP_PROP = re.compile(r"^(\S+) (\S+) = (.*)$")


@dataclass
class _Block:
    """One planner block of a log, as line lists."""

    name: str
    common: list[str]
    props: list[str]
    runs: list[str]
    progress_props: list[str] | None = None
    progress_runs: list[str] = field(default_factory=list)

    def key(self) -> tuple:
        return (self.name, tuple(self.common), tuple(self.props),
                None if self.progress_props is None else tuple(self.progress_props))

    def lines(self) -> list[str]:
        out = [self.name, f"{len(self.common)} common properties", *self.common,
               f"{len(self.props)} properties for each run", *self.props,
               f"{len(self.runs)} runs", *self.runs]
        if self.progress_props is not None:
            out += [f"{len(self.progress_props)} progress properties for each run",
                    *self.progress_props, f"{len(self.progress_runs)} runs",
                    *self.progress_runs]
        return out + ["."]


def _parse(log: str) -> tuple[list[str], list[tuple[str, str, str]], int, list[_Block]]:
    """``(head lines, experiment properties (name, type, value), index of the properties
    in the head or -1, planner blocks)`` of one log."""
    lines = log.rstrip("\n").split("\n")
    try:
        i = max(n for n, ln in enumerate(lines) if ln.startswith("|>>>")) + 1
    except ValueError:
        raise LogFormatError("no '|>>>' block end: not an OMPL benchmark log") from None
    while i < len(lines) and not lines[i].strip().endswith(" planners"):
        i += 1
    if i == len(lines):
        raise LogFormatError("no '<n> planners' line")
    head = lines[:i]
    props, at = [], -1
    for n, ln in enumerate(head):
        m = re.match(r"^(\d+) experiment properties$", ln.strip())
        if m:
            at = n
            for entry in head[n + 1:n + 1 + int(m[1])]:
                pm = _EXP_PROP.match(entry)
                if pm is None:
                    raise LogFormatError(f"bad experiment property line {entry!r}")
                props.append((pm[1], pm[2], pm[3]))
            break
    n_planners = _count(lines[i], "planners")
    i += 1
    blocks = []
    for _ in range(n_planners):
        name = lines[i]
        n = _count(lines[i + 1], "common properties")
        common = lines[i + 2:i + 2 + n]
        i += 2 + n
        n = _count(lines[i], "properties for each run")
        decl = lines[i + 1:i + 1 + n]
        i += 1 + n
        n = _count(lines[i], "runs")
        block = _Block(name, common, decl, lines[i + 1:i + 1 + n])
        i += 1 + n
        if lines[i].strip() != ".":
            n = _count(lines[i], "progress properties for each run")
            block.progress_props = lines[i + 1:i + 1 + n]
            i += 1 + n
            n = _count(lines[i], "runs")
            block.progress_runs = lines[i + 1:i + 1 + n]
            i += 1 + n
        if lines[i].strip() != ".":
            raise LogFormatError(f"{name}: expected '.' at the end of the planner block")
        i += 1
        blocks.append(block)
    return head, props, at, blocks


def _splice(log: str, planner_runs: dict[str, Sequence], what: str, edit) -> str:
    """``log`` with ``edit(block, runs)`` applied to each planner block named in
    ``planner_runs`` (one entry of ``what`` per run of the block, in run order)."""
    head, _, _, blocks = _parse(log)
    seen = set()
    for block in blocks:
        runs = planner_runs.get(block.name)
        if runs is None:
            continue
        seen.add(block.name)
        if len(runs) != len(block.runs):
            raise ValueError(f"{block.name}: {what} for {len(runs)} runs, the log has "
                             f"{len(block.runs)}")
        edit(block, runs)
    missing = set(planner_runs) - seen
    if missing:
        raise ValueError(f"planners not in the log: {sorted(missing)}")
    return _join(head, blocks, log.endswith("\n"))


def add_run_properties(log: str, planner_runs: dict[str, Sequence[dict[str, tuple[str, object]]]]
                       ) -> str:
    """Return ``log`` with extra run properties spliced into planner blocks.

    ``planner_runs`` maps a planner's name as the log writes it (``geometric_<name>``) to one
    dict per run, in run order, of ``{property name: (TYPE, value)}`` with TYPE one of REAL,
    INTEGER, BOOLEAN. Every run of a planner must have the same property names. Names become
    database columns with spaces turned into ``_`` (OMPL's rule), so use letters, digits,
    spaces and ``_`` only. Planners not named are left untouched.
    """
    def edit(block: _Block, extra) -> None:
        names = list(extra[0]) if extra else []
        for prop in names:
            if not re.fullmatch(r"[A-Za-z0-9_ ]+", prop):
                raise ValueError(f"property name {prop!r}: use letters, digits, spaces, _")
            if extra[0][prop][0] not in _TYPES:
                raise ValueError(f"property {prop!r}: type must be one of {_TYPES}")
        for r, run in enumerate(extra):
            if list(run) != names:
                raise ValueError(f"{block.name}: run {r} has different property names")
            block.runs[r] += "".join(f"{format_value(v, t)}; " for t, v in run.values())
        block.props += [f"{prop} {extra[0][prop][0]}" for prop in names]

    return _splice(log, planner_runs, "extra properties", edit)


def add_progress(log: str, properties: dict[str, str],
                 planner_runs: dict[str, Sequence[Sequence[dict[str, object]]]]) -> str:
    """Return ``log`` with progress data for planner blocks that have none.

    ``properties`` declares the progress properties ``{name: TYPE}``, ``time`` (REAL) among
    them; ``planner_runs`` maps a planner's name as the log writes it to one list per run, in
    run order, of samples ``{name: value}`` with exactly those names (a run may have none),
    their times unique within the run (the database keys samples by run and time). They are
    written as OMPL's progress thread writes its own (names sorted, as its map sorts them),
    and ``readBenchmarkLog`` reads them into the ``progress`` table. A planner whose block
    holds progress data already (OMPL's own) is an error.
    """
    if properties.get("time") != "REAL" or set(properties.values()) - set(_TYPES):
        raise ValueError(f"progress properties need 'time' REAL, types of {_TYPES}: "
                         f"{properties}")
    names = sorted(properties)

    def edit(block: _Block, runs) -> None:
        if block.progress_props is not None:
            raise ValueError(f"{block.name}: the log has progress data already")
        for run in runs:
            if any(sorted(sample) != names for sample in run):
                raise ValueError(f"{block.name}: a sample without exactly {names}")
            if len({sample["time"] for sample in run}) != len(run):
                raise ValueError(f"{block.name}: two samples of one run at the same time")
        block.progress_props = [f"{name} {properties[name]}" for name in names]
        block.progress_runs = ["".join("".join(f"{format_value(sample[n], properties[n])},"
                                               for n in names) + ";" for sample in run)
                               for run in runs]

    return _splice(log, planner_runs, "progress", edit)


# -- one experiment from many logs ----------------------------------------------------------
def _join(head: list[str], blocks: list[_Block], newline: bool = True) -> str:
    lines = [*head, f"{len(blocks)} planners"]
    for b in blocks:
        lines += b.lines()
    return "\n".join(lines) + ("\n" if newline else "")


def merge_logs(logs: Sequence[str]) -> str:
    """One OMPL benchmark log (one experiment) from logs of the same experiment.

    Runs of the same planner block (same name, settings and properties) are concatenated, so
    Planner Arena shows the planners side by side. Numeric experiment properties (a job's run
    seed) become run properties of each of its runs; the others are kept when equal in all
    logs and dropped otherwise (a job's id, its planner). The head (set-up, CPU, seed) is the
    first log's; "runs per planner" is the largest count and the collection time the sum.
    """
    if not logs:
        raise ValueError("no logs to merge")
    parsed = [_parse(text) for text in logs]
    names = {next((ln for ln in head if ln.startswith("Experiment ")), "") for head, *_ in parsed}
    if len(names) != 1:
        raise ValueError(f"logs of different experiments: {sorted(names)}")
    all_props = [props for _, props, _, _ in parsed]
    typed = [{(nm, ty) for nm, ty, _ in props} for props in all_props]
    per_run = [(nm, ty) for nm, ty, _ in all_props[0]
               if ty in ("INTEGER", "REAL") and all((nm, ty) in t for t in typed)]
    common = [p for p in all_props[0] if (p[0], p[1]) not in per_run
              and all(p in other for other in all_props[1:])]
    merged: dict[tuple, _Block] = {}
    total_time = 0.0
    for head, props, _, blocks in parsed:
        values = {(nm, ty): v for nm, ty, v in props}
        extra = "".join(f"{values[p]}; " for p in per_run)
        for ln in head:
            m = re.match(r"^(\S+) seconds spent to collect the data$", ln.strip())
            if m:
                total_time += float(m[1])
        for b in blocks:
            b.props = b.props + [f"{nm} {ty}" for nm, ty in per_run]
            b.runs = [run + extra for run in b.runs]
            into = merged.get(b.key())
            if into is None:
                merged[b.key()] = b
            else:
                into.runs += b.runs
                into.progress_runs += b.progress_runs
    head, _, at, _ = parsed[0]
    out = list(head)
    if at >= 0:
        n_old = len(all_props[0])
        out[at:at + 1 + n_old] = [f"{len(common)} experiment properties",
                                  *(f"{nm} {ty} = {v}" for nm, ty, v in common)]
    runs_per = max(len(b.runs) for b in merged.values()) if merged else 0
    for n, ln in enumerate(out):
        if re.match(r"^\S+ runs per planner$", ln.strip()):
            out[n] = f"{runs_per} runs per planner"
        elif re.match(r"^\S+ seconds spent to collect the data$", ln.strip()):
            out[n] = f"{total_time:g} seconds spent to collect the data"
    return _join(out, list(merged.values()))


def build_database(db_path: str | Path, log_paths: Sequence[str | Path]) -> Path:
    """(Re)create the SQLite database Planner Arena reads from OMPL logs, with OMPL's own
    ``readBenchmarkLog`` and ``computeViews`` (their progress chatter is kept off stdout)."""
    from ompl.tools import computeViews, readBenchmarkLog

    db = Path(db_path)
    if db.exists():
        db.unlink()
    with contextlib.redirect_stdout(io.StringIO()):
        readBenchmarkLog(str(db), [str(p) for p in log_paths], False)
        computeViews(str(db), False)
    return db


def read_table(db_path: str | Path, sql: str, params: Sequence = ()) -> list[dict]:
    """Rows of a query as dicts (a small helper for reports and tests)."""
    con = sqlite3.connect(str(db_path))
    try:
        con.row_factory = sqlite3.Row
        return [dict(r) for r in con.execute(sql, params)]
    finally:
        con.close()
