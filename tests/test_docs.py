"""The examples in the public docstrings run and print what they say."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = ["improved_astar.search.costs", "improved_astar.search.moves",
           "improved_astar.search.lattice", "improved_astar.search.plan",
           "improved_astar.smoothing.rk4", "improved_astar.smoothing.rk4_params",
           "improved_astar.smoothing.repair", "improved_astar.metrics"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    failed, attempted = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert attempted > 0 and failed == 0
