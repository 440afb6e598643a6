"""Throughput of the benchmark harness on a grid-only sweep: runs per second with 1 and 2
worker processes (baseline: 1 worker, measured in the same run). Target: 2 workers >= 1.7x.

    PYTHONPATH=src .venv/bin/python benchmarks/bench_harness.py [--maps 60] [--repeats 3]

Each run is a full job: problem generation, an ompl.tools.Benchmark of one grid planner,
the metrics, the log splice, and the result written by the coordinator. Two rates are
printed: "sweep" from submitting the first job to the last result (pool start-up included),
and "steady" from the first result to the last (start-up excluded, the rate a long sweep sees).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

from improved_astar.bench.configs import load_pipelines, load_planners  # noqa: E402
from improved_astar.bench.engines import ProcessEngine  # noqa: E402
from improved_astar.bench.jobs import make_jobs  # noqa: E402
from improved_astar.bench.sweep import run_sweep  # noqa: E402

GRID_PLANNERS = ["astar", "improved_k2_paper", "improved_k2_exact", "thetastar"]


def measure(jobs, workers: int) -> tuple[float, float]:
    """(sweep runs/s, steady runs/s) of one fresh sweep."""
    first: list[float] = []

    def on_result(_record) -> None:
        if not first:
            first.append(time.perf_counter())

    with tempfile.TemporaryDirectory() as out:
        engine = ProcessEngine(workers)
        t0 = time.perf_counter()
        run_sweep(jobs, out, engine, progress=False, finish=False, on_result=on_result)
        t1 = time.perf_counter()
        engine.close()
    n = len(jobs)
    return n / (t1 - t0), (n - 1) / (t1 - first[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", type=int, default=60, help="random 20x20 30 %% maps")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    planners = load_planners(REPO / "planners", GRID_PLANNERS)
    pipelines = load_pipelines(REPO / "planners", ["none"])
    jobs = make_jobs([f"random:20x20:0.3:{i}" for i in range(1, args.maps + 1)], planners,
                     pipelines, time_limit=1.0)
    print(f"grid-only sweep: {len(jobs)} runs ({args.maps} maps x {len(planners)} planners), "
          f"{args.repeats} repeats, median; {os.cpu_count()} CPUs, load average "
          f"{os.getloadavg()[0]:.2f} at start (other processes take cores from the workers)")
    results = {}
    for workers in (1, 2):
        rates = [measure(jobs, workers) for _ in range(args.repeats)]
        sweep = statistics.median(r[0] for r in rates)
        steady = statistics.median(r[1] for r in rates)
        results[workers] = (sweep, steady)
        print(f"  {workers} worker{'s' if workers > 1 else ' '}: sweep {sweep:7.1f} runs/s   "
              f"steady {steady:7.1f} runs/s")
    s1, t1 = results[1]
    s2, t2 = results[2]
    print(f"  ratio 2 workers / 1 worker (baseline): sweep {s2 / s1:.2f}x   steady "
          f"{t2 / t1:.2f}x   (target >= 1.7x)")


if __name__ == "__main__":
    main()
