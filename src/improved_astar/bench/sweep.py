"""A sweep: run the jobs that are not done yet, write each result as it arrives, then build the
database, the CSV, the summary and the figures from everything done.

Output directory layout::

    results.jsonl     one JSON record per finished job, appended as runs finish
    logs/<id>.log     OMPL's benchmark log of that job, our properties included
    experiments/*.log one OMPL log per experiment (problem x robot x time limit): the job logs
                      merged, every planner's runs side by side, each run with its run_seed
    results.db        the Planner Arena database (rebuilt from experiments/, in job order)
    runs.csv          one row per run and pipeline
    summary.md        median and 95 % interval per family x planner x pipeline x metric, and
                      the optimality gap against published lengths (MovingAI) when there are any
    figures/          paths per map (per user world), box plots per metric, the k sweep

Resume: a job whose record and log exist is not run again (failed jobs neither, unless
``retry_failed``); the database is always rebuilt from the logs in job order, so an interrupted
and resumed sweep gives the same database as one that ran through.
"""

from __future__ import annotations

import json
import os
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .jobs import Job

__all__ = ["SweepResult", "finalize", "load_records", "run_sweep", "write_experiments"]

RESULTS = "results.jsonl"
LOGS = "logs"
EXPERIMENTS = "experiments"
DATABASE = "results.db"


@dataclass
class SweepResult:
    out_dir: Path
    total: int
    ran: int
    skipped: int
    failed: int
    database: Path | None = None


def load_records(out_dir: str | Path) -> dict[str, dict[str, Any]]:
    """Finished records by job id (the last record of a job wins). A truncated last line,
    left by a sweep killed mid-write, is ignored; so is a record whose log is missing."""
    out = Path(out_dir)
    path = out / RESULTS
    records: dict[str, dict[str, Any]] = {}
    if not path.is_file():
        return records
    with path.open(encoding="utf-8") as fh:
        for line in fh:
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue
            if rec.get("status") == "ok" and not (out / LOGS / f"{rec['job_id']}.log").is_file():
                continue
            records[rec["job_id"]] = rec
    return records


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def run_sweep(jobs: list[Job], out_dir: str | Path, engine, *, progress: bool = True,
              retry_failed: bool = False, on_result: Callable[[dict], None] | None = None,
              finish: bool = True, report_options: dict | None = None) -> SweepResult:
    """Run the jobs not yet done in ``out_dir`` on ``engine``; then (``finish``) build the
    outputs. ``KeyboardInterrupt`` stops the engine and propagates once every result that had
    arrived is on disk; running the same sweep again resumes it."""
    from tqdm import tqdm

    out = Path(out_dir)
    (out / LOGS).mkdir(parents=True, exist_ok=True)
    jobs = list({j.job_id: j for j in jobs}.values())  # drop duplicates, keep order
    done = load_records(out)
    todo = [j for j in jobs if j.job_id not in done
            or (retry_failed and done[j.job_id].get("status") != "ok")]
    result = SweepResult(out, len(jobs), 0, len(jobs) - len(todo), 0)
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), unit="run", file=sys.stderr,
               disable=not progress, dynamic_ncols=True, desc="bench")
    try:
        with (out / RESULTS).open("a", encoding="utf-8") as fh:
            for job, record in engine.run(todo):
                log = record.pop("log", None)
                if log is not None:
                    _write_atomic(out / LOGS / f"{job.job_id}.log", log)
                fh.write(json.dumps(record, separators=(",", ":")) + "\n")
                fh.flush()
                result.ran += 1
                result.failed += record.get("status") != "ok"
                bar.update(1)
                if on_result is not None:
                    on_result(record)
    except BaseException:
        engine.close()
        raise
    finally:
        bar.close()
    if finish:
        result.database = finalize(jobs, out, **(report_options or {}))
    return result


def write_experiments(records: list[dict[str, Any]], out_dir: str | Path) -> list[Path]:
    """One OMPL log per experiment - the jobs of one problem, robot and time limit, in job
    order - merged from the job logs (:func:`.ompl_log.merge_logs`), under ``experiments/``
    (rewritten every time). Returns their paths."""
    from .ompl_log import merge_logs

    out = Path(out_dir)
    folder = out / EXPERIMENTS
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*.log"):
        old.unlink()
    groups: dict[tuple, list[str]] = {}
    for r in records:
        if r.get("status") == "ok":
            key = (r["problem"], r["robot"], r["time_limit"])
            groups.setdefault(key, []).append(r["job_id"])
    paths = []
    for n, ((problem, robot, limit), ids) in enumerate(groups.items()):
        slug = re.sub(r"[^A-Za-z0-9.]+", "_", f"{problem}_{robot}_{limit:g}s").strip("_")
        path = folder / f"{n:03d}_{slug}.log"
        texts = [(out / LOGS / f"{i}.log").read_text() for i in ids]
        _write_atomic(path, merge_logs(texts))
        paths.append(path)
    return paths


def finalize(jobs: list[Job], out_dir: str | Path, *, figures: bool = True,
             max_path_figures: int = 12) -> Path:
    """Build ``results.db``, ``runs.csv``, ``summary.md`` and ``figures/`` from the records of
    ``jobs`` found in ``out_dir`` (jobs without a record are left out)."""
    from . import report
    from .gaps import gap_section
    from .ompl_log import build_database
    from .world_figures import write_world_figures

    out = Path(out_dir)
    records = load_records(out)
    ordered = [records[j.job_id] for j in jobs if j.job_id in records]
    db = build_database(out / DATABASE, write_experiments(ordered, out))
    report.add_error_table(db, [r for r in ordered if r.get("status") != "ok"])
    report.write_csv(ordered, out / "runs.csv")
    summary = report.write_summary(ordered, out / "summary.md")
    gaps = gap_section(ordered)
    if gaps:
        with summary.open("a", encoding="utf-8") as fh:
            fh.write("\n" + "\n".join(gaps))
    if figures:
        report.write_figures(ordered, out / "figures", jobs=jobs, max_path_figures=max_path_figures)
        write_world_figures(ordered, out / "figures", max_figures=max_path_figures)
    return db
