"""Run one :class:`~improved_astar.bench.jobs.Job`: an ``ompl.tools.Benchmark`` of one planner
(ours through a planner allocator) on one problem, its pipelines applied to the solution path
in the post-run event, our metrics spliced into OMPL's log (see :mod:`.ompl_log` for why).

:func:`run_job` never raises: a failure anywhere becomes a record with ``status = "error"``
and the message, so a sweep goes on. A planner exception inside the run is the run's CRASH
status in the log (OMPL's own way of recording it), with the message in ``error``.

The result record is plain JSON data::

    {"job_id", "problem", "family", "planner", "planner_type", "seed", "status", "error",
     "wall_time", "ompl": {OMPL run property: value string},
     "pipelines": {name: {"time", "cpu_time", "valid", "exact_free", <metric>...,
                          "optimality_gap",
                          "path": [[x, y], ...]}},
     "reference_length", "warm_up_time", "planner_stats" (ImprovedAStar's ``stats``),
     "pid" (the process that ran it), "log": OMPL log text with our properties}

with one entry per metric of :data:`improved_astar.metrics.METRICS` (database column
``<pipeline key>_<metric name>``). ``time`` is the pipeline's wall time (the database's
``<pipeline>_time``), ``cpu_time`` this thread's CPU time over the same stages, which other
load on a shared machine barely changes. ``optimality_gap`` is the path's length over the
problem's published optimum minus 1 (MovingAI scenarios; negative when an any-angle or
smoothed path beats the 8-connected optimum), None without one.

Paths are in map coordinates (cells) when the problem has a grid, metrics in cells too
(multiply by the map resolution for metres); a user problem without a grid keeps its own
world coordinates and units, and a value that needs a world it did not give is None (NULL).

Fair timings: every run gets its own planner, problem objects (a fresh :class:`GridMap`, so
no per-map cache survives a run) and OMPL seed, and :func:`warm_up` runs each new
combination of planner configuration and pipelines once, untimed, before the first timed run
of it in a process: numba's compilation or cache loading, first-call imports and lazily built
tables never land in a measured time.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
import time
import traceback
from contextlib import contextmanager
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..metrics import METRICS, path_metrics
from .configs import PipelineConfig, PlannerConfig, ompl_setter
from .jobs import Job
from .ompl_log import add_progress, add_run_properties
from .problems import (
    CLEARANCE_SPACING,
    Problem,
    clearance_repulsion,
    is_user_spec,
    load_problem,
    path_clearance,
)

__all__ = ["run_job", "run_properties", "make_planner"]

MEMORY_LIMIT_MB = 4096.0


@contextmanager
def _ompl_log_level(level):
    import ompl.util as ou

    old = ou.getLogLevel()
    ou.setLogLevel(level)
    try:
        yield
    finally:
        ou.setLogLevel(old)


#: ImprovedAStar's progress properties in the log, named as OMPL's anytime planners name them
PROGRESS_PROPERTIES = {"best cost": "REAL", "time": "REAL"}


def make_planner(cfg: PlannerConfig, si, grid, robot: str = "point"):
    """The planner object a configuration names, on space information ``si``."""
    if cfg.type == "grid":
        from ..ompl.grid_planner import GridSearchPlanner

        if grid is None:
            raise ParameterError(f"grid planner {cfg.name!r} searches the cells of a GridMap; "
                                 "this problem gives none (return one with it, see "
                                 "improved_astar.bench.problems)")
        if robot != "point":
            raise ParameterError(f"grid planner {cfg.name!r} plans for a point robot on the cells; "
                             f"robot {robot!r} needs a lattice or OMPL planner")

        return GridSearchPlanner(si, grid, cfg.name, **cfg.params)
    if cfg.type == "lattice":
        from ..ompl.planner import ImprovedAStar

        planner = ImprovedAStar(si, **cfg.params)
        planner.setName(cfg.name)
        return planner
    if cfg.type == "ompl":
        import ompl.geometric as og

        planner = getattr(og, cfg.planner)(si)
        planner.setName(cfg.name)
        for key, value in cfg.params.items():
            getattr(planner, ompl_setter(key))(value)
        return planner
    raise ParameterError(f"unknown planner type {cfg.type!r}")


def run_properties(pipelines: list[PipelineConfig]) -> list[tuple[str, str]]:
    """``(property name, TYPE)`` of the extra run properties, in log order."""
    out: list[tuple[str, str]] = [("reference length", "REAL")]
    for p in pipelines:
        out += [(f"{p.key} time", "REAL"), (f"{p.key} valid", "BOOLEAN"),
                (f"{p.key} exact free", "BOOLEAN")]
        out += [(f"{p.key} {m.name}", m.sql_type) for m in METRICS]
        out.append((f"{p.key} optimality gap", "REAL"))
    return out


def optimality_gap(length: float | None, reference: float | None) -> float | None:
    """``length / reference - 1``, None when either is missing or the reference is 0."""
    if length is None or reference is None or not reference > 0:
        return None
    return float(length) / float(reference) - 1.0


def _empty_result(error: str | None) -> dict[str, Any]:
    out: dict[str, Any] = {"time": None, "cpu_time": None, "valid": False,
                           "exact_free": False, "error": error}
    out.update(dict.fromkeys(m.name for m in METRICS))
    out["optimality_gap"] = None
    return out


def _clearance_smoother(si, clearance):
    """An :class:`RK4Smoother` repelled by a user's clearance function (world units)."""
    from ..ompl.rk4_stage import RK4Smoother, SpaceInformationChecker

    step = 1e-6 * si.getStateSpace().getMaximumExtent()

    class ClearanceChecker(SpaceInformationChecker):
        def repulsion(self, points, radius):
            return clearance_repulsion(clearance, points, radius, step)

    smoother = RK4Smoother(si)
    smoother.checker = ClearanceChecker(si)
    return smoother


def _apply_pipeline(pipe: PipelineConfig, path, si, problem: Problem, world=None
                    ) -> dict[str, Any]:
    """Run one pipeline on a copy of ``path``; metrics of the result (None on failure)."""
    import ompl.geometric as og

    from ..ompl.spaces import path_to_array
    from ..smoothing.distance import path_is_free

    grid = problem.grid
    out = _empty_result(None)
    work = og.PathGeometric(path)
    t0, cpu0 = time.perf_counter(), time.thread_time()
    try:
        if pipe.stages:
            from ..ompl.pipelines import simplify_path

            # in place; the RK4 stage repels from the FCL world when there is one, else
            # from the grid's exact distance field, else from the user's clearance function
            if world is not None:
                kwargs = {"world": world}
            elif grid is not None:
                kwargs = {"grid": grid}
            elif problem.clearance is not None and "rk4" in pipe.stages:
                kwargs = {"rk4": _clearance_smoother(si, problem.clearance)}
            else:
                kwargs = {}
            simplify_path(work, si, stages=list(pipe.stages), **kwargs)
    except Exception as exc:  # a smoother failing is this pipeline's result, not the job's
        out["time"] = time.perf_counter() - t0
        out["cpu_time"] = time.thread_time() - cpu0
        out["error"] = f"{type(exc).__name__}: {exc}"
        return out
    out["time"] = time.perf_counter() - t0
    out["cpu_time"] = time.thread_time() - cpu0
    xy = path_to_array(work)[:, :2]
    points = grid.to_map(xy) if grid is not None else xy
    out["valid"] = bool(work.check())
    try:
        out.update(path_metrics(points, grid))
        if grid is not None:
            out["exact_free"] = bool(path_is_free(points, grid))
        elif problem.clearance is not None:
            spacing = CLEARANCE_SPACING * si.getStateSpace().getMaximumExtent()
            out["min_clearance"], out["exact_free"] = path_clearance(problem.clearance, points,
                                                                     spacing)
        else:
            out["exact_free"] = None  # nothing to measure against: NULL
    except Exception as exc:
        out["error"] = f"metrics: {type(exc).__name__}: {exc}"
    out["optimality_gap"] = optimality_gap(out["length"], problem.reference_length)
    out["path"] = np.round(points, 6).tolist()
    return out


#: The ``robot`` experiment parameter of a user problem (its checker is the user's).
USER_ROBOT = "own checker"

ROBOTS = "point | fcl-point | circle:<r> | rectangle:<length>:<width> (metres)"


def parse_robot(robot: str):
    """Robot spec -> ``(footprint or None, space kind)``; ``"point"`` (None) is the fast
    cell-lookup checker on R2, every other spec an FCL footprint (``rectangle`` on SE2)."""
    from ..ompl.collision import Footprint

    kind, _, rest = robot.partition(":")
    try:
        nums = [float(v) for v in rest.split(":")] if rest else []
    except ValueError:
        raise ParameterError(f"robot {robot!r}: sizes must be numbers ({ROBOTS})") from None
    if kind == "point" and not nums:
        return None, "r2"
    if kind == "fcl-point" and not nums:
        return Footprint.point(), "r2"
    if kind == "circle" and len(nums) == 1:
        return Footprint.circle(nums[0]), "r2"
    if kind == "rectangle" and len(nums) == 2:
        return Footprint.rectangle(nums[0], nums[1]), "se2"
    raise ParameterError(f"unknown robot {robot!r} (expected {ROBOTS})")


def _space_information(problem: Problem, robot: str):
    """``(si, FCL world or None)`` for the problem and robot."""
    from ..ompl.collision import CollisionWorld
    from ..ompl.space_information import make_space_information
    from ..ompl.validity import FCLValidityChecker

    footprint, kind = parse_robot(robot)
    if footprint is None:
        return make_space_information(problem.grid, kind=kind), None

    world = CollisionWorld.from_grid(problem.grid)
    return make_space_information(
        problem.grid, lambda si: FCLValidityChecker(si, world, footprint), kind=kind), world


def _benchmark(job: Job, problem: Problem, record: dict[str, Any]) -> None:
    import ompl.geometric as og
    import ompl.tools as ot
    import ompl.util as ou

    from ..ompl.spaces import make_state

    cfg = PlannerConfig.from_dict(job.planner)
    pipes = [PipelineConfig.from_dict(p) for p in job.pipelines]
    grid = problem.grid
    if problem.is_user:
        if job.robot != "point":
            raise ParameterError(f"robot {job.robot!r}: a user problem brings its own validity "
                                 "checker; --robot applies to the map problems only")
        if cfg.type == "grid" and grid is None:
            make_planner(cfg, None, grid)  # raises the grid planner's own clear error
        setup, world = problem.setup, None
        si = setup.getSpaceInformation()
        robot = USER_ROBOT
    else:
        si, world = _space_information(problem, job.robot)
        setup = og.SimpleSetup(si)
        start_xy, goal_xy = grid.to_world(grid.cell_centers(np.array([problem.start,
                                                                      problem.goal])))
        setup.setStartAndGoalStates(make_state(si, *start_xy), make_state(si, *goal_xy))
        robot = job.robot

    bench = ot.Benchmark(setup, problem.spec)
    for name, type_, value in (("job_id", "VARCHAR(16)", job.job_id),
                               ("problem", "VARCHAR(256)", problem.spec),
                               ("family", "VARCHAR(256)", problem.family),
                               ("planner_config", "VARCHAR(128)", cfg.name),
                               ("planner_type", "VARCHAR(16)", cfg.type),
                               ("run_seed", "INTEGER", str(job.seed)),
                               ("robot", "VARCHAR(64)", robot)):
        bench.addExperimentParameter(name, type_, value)
    made = []  # keeps our Python planners alive and reachable from the post-run event

    def allocate(si_):
        planner = make_planner(cfg, si_, grid, job.robot)
        made.append(planner)
        return planner

    bench.addPlannerAllocator(allocate)
    captured: dict[str, Any] = {}

    def post_run(planner, run) -> None:
        try:
            captured["ompl"] = run.to_dict()
            stats = getattr(made[-1], "stats", None) if made else None  # ImprovedAStar's,
            if dataclasses.is_dataclass(stats):  # read before OMPL clears the planner
                captured["stats"] = dataclasses.asdict(stats)
            pdef = planner.getProblemDefinition()
            exact = pdef.hasExactSolution()
            out = {}
            for pipe in pipes:
                if exact:
                    out[pipe.name] = _apply_pipeline(pipe, pdef.getSolutionPath(), si, problem,
                                                     world)
                else:
                    out[pipe.name] = _empty_result("no exact solution")
            captured["pipelines"] = out
        except Exception:  # an exception must not escape into OMPL's benchmark loop
            captured["post_run_error"] = traceback.format_exc(limit=4)

    bench.setPostRunEvent(post_run)
    request = ot.Request(job.time_limit, MEMORY_LIMIT_MB, 1, 0.05, False, False, False)
    with _ompl_log_level(ou.LogLevel.LOG_NONE):
        # Reseeding after the first RNG exists makes OMPL log an error, yet every RNG made
        # afterwards (all of this job's) draws from the reseeded generator: runs repeat.
        ou.RNG.setSeed(job.seed)
    with _ompl_log_level(ou.LogLevel.LOG_ERROR):
        bench.benchmark(request)
    if "post_run_error" in captured:
        raise RuntimeError(f"post-run event failed:\n{captured['post_run_error']}")
    if "ompl" not in captured:
        raise RuntimeError("the benchmark recorded no run")
    errors = [getattr(p, "last_error", None) for p in made]
    record["error"] = next((e for e in errors if e), None)
    record["planner_stats"] = captured.get("stats")
    record["ompl"] = captured["ompl"]
    record["pipelines"] = captured["pipelines"]
    record["reference_length"] = problem.reference_length

    fd, tmp = tempfile.mkstemp(suffix=".log", prefix="bench-")
    os.close(fd)
    try:
        with _ompl_log_level(ou.LogLevel.LOG_ERROR):
            bench.saveResultsToFile(tmp)
        with open(tmp, encoding="utf-8") as fh:
            log = fh.read()
    finally:
        os.unlink(tmp)
    values = [problem.reference_length]
    for pipe in pipes:
        res = captured["pipelines"][pipe.name]
        values += [res["time"], res["valid"], res["exact_free"]]
        values += [res[m.name] for m in METRICS]
        values.append(res["optimality_gap"])
    props = {name: (type_, v) for (name, type_), v in zip(run_properties(pipes), values,
                                                           strict=True)}
    log = add_run_properties(log, {f"geometric_{cfg.name}": [props]})
    progress = (record["planner_stats"] or {}).get("progress")
    if progress is not None:  # ImprovedAStar: its best cost at each solution it found
        samples = [{"time": t, "best cost": c} for t, c in progress]
        log = add_progress(log, PROGRESS_PROPERTIES, {f"geometric_{cfg.name}": [samples]})
    record["log"] = log


_kernels_warmed = False
_warmed: set[str] = set()


def _warm_kernels() -> None:
    """Compile (or load from numba's cache) every search kernel once per process."""
    global _kernels_warmed
    if _kernels_warmed:
        return
    from ..maps import GridMap
    from ..search.plan import plan

    tiny = GridMap(np.zeros((4, 4), bool))
    for kw in ({"method": "astar"}, {"method": "textbook"}, {"method": "theta*"},
               {"method": "improved", "mode": "paper"}, {"method": "improved", "mode": "exact"}):
        for heuristic in ("octile", "euclidean"):
            plan(tiny, (0, 0), (3, 2), heuristic=heuristic, **kw)
    _kernels_warmed = True


def warm_up_key(job: Job) -> str:
    """What a warm-up covers: the planner configuration, the pipelines, the robot and the
    kind of problem (each user problem is a kind of its own: its checker is its code)."""
    kind = job.problem if is_user_spec(job.problem) else job.problem.partition(":")[0]
    planner = {k: v for k, v in job.planner.items() if k != "description"}
    stages = [list(p.get("stages", ())) for p in job.pipelines]
    return json.dumps([planner, stages, job.robot, kind], sort_keys=True)


def warm_up(job: Job | None = None) -> float:
    """Pay the one-time costs before anything is timed; returns the seconds it took (0 when
    there was nothing left to warm).

    Always: every search kernel, once per process. With ``job``: the first time this process
    sees the job's :func:`warm_up_key`, the job itself runs once, untimed and discarded, on a
    problem of its own (so nothing it caches reaches the timed run): every kernel the planner
    and the pipelines call is compiled or loaded, every module imported, every lazily built
    table built. Its failures are ignored (the timed run reports them).
    """
    t0 = time.perf_counter()
    _warm_kernels()
    if job is not None and warm_up_key(job) not in _warmed:
        _warmed.add(warm_up_key(job))  # first, so a failing warm-up is not retried
        try:
            problem = load_problem(job.problem, data_dir=job.data_dir, paper_dir=job.paper_dir)
            _benchmark(job, problem, {})
        except Exception:  # noqa: S110 - the timed run of the same job reports it
            pass
    return time.perf_counter() - t0


def base_record(job: Job, error: str | None = None) -> dict[str, Any]:
    """The record of a job that has not (successfully) run: ``status = "error"``."""
    return {"job_id": job.job_id, "problem": job.problem, "family": job.problem,
            "planner": job.planner_name, "planner_type": job.planner.get("type"),
            "planner_params": dict(job.planner.get("params", {})), "seed": job.seed,
            "time_limit": job.time_limit, "robot": job.robot,
            "pipeline_names": list(job.pipeline_names), "status": "error", "error": error,
            "ompl": {}, "pipelines": {}, "log": None, "wall_time": None,
            "reference_length": None, "warm_up_time": None, "planner_stats": None,
            "pid": os.getpid()}


def run_job(job: Job | dict[str, Any]) -> dict[str, Any]:
    """Run one job; returns its result record (never raises, see the module docstring)."""
    if isinstance(job, dict):
        job = Job.from_dict(job)
    record = base_record(job)
    try:
        record["warm_up_time"] = warm_up(job)
    except Exception:  # noqa: S110 - warm_up ignores the job's failures; this is belt and braces
        pass
    t0 = time.perf_counter()
    try:
        problem = load_problem(job.problem, data_dir=job.data_dir, paper_dir=job.paper_dir)
        record["family"] = problem.family
        _benchmark(job, problem, record)
        record["status"] = "ok"
    except Exception as exc:
        record["error"] = f"{type(exc).__name__}: {exc}"
        record["traceback"] = traceback.format_exc(limit=6)
    record["wall_time"] = time.perf_counter() - t0
    return record
