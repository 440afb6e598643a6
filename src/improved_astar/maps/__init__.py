"""Occupancy grids and the files they come from.

:class:`GridMap` (:mod:`.grid`) is the map every part of the library plans on;
:func:`load_map` (:mod:`.readers`) reads MovingAI, ROS map_server, image and ``.npy`` maps;
:func:`load_scenarios` (:mod:`.scenarios`) reads MovingAI ``.scen`` problem sets.
"""

from ..errors import MapFormatError
from .grid import GridMap
from .readers import MAX_CELLS, load_map
from .scenarios import Scenario, load_scenarios

__all__ = ["MAX_CELLS", "GridMap", "MapFormatError", "Scenario", "load_map", "load_scenarios"]
