"""The search options: one declaration, checked once, the same values everywhere."""

from __future__ import annotations

import inspect
import re

import pytest

from improved_astar.errors import ParameterError
from improved_astar.search.lattice import LatticeSearch
from improved_astar.search.options import (
    DEFAULT_EPSILON,
    DEFAULT_K,
    MAX_EPSILON,
    Diagonal,
    Heuristic,
    Method,
    Mode,
    SearchOptions,
    penalty_scale,
)
from improved_astar.search.plan import plan


def test_members_are_their_strings_and_strings_convert():
    opts = SearchOptions("astar", 1, "paper", "corner-cutting", "euclidean")
    assert opts.method is Method.ASTAR and opts.method == "astar" and str(opts.method) == "astar"
    assert opts.diagonal is Diagonal.CORNER_CUTTING and opts.corner_cutting
    assert opts.heuristic is Heuristic.EUCLIDEAN and opts.k == 1.0 and isinstance(opts.k, float)
    assert Mode.values() == ("exact", "paper")


def test_the_defaults_are_declared_once():
    d = SearchOptions()
    signature = inspect.signature(plan).parameters
    for name in ("method", "k", "mode", "diagonal", "heuristic", "epsilon"):
        assert signature[name].default == getattr(d, name)
    assert d.k == DEFAULT_K == 2.0
    assert d.epsilon == DEFAULT_EPSILON == 1.0
    lattice = inspect.signature(LatticeSearch).parameters
    assert lattice["k"].default == DEFAULT_K and lattice["epsilon"].default == DEFAULT_EPSILON


@pytest.mark.parametrize("name, value, words", [
    ("method", "dijkstra", "method must be one of 'astar', 'textbook', 'improved', 'theta*'"),
    ("diagonal", None, "diagonal must be one of"),
    ("heuristic", ["octile"], "heuristic must be one of"),
    ("k", float("nan"), "k must be a finite number in [0, 1e+06]"),
    ("k", True, "k must be a number"),
    ("k", "two", "k must be a number"),
    ("epsilon", 0.99, f"epsilon must be in [1, {MAX_EPSILON:g}]"),
    ("epsilon", float("nan"), "epsilon must be in"),
    ("epsilon", float("inf"), "epsilon must be in"),
    ("epsilon", 1e308, "epsilon must be in"),
    ("epsilon", True, "epsilon must be a number"),
    ("epsilon", "tight", "epsilon must be a number"),
])
def test_bad_values_name_the_option(name, value, words):
    with pytest.raises(ParameterError, match=re.escape(words)):
        SearchOptions(**{name: value})
    with pytest.raises(ParameterError):
        SearchOptions.check(name, value)


def test_mode_is_checked_only_where_it_is_used_and_landmarks_only_where_they_apply():
    assert SearchOptions(method="astar", mode="anything").mode == "anything"  # ignored
    with pytest.raises(ParameterError, match="mode must be"):
        SearchOptions(method="improved", mode="anything")
    assert SearchOptions(method="improved", mode="paper", heuristic="landmarks")
    with pytest.raises(ParameterError, match="landmarks"):
        SearchOptions(method="improved", heuristic="landmarks")
    assert penalty_scale(0) == 0.0
