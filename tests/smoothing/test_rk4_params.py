"""The RK4 smoother's parameters: every range and option checked, through
:func:`smooth_rk4` as a caller meets them, with one clear error naming the parameter."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from improved_astar.errors import ParameterError
from improved_astar.smoothing.rk4 import smooth_rk4
from tests.worlds import empty_grid


@pytest.mark.parametrize("overrides, words", [
    ({"spacing": 1e-9}, "spacing 1e-09 would resample the path (3.41421 long, 3 points) into "
                        "3.41e+09 points, more than the limit of 1,000,000; use spacing >= "
                        "3.41e-06"),
    ({"max_iterations": 10**9}, "max_iterations must be an integer in [0, 100000], got "
                                "1000000000"),
    ({"alpha": 1e300}, "alpha must be a number in [0, 1000], got 1e+300"),
    ({"gamma": 1e4}, "gamma must be a number in [0, 1000]"),
    ({"step": 1e308}, "step must be a number in (0, 1000]"),
    ({"min_distance": 1e-300}, "min_distance must be a number in [1e-06, 1000)"),
    ({"beta": 1000.0}, "step * (alpha + 4 beta) = 4000.1 must be <= 2500"),
    ({"fix_endpoints": "no"}, "fix_endpoints must be True or False"),
])
def test_ranges_that_would_exhaust_memory_time_or_floats(overrides, words):
    path = np.array([[1.5, 1.5], [2.5, 2.5], [4.5, 2.5]])
    with pytest.raises(ParameterError, match=re.escape(words)):
        smooth_rk4(path, empty_grid(10), **overrides)


@pytest.mark.parametrize("name, value", [
    ("alpha", -0.1), ("beta", math.nan), ("gamma", -1.0), ("radius", 0.0), ("step", -1.0),
    ("spacing", 0.0), ("threshold", -0.01), ("max_iterations", -1), ("max_iterations", 2.5),
    ("min_distance", 0.6), ("margin", -0.2), ("invalid_input", "ignore"),
])
def test_parameters_out_of_range(name, value):
    with pytest.raises(ValueError, match=name):
        smooth_rk4(np.array([[1.5, 1.5], [2.5, 2.5], [3.5, 2.5]]), empty_grid(10), **{name: value})


@pytest.mark.parametrize("overrides, words", [
    ({"min_clearance": -0.5}, "min_clearance must be a number in [0, 1000]"),
    ({"min_clearance": math.nan}, "min_clearance must be a number in [0, 1000]"),
    ({"min_clearance": "wide"}, "min_clearance must be a number in [0, 1000]"),
    ({"repulsion": "all"}, "repulsion"),
])
def test_bad_clearance_options(overrides, words):
    with pytest.raises(ParameterError, match=re.escape(words)):
        smooth_rk4(np.array([[1.5, 1.5], [2.5, 2.5], [4.5, 2.5]]), empty_grid(10), **overrides)
    with pytest.raises(ParameterError, match="unknown RK4 preset 'fast'; presets: default, "
                                             "paper"):
        smooth_rk4(np.array([[1.5, 1.5], [2.5, 2.5], [4.5, 2.5]]), empty_grid(10), "fast")


def test_as_params_takes_params_a_preset_name_or_none():
    from improved_astar.smoothing.rk4_params import PRESETS, RK4Params, as_params

    own = RK4Params(gamma=0.0)
    assert as_params(own) is own
    assert as_params(None) == RK4Params() == PRESETS["default"]
    assert as_params("paper") is PRESETS["paper"] and as_params("paper").min_clearance == 0.0
    with pytest.raises(ParameterError, match=re.escape(
            "params must be RK4Params or a preset name (default, paper), got int")):
        as_params(3)
