"""One base for every error the package raises on purpose; the concrete ones stay ValueErrors."""

from __future__ import annotations

import numpy as np
import pytest

from improved_astar import errors, plan
from improved_astar.bench.configs import ConfigError
from improved_astar.bench.problems import ProblemError
from improved_astar.cli import CLIError
from improved_astar.maps import GridMap


def test_every_error_derives_from_the_one_base():
    for cls in (errors.MapFormatError, errors.PlanningError, errors.ParameterError,
                errors.InvalidStart, errors.InvalidGoal, ConfigError, ProblemError, CLIError):
        assert issubclass(cls, errors.ImprovedAStarError)
    for cls in (errors.MapFormatError, errors.PlanningError, ConfigError, ProblemError):
        assert issubclass(cls, ValueError)  # code that catches ValueError keeps working
    for cls in (errors.ParameterError, errors.InvalidStart, errors.InvalidGoal):
        assert issubclass(cls, errors.PlanningError)


@pytest.mark.parametrize("kwargs, kind, words", [
    (dict(start=(9, 9)), errors.InvalidStart, "start (9, 9) is outside"),
    (dict(goal=(1, 1)), errors.InvalidGoal, "goal (1, 1) is on an obstacle"),
    (dict(k=-1), errors.ParameterError, "k must be"),
    (dict(method="a*"), errors.ParameterError, "method must be one of"),
])
def test_plan_raises_the_error_that_names_the_problem(kwargs, kind, words):
    occ = np.zeros((4, 4), bool)
    occ[1, 1] = True
    args = dict(start=(0, 0), goal=(3, 3)) | kwargs
    with pytest.raises(kind, match=words.replace("(", r"\(").replace(")", r"\)")):
        plan(GridMap(occ), args.pop("start"), args.pop("goal"), **args)
