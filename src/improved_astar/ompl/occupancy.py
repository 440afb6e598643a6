"""The per-heading occupancy of the search lattice from an FCL world: the fast path of
:class:`~improved_astar.ompl.planner.ImprovedAStar` for our own
:class:`~improved_astar.ompl.validity.FCLValidityChecker` (FCL is asked only near obstacles).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import shapely
from scipy import ndimage

from ..errors import ParameterError
from ..maps import GridMap
from ..search.moves import heading_yaws
from ..smoothing.distance import DistanceField
from .collision import CollisionWorld, Footprint

__all__ = ["free_layers"]


def free_layers(world_or_grid: CollisionWorld | GridMap, footprint: Footprint,
                headings: int = 8, *, grid: GridMap | None = None,
                should_stop: Callable[[], bool] | None = None) -> np.ndarray | None:
    """Per-heading occupancy of the search lattice, as ``LatticeSearch`` expects.

    Returns bool ``(L, H, W)``: ``[j, y, x]`` is True when the footprint centred on cell
    ``(x, y)``'s centre with heading j's yaw
    (:func:`~improved_astar.search.moves.heading_yaws`) is collision-free in the world.
    ``L = 1`` for rotation-invariant footprints (point, circle), else ``headings``.

    The lattice cells are ``grid``'s (default: the world's own grid; a :class:`GridMap`
    argument is turned into ``CollisionWorld.from_grid``). FCL is asked only where the
    answer is not already known from the distance of the cell centre to the obstacles: a
    cell whose centre is farther than the circumscribed radius from every obstacle is free,
    one nearer than the inscribed radius (or inside an obstacle cell) is blocked. For grid
    worlds the distance is exact (:class:`~improved_astar.smoothing.distance.DistanceField`), so a
    circle robot needs FCL only at exact ties; for polygon worlds a Euclidean distance
    transform of a conservative raster gives a lower bound (the free rule only).

    ``should_stop`` (e.g. an OMPL termination condition) is polled every 1000 FCL queries;
    when it returns True the computation stops and None is returned.
    """
    if isinstance(world_or_grid, GridMap):
        world = CollisionWorld.from_grid(world_or_grid)
        grid = world_or_grid
    else:
        world = world_or_grid
        grid = grid if grid is not None else world.grid
    if grid is None:
        raise ParameterError("a polygon world needs grid= to define the lattice cells")
    grid.check_unrotated("free_layers")  # cell centres by origin + resolution * index
    exact_cells = world.grid is grid  # the obstacle cells *are* the world's obstacles
    res = grid.resolution
    walled = world.bounds is not None
    eps = 1e-9 * max(res, 1.0)
    if exact_cells:
        # Exact distance from each cell centre to the nearest obstacle square (and to the
        # outside of the map when walled): both rules are then exact statements.
        centres = np.stack(np.meshgrid(np.arange(grid.width) + 0.5,
                                       np.arange(grid.height) + 0.5), axis=-1).reshape(-1, 2)
        field = DistanceField.of(grid, border_is_obstacle=walled)
        reach = footprint.circumscribed_radius / res + 1.0
        clearance = field.distance(centres, max_distance=reach).reshape(grid.shape) * res
        surely_free = clearance > footprint.circumscribed_radius + eps
        covers_centre = footprint.kind != "polygon" or footprint.inscribed_radius > 0
        surely_blocked = covers_centre & (
            grid.occupancy | (clearance < footprint.inscribed_radius - eps))
    else:
        # A conservative raster of the world (every cell an obstacle enters is blocked) and
        # its centre-to-centre distance transform: the nearest obstacle square is at least
        # d - sqrt(2)/2 cells away when the nearest obstacle cell centre is d cells away.
        occ = GridMap.from_polygons(world.polygons + [shapely.box(*b) for b in world.boxes],
                                    grid.width, grid.height, resolution=res,
                                    origin=grid.origin).occupancy
        padded = np.pad(occ, 1, constant_values=walled)
        if padded.any():
            centre_dist = ndimage.distance_transform_edt(~padded)[1:-1, 1:-1]
        else:
            centre_dist = np.full(occ.shape, np.inf)
        surely_free = (centre_dist - math.sqrt(0.5)) * res > footprint.circumscribed_radius
        surely_blocked = np.zeros_like(surely_free)
    yaws = heading_yaws(headings) if not footprint.rotation_invariant else np.zeros(1)
    layers = np.repeat(surely_free[None], len(yaws), axis=0)
    band_y, band_x = np.nonzero(~surely_free & ~surely_blocked)
    if len(band_x):
        robot = world.robot(footprint)
        cx = grid.origin[0] + (band_x + 0.5) * res
        cy = grid.origin[1] + (band_y + 0.5) * res
        for j, yaw in enumerate(yaws):
            layer = layers[j]
            for i, (x, y, px, py) in enumerate(zip(band_x.tolist(), band_y.tolist(),
                                                   cx.tolist(), cy.tolist(), strict=True)):
                if should_stop is not None and i % 1000 == 0 and should_stop():
                    return None
                layer[y, x] = not robot.collides(px, py, yaw)
    return layers
