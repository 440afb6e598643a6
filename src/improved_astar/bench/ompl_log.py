"""OMPL's benchmark log format: adding run properties to a log, and the log -> SQLite step.

Why this exists: in the ompl 2.0.1 wheel, properties a Python post-run event writes into the
``RunProperties`` it is handed are lost (the binding passes a copy), so they never reach
``saveResultsToFile`` nor the database. The harness therefore computes its metrics in the
post-run event, keeps them in Python, and splices them into the log text OMPL wrote: each
planner block lists ``P properties for each run`` (``name TYPE`` lines) followed by ``R runs``
lines of ``value; value; ...; ``. :func:`add_run_properties` appends our names to that list
and our values to every run line, so OMPL's own parser (``ompl.tools.readBenchmarkLog``)
turns them into ordinary columns of the ``runs`` table, exactly like OMPL's properties.
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import sqlite3
from collections.abc import Sequence
from pathlib import Path

__all__ = ["LogFormatError", "add_run_properties", "build_database", "format_value"]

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


def add_run_properties(log: str, planner_runs: dict[str, Sequence[dict[str, tuple[str, object]]]]
                       ) -> str:
    """Return ``log`` with extra run properties spliced into planner blocks.

    ``planner_runs`` maps a planner's name as the log writes it (``geometric_<name>``) to one
    dict per run, in run order, of ``{property name: (TYPE, value)}`` with TYPE one of REAL,
    INTEGER, BOOLEAN. Every run of a planner must have the same property names. Names become
    database columns with spaces turned into ``_`` (OMPL's rule), so use letters, digits,
    spaces and ``_`` only. Planners not named are left untouched.
    """
    lines = log.split("\n")
    # the planner section starts after the last multi-line block (setup and CPU info)
    try:
        i = max(n for n, ln in enumerate(lines) if ln.startswith("|>>>")) + 1
    except ValueError:
        raise LogFormatError("no '|>>>' block end: not an OMPL benchmark log") from None
    while i < len(lines) and not lines[i].strip().endswith(" planners"):
        i += 1
    if i == len(lines):
        raise LogFormatError("no '<n> planners' line")
    n_planners = _count(lines[i], "planners")
    i += 1
    seen = set()
    for _ in range(n_planners):
        name = lines[i]
        i += 1
        i += _count(lines[i], "common properties") + 1
        n_props_at = i
        n_props = _count(lines[i], "properties for each run")
        i += 1 + n_props
        n_runs = _count(lines[i], "runs")
        runs_at = i + 1
        i = runs_at + n_runs
        extra = planner_runs.get(name)
        if extra is not None:
            seen.add(name)
            if len(extra) != n_runs:
                raise ValueError(f"{name}: {len(extra)} extra property rows for {n_runs} runs")
            names = list(extra[0]) if extra else []
            for prop in names:
                if not re.fullmatch(r"[A-Za-z0-9_ ]+", prop):
                    raise ValueError(f"property name {prop!r}: use letters, digits, spaces, _")
                if extra[0][prop][0] not in _TYPES:
                    raise ValueError(f"property {prop!r}: type must be one of {_TYPES}")
            new_decl = [f"{prop} {extra[0][prop][0]}" for prop in names]
            for r, run in enumerate(extra):
                if list(run) != names:
                    raise ValueError(f"{name}: run {r} has different property names")
                vals = "".join(f"{format_value(v, t)}; " for t, v in run.values())
                lines[runs_at + r] = lines[runs_at + r] + vals
            lines[n_props_at] = f"{n_props + len(names)} properties for each run"
            decl_at = n_props_at + 1 + n_props
            lines[decl_at:decl_at] = new_decl
            i += len(new_decl)
            runs_at += len(new_decl)
        # the block ends with '.' or with a progress section and then '.'
        if lines[i].strip() != ".":
            i += _count(lines[i], "progress properties for each run") + 1
            i += _count(lines[i], "runs") + 1
        if lines[i].strip() != ".":
            raise LogFormatError(f"{name}: expected '.' at the end of the planner block")
        i += 1
    missing = set(planner_runs) - seen
    if missing:
        raise ValueError(f"planners not in the log: {sorted(missing)}")
    return "\n".join(lines)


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
