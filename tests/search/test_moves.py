"""Lattice moves and headings."""

import math

import numpy as np
import pytest

from improved_astar.search.moves import heading_yaws


def test_heading_yaws_follow_the_lattice_moves():
    np.testing.assert_allclose(heading_yaws(8), np.arange(8) * math.pi / 4 -
                               np.where(np.arange(8) > 4, 2 * math.pi, 0))
    y16 = heading_yaws(16)
    assert y16[1] == pytest.approx(math.atan2(1, 2))
