"""Jobs as plain data: one job = one planning run of one planner configuration on one problem
with one seed, followed by every requested smoothing pipeline on its solution path.

A :class:`Job` holds only strings, numbers and dicts (the configurations travel inside it), so
it pickles to any worker process or Dask worker, and its :attr:`Job.job_id` is a hash of
everything that determines its result: a finished job is recognised on resume, and a changed
configuration is a new job.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass, field
from typing import Any

from ..errors import ParameterError
from .configs import PipelineConfig, PlannerConfig

__all__ = ["Job", "make_jobs"]


@dataclass(frozen=True)
class Job:
    """One run. ``planner`` and ``pipelines`` are the configurations as dicts
    (:meth:`PlannerConfig.to_dict`, :meth:`PipelineConfig.to_dict`)."""

    problem: str
    planner: dict[str, Any]
    pipelines: tuple[dict[str, Any], ...]
    seed: int
    time_limit: float
    robot: str = "point"
    data_dir: str | None = field(default=None, compare=False)  # where files resolve (not hashed)
    paper_dir: str | None = field(default=None, compare=False)

    @property
    def planner_name(self) -> str:
        return self.planner["name"]

    @property
    def pipeline_names(self) -> tuple[str, ...]:
        return tuple(p["name"] for p in self.pipelines)

    @property
    def job_id(self) -> str:
        """16 hex digits of SHA-1 over the canonical JSON of what determines the result."""
        def content(cfg: dict[str, Any]) -> dict[str, Any]:  # a reworded description is
            return {k: v for k, v in cfg.items() if k != "description"}  # not a new job

        key = {"problem": self.problem, "planner": content(self.planner),
               "pipelines": [content(p) for p in self.pipelines], "seed": self.seed,
               "time_limit": self.time_limit, "robot": self.robot}
        text = json.dumps(key, sort_keys=True, separators=(",", ":"))
        return hashlib.sha1(text.encode()).hexdigest()[:16]

    def to_dict(self) -> dict[str, Any]:
        return {"problem": self.problem, "planner": self.planner,
                "pipelines": list(self.pipelines), "seed": self.seed,
                "time_limit": self.time_limit, "robot": self.robot,
                "data_dir": self.data_dir, "paper_dir": self.paper_dir}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Job:
        return cls(d["problem"], d["planner"], tuple(d["pipelines"]), int(d["seed"]),
                   float(d["time_limit"]), d.get("robot", "point"), d.get("data_dir"),
                   d.get("paper_dir"))


def make_jobs(problems: list[str], planners: list[PlannerConfig],
              pipelines: list[PipelineConfig], *, runs: int = 1, time_limit: float = 1.0,
              seed: int = 1, robot: str = "point", data_dir: str | None = None,
              paper_dir: str | None = None) -> list[Job]:
    """Problems x planners x runs, in that order (the order of the database). Run ``r`` uses
    OMPL seed ``seed + r`` (OMPL rejects 0). Every job applies all ``pipelines``."""
    if runs < 1:
        raise ParameterError(f"runs must be >= 1, got {runs}")
    if not time_limit > 0:
        raise ParameterError(f"time limit must be > 0 s, got {time_limit}")
    if seed < 1:
        raise ParameterError(f"seed must be >= 1 (OMPL rejects 0), got {seed}")
    if not planners:
        raise ParameterError("no planner configurations given")
    if not problems:
        raise ParameterError("no problems given")
    pipes = tuple(p.to_dict() for p in pipelines)
    return [Job(prob, pl.to_dict(), pipes, seed + r, float(time_limit), robot, data_dir,
                paper_dir)
            for prob, pl, r in itertools.product(problems, planners, range(runs))]
