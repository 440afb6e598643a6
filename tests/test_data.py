"""The files shipped with the package."""

from __future__ import annotations

import pytest

from improved_astar.maps.readers import load_map
from tests.conftest import PAPER_MAPS


def test_paper_maps_ship_with_start_and_goal():
    from improved_astar import load_scenarios

    problems = load_scenarios(PAPER_MAPS / "paper.scen")
    names = [p.map_name for p in problems]
    assert names == ["single_obstacle.yaml", "narrow_channel.yaml", "random20.yaml",
                     "random30.yaml"]
    for p in problems:
        g = load_map(PAPER_MAPS / p.map_name)
        assert g.shape == (20, 20) and p.start == (0, 0) and p.goal == (19, 19)
        assert g.is_free(*p.start) and g.is_free(*p.goal)
    assert load_map(PAPER_MAPS / "random20.yaml").obstacle_ratio == pytest.approx(0.20)
    assert load_map(PAPER_MAPS / "random30.yaml").obstacle_ratio == pytest.approx(0.30)
