"""Small worlds several test modules plan in."""

import numpy as np

from improved_astar.maps.grid import GridMap
from improved_astar.search.plan import plan


def random_world_grid(seed=0, shape=(30, 40), ratio=0.2, resolution=0.5, origin=(1.0, 2.0)):
    """A random grid with a non-trivial resolution and origin."""
    rng = np.random.default_rng(seed)
    return GridMap(rng.random(shape) < ratio, resolution=resolution, origin=origin)


def maze(resolution: float = 0.1) -> GridMap:
    """Three walls the path must wind around (24 x 24 cells)."""
    occ = np.zeros((24, 24), bool)
    occ[0:16, 6] = True
    occ[8:24, 12] = True
    occ[0:16, 18] = True
    return GridMap(occ, resolution=resolution, origin=(1.0, -2.0))


def world_path(grid: GridMap, method: str = "improved") -> np.ndarray:
    """A grid search's path across ``grid``, in world coordinates."""
    res = plan(grid, (1, 1), (grid.width - 2, grid.height - 2), method=method)
    assert res.found
    return grid.to_world(res.path)


def empty_grid(n: int = 40) -> GridMap:
    """An ``n`` x ``n`` map without obstacles."""
    return GridMap(np.zeros((n, n), bool))


def detour_world() -> tuple[GridMap, np.ndarray]:
    """A 12 x 12 map with a block standing on its lower edge, and the basic A* path from (1, 1)
    around it to (10, 1): springs alone would pull that path through the block."""
    occ = np.zeros((12, 12), bool)
    occ[0:7, 4:8] = True  # a block the path must go around
    grid = GridMap(occ)
    res = plan(grid, (1, 1), (10, 1), method="astar")
    assert res.found
    return grid, res.path
