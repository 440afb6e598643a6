"""``improved-astar bench``: argument definitions and the command (the main CLI registers
:func:`add_bench_arguments` / :func:`run_bench` as its ``bench`` subcommand; ``python -m
improved_astar.bench`` runs it alone)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["add_bench_arguments", "add_pareto_arguments", "add_reproduce_arguments", "main",
           "run_bench", "run_pareto", "run_reproduce"]

EXAMPLES = """examples:
  improved-astar bench --problems random:20x20:0.3:1-20 --planners astar improved_k2_exact \\
      rrtstar --pipelines none rk4 --runs 3 --time-limit 0.5 --out results/
  improved-astar bench --problems movingai:arena:0-9 paper --workers 2
  improved-astar bench --problems 'movingai:*:b0-9' --data-dir ../shared/data/movingai \\
      --planners astar thetastar improved_k2_exact --workers 2
  improved-astar bench --problems examples/own_problem.py:problem --planners \\
      improved_lattice_k2 rrtconnect rrtstar prm --pipelines none reduceVertices rk4 --runs 5
  improved-astar bench --problems random:20x20:0.2:1-500 --dask tcp://scheduler:8786
  improved-astar bench --list
"""


def add_bench_arguments(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.epilog = EXAMPLES
    p.add_argument("--problems", nargs="+", metavar="SPEC",
                   help="problem specs: paper[:NAME], movingai:MAP:I[-J] (MAP may be a glob; "
                        "or :bK[-L] buckets, :all), random:WxH:DENSITY:SEED[-SEED], "
                        "map:PATH:SX,SY:GX,GY, or your own MODULE:FUNCTION / FILE.py:FUNCTION "
                        "returning an OMPL SimpleSetup")
    p.add_argument("--planners", nargs="+", metavar="NAME",
                   help="planner configurations (files in planners/; default: all)")
    p.add_argument("--pipelines", nargs="+", metavar="NAME", default=["none"],
                   help="smoothing pipelines (files in planners/pipelines/; default: none)")
    p.add_argument("--config-dir", type=Path, default=None,
                   help="directory of planner files (default: ./planners if it exists, else "
                        "the packaged ones)")
    p.add_argument("--runs", type=int, default=1, help="runs per planner and problem")
    p.add_argument("--time-limit", type=float, default=1.0, help="seconds per run")
    p.add_argument("--seed", type=int, default=1, help="OMPL seed of the first run (>= 1)")
    p.add_argument("--robot", default="point",
                   help="point | fcl-point | circle:R | rectangle:L:W (metres); map problems "
                        "only (a user problem has its own checker)")
    p.add_argument("--out", type=Path, default=Path("bench-results"),
                   help="output directory; rerunning into it resumes the sweep")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: one per CPU; 0 = in this process)")
    p.add_argument("--dask", metavar="ADDRESS", default=None,
                   help="run on a Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--data-dir", type=Path, default=None,
                   help="MovingAI maps and scenarios (default: $IMPROVED_ASTAR_MOVINGAI)")
    p.add_argument("--paper-dir", type=Path, default=None,
                   help="paper maps (default: the packaged ones, as examples/maps)")
    p.add_argument("--retry-failed", action="store_true", help="run failed jobs again")
    p.add_argument("--no-figures", action="store_true", help="skip the matplotlib figures")
    p.add_argument("--max-path-figures", type=int, default=12,
                   help="path figures for at most this many problems")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--list", action="store_true",
                   help="list planner configurations and pipelines, then exit")
    return p


def _list(config_dir) -> int:
    from .configs import load_pipelines, load_planners

    print("planners:")
    for c in load_planners(config_dir):
        print(f"  {c.name:24s} {c.type:8s} {c.description}")
    print("pipelines:")
    for p in load_pipelines(config_dir):
        print(f"  {p.name:24s} {' -> '.join(p.stages) or '(raw path)'}")
    return 0


def _jobs(args, problems, planners, pipelines) -> list:
    """Problems x planners x runs; a user problem without a grid leaves the grid planners out
    (they search a GridMap's cells), saying so on stderr."""
    from ..errors import ParameterError
    from .jobs import make_jobs
    from .problems import is_user_spec, load_problem

    options = {"runs": args.runs, "time_limit": args.time_limit, "seed": args.seed,
               "robot": args.robot,
               "data_dir": None if args.data_dir is None else str(args.data_dir),
               "paper_dir": None if args.paper_dir is None else str(args.paper_dir)}
    user = [s for s in problems if is_user_spec(s)]
    if user and args.robot != "point":
        raise ParameterError(f"--robot {args.robot}: {user[0]} is a user problem, which "
                             "brings its own validity checker; --robot applies to the map "
                             "problems only")
    gridless = {s for s in user if load_problem(s).grid is None}  # also checks each loads
    grid_planners = [p for p in planners if p.type == "grid"]
    others = [p for p in planners if p.type != "grid"]
    jobs = []
    for spec in problems:
        if spec in gridless and grid_planners:
            names = [p.name for p in grid_planners]
            shown = ", ".join(names[:4]) + (f" and {len(names) - 4} more" if len(names) > 4
                                            else "")
            print(f"bench: {spec} gives no GridMap, so the grid planners ({shown}) have no "
                  "cells to search: left out for it", file=sys.stderr)
        chosen = others if spec in gridless else planners
        if chosen:
            jobs += make_jobs([spec], chosen, pipelines, **options)
    if not jobs:
        raise ParameterError("no planner configuration applies to these problems")
    return jobs


def run_bench(args: argparse.Namespace) -> int:
    """Run the sweep the arguments describe; returns the process exit code."""
    from ..errors import ImprovedAStarError
    from .configs import load_pipelines, load_planners
    from .engines import make_engine
    from .problems import expand_specs
    from .runner import parse_robot
    from .sweep import run_sweep

    if args.list:
        return _list(args.config_dir)
    if not args.problems:
        print("bench: give --problems (see --help)", file=sys.stderr)
        return 2
    try:
        parse_robot(args.robot)
        planners = load_planners(args.config_dir, args.planners)
        pipelines = load_pipelines(args.config_dir, args.pipelines)
        problems = expand_specs(args.problems, paper_dir=args.paper_dir,
                                data_dir=args.data_dir)
        jobs = _jobs(args, problems, planners, pipelines)
    except ImprovedAStarError as exc:
        print(f"bench: {exc}", file=sys.stderr)
        return 2
    engine = make_engine(args.workers, args.dask)
    try:
        result = run_sweep(jobs, args.out, engine, progress=not args.no_progress,
                           retry_failed=args.retry_failed,
                           report_options={"figures": not args.no_figures,
                                           "max_path_figures": args.max_path_figures})
    except KeyboardInterrupt:
        print(f"\nbench: interrupted; finished runs are in {args.out}. Run the same command "
              "again to resume.", file=sys.stderr)
        return 130
    finally:
        engine.close()
    out = result.out_dir
    print(f"{result.total} runs: {result.ran} ran, {result.skipped} already done, "
          f"{result.failed} failed")
    print(f"database: {result.database}  (Planner Arena / ompl_benchmark_statistics format)")
    print(f"csv:      {out / 'runs.csv'}")
    print(f"summary:  {out / 'summary.md'}")
    if not args.no_figures:
        print(f"figures:  {out / 'figures'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = add_bench_arguments(argparse.ArgumentParser(
        prog="improved-astar bench",
        description="Comparative benchmark: problems x planner configurations x pipelines "
                    "x runs, through ompl.tools.Benchmark."))
    return run_bench(parser.parse_args(argv))


# -- reproduce ------------------------------------------------------------------------------
def add_reproduce_arguments(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    p.add_argument("--out", type=Path, default=Path("reproduce-results"),
                   help="output directory; rerunning into it resumes")
    p.add_argument("--maps", type=int, default=500,
                   help="random 20 x 20 maps per density for the basic/improved comparison")
    p.add_argument("--comparator-maps", type=int, default=100,
                   help="of those, maps for Theta*, RRT*, PRM with every smoother")
    p.add_argument("--runs", type=int, default=10, help="timed runs per paper-map planner")
    p.add_argument("--time-limit", type=float, default=0.2,
                   help="seconds per RRT* / PRM run")
    p.add_argument("--quick", action="store_true",
                   help="a smoke-sized run: 20 maps, 5 comparator maps, 3 runs")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: one per CPU; 0 = in this process)")
    p.add_argument("--dask", metavar="ADDRESS", default=None, help="Dask scheduler address")
    p.add_argument("--config-dir", type=Path, default=None, help="planner files directory")
    p.add_argument("--paper-dir", type=Path, default=None, help="paper maps directory")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument("--update-readme", type=Path, nargs="?", const=Path("README.md"),
                   default=None, metavar="README",
                   help="also write this run's section into README (default README.md, "
                        "between its reproduce markers) and its numbers into "
                        "docs/reproduction.json beside it")
    return p


def _resumable(name: str, out: Path, engine, run):
    """``run()``'s result, or None after Ctrl-C (said on stderr: the same command resumes);
    the engine is closed either way."""
    try:
        return run()
    except KeyboardInterrupt:
        print(f"\n{name}: interrupted; run the same command again to resume ({out}).",
              file=sys.stderr)
        return None
    finally:
        engine.close()


def run_reproduce(args: argparse.Namespace) -> int:
    from .engines import make_engine
    from .reproduce import reproduce

    if args.quick:
        args.maps, args.comparator_maps, args.runs = 20, 5, 3
    if args.maps < 1 or not 0 <= args.comparator_maps <= args.maps or args.runs < 1:
        print("reproduce: need maps >= 1, 0 <= comparator-maps <= maps, runs >= 1",
              file=sys.stderr)
        return 2
    engine = make_engine(args.workers, args.dask)
    text = _resumable("reproduce", args.out, engine, lambda: reproduce(
        args.out, engine, maps=args.maps, comparator_maps=args.comparator_maps, runs=args.runs,
        time_limit=args.time_limit, progress=not args.no_progress, config_dir=args.config_dir,
        paper_dir=args.paper_dir))
    if text is None:
        return 130
    print(text)
    print(f"report: {args.out / 'report.md'}")
    if args.update_readme is not None:
        import json

        from .reproduce import update_readme

        numbers = json.loads((args.out / "numbers.json").read_text(encoding="utf-8"))
        target = args.update_readme.parent / "docs" / "reproduction.json"
        try:
            update_readme(args.update_readme, numbers, target)
        except (OSError, ValueError) as exc:
            print(f"reproduce: cannot update {args.update_readme}: {exc}", file=sys.stderr)
            return 2
        print(f"updated: {args.update_readme}, {target}")
    return 0


def add_pareto_arguments(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    p.add_argument("--out", type=Path, default=Path("pareto-results"),
                   help="output directory; rerunning into it resumes")
    p.add_argument("--maps", type=int, default=500,
                   help="random 20 x 20 maps per density for the grid searches")
    p.add_argument("--sampling-maps", type=int, default=50,
                   help="of those, maps for RRT* and PRM")
    p.add_argument("--time-limit", type=float, default=0.2, help="seconds per RRT* / PRM run")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: one per CPU; 0 = in this process)")
    p.add_argument("--config-dir", type=Path, default=None, help="planner files directory")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def run_pareto(args: argparse.Namespace) -> int:
    """The ``pareto`` subcommand; returns the exit code."""
    from .engines import make_engine
    from .pareto import pareto

    engine = make_engine(args.workers, None)
    text = _resumable("pareto", args.out, engine, lambda: pareto(
        args.out, engine, maps=args.maps, sampling_maps=args.sampling_maps,
        time_limit=args.time_limit, progress=not args.no_progress, config_dir=args.config_dir))
    if text is None:
        return 130
    print(text)
    print(f"figure: {args.out / 'pareto.png'}")
    return 0
