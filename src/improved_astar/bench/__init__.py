"""The comparative benchmark harness behind ``improved-astar bench``.

Data flow: problem specs x planner configurations (``planners/*.toml``) x runs -> jobs (plain
data) -> an engine (worker processes or Dask) runs each job through ``ompl.tools.Benchmark``
-> OMPL logs with our metrics spliced in -> ``results.db`` (OMPL's own log-to-SQLite tool)
-> CSV, markdown summary, figures.

Modules: :mod:`.configs` (TOML files), :mod:`.problems` (maps and start/goal, MovingAI
selections, a user's own OMPL problem), :mod:`.jobs`, :mod:`.runner` (one job, its warm-up;
the grid searches run as :mod:`improved_astar.ompl.grid_planner`), :mod:`.ompl_log` (log
splicing and the database), :mod:`.engines`, :mod:`.sweep` (resume, progress, outputs),
:mod:`.report`, :mod:`.gaps` (the optimality gap against published lengths),
:mod:`.world_figures` (user worlds without a grid), :mod:`.cli`; the paper's reproduction
:mod:`.reproduce` (the experiments declared in :mod:`.paper_experiments`, compared in
:mod:`.paper_tables`, the k sweep over many maps :mod:`.ksweep`, the README's section
:mod:`.readme_section`).
"""

from .configs import ConfigError, PipelineConfig, PlannerConfig, load_pipelines, load_planners
from .jobs import Job, make_jobs
from .problems import Problem, ProblemError, expand_specs, load_problem
from .sweep import SweepResult, run_sweep

__all__ = [
    "ConfigError",
    "Job",
    "PipelineConfig",
    "PlannerConfig",
    "Problem",
    "ProblemError",
    "SweepResult",
    "expand_specs",
    "load_pipelines",
    "load_planners",
    "load_problem",
    "make_jobs",
    "run_sweep",
]
