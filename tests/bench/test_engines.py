"""Engines: a worker process that dies does not stop the sweep, and names the culprit."""

import os

from improved_astar.bench.configs import PlannerConfig, load_pipelines
from improved_astar.bench.engines import ProcessEngine
from improved_astar.bench.jobs import Job, make_jobs
from tests.bench.conftest import PLANNERS

FATAL_SEED = 4


def fake_run(job_dict):
    """Stands in for run_job: kills its worker process on one seed."""
    job = Job.from_dict(job_dict)
    if job.seed == FATAL_SEED:
        os._exit(3)  # what a segfault in compiled code looks like from the pool
    return {"job_id": job.job_id, "status": "ok", "seed": job.seed, "pid": os.getpid()}


def test_a_dying_worker_fails_only_its_own_job():
    cfg = PlannerConfig("astar", "grid", {"method": "astar"})
    jobs = make_jobs(["random:8x8:0.1:1"], [cfg], load_pipelines(PLANNERS, ["none"]), runs=8)
    engine = ProcessEngine(2, fn=fake_run)
    results = {job.seed: rec for job, rec in engine.run(jobs)}
    engine.close()
    assert sorted(results) == list(range(1, 9))  # every job reported exactly once
    bad = results.pop(FATAL_SEED)
    assert bad["status"] == "error" and "worker process died" in bad["error"]
    assert all(r["status"] == "ok" for r in results.values())
