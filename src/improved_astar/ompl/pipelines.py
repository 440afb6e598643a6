"""Smoothing pipelines: any sequence of OMPL's ``PathSimplifier`` stages and the RK4 stage on
an ``og.PathGeometric``, with the time and effect of each (:func:`simplify_path`)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from ompl import geometric as og

from .._enum import Option
from ..errors import ParameterError
from ..maps import GridMap
from ..smoothing.rk4 import RK4Params, RK4Report
from .rk4_stage import RK4Smoother
from .spaces import path_to_array

__all__ = ["STAGES", "SimplifyReport", "Stage", "StageResult", "simplify_path"]


class Stage(Option):
    """A simplifier stage: OMPL's ``PathSimplifier`` stages by their method names, ``rk4``
    (:class:`~improved_astar.ompl.rk4_stage.RK4Smoother`, default parameters: the clearance
    constraint keeps the input's clearance) and ``rk4_paper`` (the same with the ``paper``
    preset, eq. 6-9 literally, no clearance constraint)."""

    REDUCE_VERTICES = "reduceVertices"
    PARTIAL_SHORTCUT_PATH = "partialShortcutPath"
    SMOOTH_BSPLINE = "smoothBSpline"
    PERTURB_PATH = "perturbPath"
    COLLAPSE_CLOSE_VERTICES = "collapseCloseVertices"
    RK4 = "rk4"
    RK4_PAPER = "rk4_paper"


#: Stage names :func:`simplify_path` accepts, in :class:`Stage` order.
STAGES = Stage.values()


@dataclass
class StageResult:
    """One stage of :func:`simplify_path`: its name, wall time (s), whether it changed the
    path, the state count after it, and OMPL's ``path.check()`` after it."""

    name: str
    time_s: float
    changed: bool
    states: int
    valid: bool


@dataclass
class SimplifyReport:
    """Per-stage results of :func:`simplify_path`, in order, and the RK4 reports."""

    stages: list[StageResult] = field(default_factory=list)
    rk4: list[RK4Report] = field(default_factory=list)

    @property
    def time_s(self) -> float:
        return sum(s.time_s for s in self.stages)

    @property
    def changed(self) -> bool:
        return any(s.changed for s in self.stages)


def simplify_path(
    path,
    si,
    stages: Sequence[Stage | str] = (Stage.REDUCE_VERTICES, Stage.RK4),
    *,
    grid: GridMap | None = None,
    world=None,
    rk4: RK4Smoother | RK4Params | dict | None = None,
    stage_options: dict[str, dict] | None = None,
) -> SimplifyReport:
    """Run simplifier ``stages`` on an ``og.PathGeometric`` in place, in the given order.

    ``stages`` mixes OMPL's ``PathSimplifier`` stages (``reduceVertices``,
    ``partialShortcutPath``, ``smoothBSpline``, ``perturbPath``, ``collapseCloseVertices``)
    with ``"rk4"`` (an :class:`RK4Smoother`: pass one as ``rk4``, or its
    :class:`~improved_astar.smoothing.rk4.RK4Params` or a dict of overrides; ``grid``/``world``
    give it its repulsion) and ``"rk4_paper"`` (the ``paper`` preset, with a dict ``rk4``'s
    overrides). ``stage_options`` maps a stage name to keyword arguments for it
    (``perturbPath`` needs ``stepSize``; default: 4 motion-check steps). Unknown names raise
    :class:`~improved_astar.errors.ParameterError` listing the valid ones.
    Returns a :class:`SimplifyReport` with each stage's time and whether it changed the path.
    A path of fewer than 2 states passes through every stage unchanged.
    """
    names = [stages] if isinstance(stages, str) else [str(s) for s in stages]
    unknown = [n for n in names if n not in STAGES]
    if unknown:
        raise ParameterError(f"unknown simplifier stage(s) {unknown}; valid stages: "
                             f"{list(STAGES)}")
    options = dict(stage_options or {})
    bad = [n for n in options if n not in STAGES]
    if bad:
        raise ParameterError(f"stage_options for unknown stage(s) {bad}; valid: {list(STAGES)}")
    simplifier = og.PathSimplifier(si)
    smoother = None
    if "rk4" in names:
        if isinstance(rk4, RK4Smoother):
            smoother = rk4
        elif isinstance(rk4, RK4Params):
            smoother = RK4Smoother(si, rk4, grid=grid, world=world, **options.get("rk4", {}))
        else:
            smoother = RK4Smoother(si, grid=grid, world=world, **dict(rk4 or {}),
                                   **options.get("rk4", {}))
    paper = None
    if "rk4_paper" in names:  # the paper preset, with the same overrides
        overrides = dict(options.get("rk4_paper", {}))
        if isinstance(rk4, dict):
            overrides = {**rk4, **overrides}
        paper = RK4Smoother(si, "paper", grid=grid, world=world, **overrides)
    report = SimplifyReport()
    for name in names:
        if name not in ("rk4", "rk4_paper") and path.getStateCount() < 2:
            # a single state (plan() with start == goal) is as simple as it gets, and OMPL's
            # perturbPath crashes the interpreter on it (RK4Smoother passes it through)
            report.stages.append(StageResult(name, 0.0, False, path.getStateCount(),
                                             bool(path.check())))
            continue
        before = path_to_array(path)
        kwargs = dict(options.get(name, {}))
        t0 = time.perf_counter()
        if name in ("rk4", "rk4_paper"):
            stage = smoother if name == "rk4" else paper
            result = stage.smooth(path)
            report.rk4.append(stage.last_report)
        elif name == "perturbPath":
            step = kwargs.pop("stepSize", None)
            if step is None:
                space = si.getStateSpace()
                step = 4 * si.getStateValidityCheckingResolution() * space.getMaximumExtent()
            result = simplifier.perturbPath(path, step, **kwargs)
        else:
            result = getattr(simplifier, name)(path, **kwargs)
        elapsed = time.perf_counter() - t0
        after = path_to_array(path)
        changed = bool(result) if result is not None else not (
            before.shape == after.shape and np.array_equal(before, after))
        report.stages.append(StageResult(name, elapsed, changed, path.getStateCount(),
                                         bool(path.check())))
    return report
