"""The turn tables follow eq. 5."""

from __future__ import annotations

import math

import numpy as np
import pytest

from improved_astar.maps.grid import GridMap
from improved_astar.search.costs import angle_cost
from improved_astar.search.plan import plan
from tests.reference import SQRT2


def test_turn_costs_follow_eq5():
    assert angle_cost(1.0) == pytest.approx(2 / math.e - 1)
    assert angle_cost(0.0) == pytest.approx(1.0)
    assert angle_cost(-1.0) == pytest.approx(2.0)
    assert angle_cost(math.cos(math.pi / 4)) == pytest.approx(2 * math.exp(-SQRT2 / 2) - 1)
    # exact mode on an empty map: a straight line has no penalty, one 90-degree turn costs
    # k * (1 - (2/e - 1))
    empty = GridMap(np.zeros((3, 6), bool))
    assert plan(empty, (0, 1), (5, 1), k=2.0).cost == pytest.approx(5.0)
    wall = np.zeros((4, 4), bool)
    wall[1:, :3] = True  # forces (0,0) -> (3,0) -> (3,3): one 90-degree turn
    r = plan(GridMap(wall), (0, 0), (3, 3), k=2.0)
    assert r.cost == pytest.approx(6.0 + 2.0 * (1.0 - (2 / math.e - 1)))
