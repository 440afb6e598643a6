"""Collision geometry with python-fcl: robot footprints and obstacle worlds (no OMPL here;
the validity checker built on them is :mod:`improved_astar.ompl.validity`).

Geometry is planar, in world coordinates (metres). FCL works in 3-D, so obstacles are
extruded to ``z in [-1, 1]`` and robot footprints to ``z in [-0.5, 0.5]``: their overlap in
3-D is exactly their overlap in the plane. A footprint is given in the robot frame (x
forward along the heading, y to the left) and posed at ``(x, y, yaw)``.

The map border is an obstacle for worlds built from a grid (four thick walls just outside the
map), as in :mod:`improved_astar.smoothing.distance`: a robot may not stick out of the map.

Distances: python-fcl 0.7's GJK distance is unreliable for box and convex pairs (about 15 %
of random box-box queries come back too large, in one argument order or the other), so
:meth:`CollisionWorld.distance` uses FCL's analytic sphere-box distance for point and circle
robots in grid worlds and exact 2-D distances from shapely otherwise. Collision queries (the
validity check itself) always use FCL.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import fcl
import numpy as np
import shapely

from ..errors import ParameterError
from ..maps import GridMap

__all__ = ["CollisionWorld", "Footprint"]

_OBSTACLE_HALF_HEIGHT = 1.0
_ROBOT_HEIGHT = 1.0
_POINT_RADIUS = 1e-9  # FCL has no point shape; a sphere this small is one for all purposes


# -- footprints -----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Footprint:
    """A robot's planar shape in its own frame (metres; x along the heading).

    Build one with :meth:`point`, :meth:`circle`, :meth:`rectangle` or :meth:`polygon`.
    ``inscribed_radius`` is the radius of the largest origin-centred disc inside the shape
    (0 when the origin is not inside), ``circumscribed_radius`` of the smallest
    origin-centred disc containing it.
    """

    kind: str
    radius: float
    outline: np.ndarray  # (M, 2) counter-clockwise vertices for rectangle/polygon, else (0, 2)
    inscribed_radius: float
    circumscribed_radius: float

    @classmethod
    def point(cls) -> Footprint:
        return cls("point", 0.0, np.zeros((0, 2)), 0.0, 0.0)

    @classmethod
    def circle(cls, radius: float) -> Footprint:
        r = _positive(radius, "radius")
        return cls("circle", r, np.zeros((0, 2)), r, r)

    @classmethod
    def rectangle(cls, length: float, width: float) -> Footprint:
        """A ``length`` x ``width`` rectangle centred on the robot, ``length`` along x."""
        hl, hw = _positive(length, "length") / 2, _positive(width, "width") / 2
        outline = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])
        return cls("rectangle", 0.0, outline, min(hl, hw), math.hypot(hl, hw))

    @classmethod
    def polygon(cls, points: Iterable[Iterable[float]]) -> Footprint:
        """A simple polygon ``(M, 2)`` of vertices in the robot frame (either orientation)."""
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise ParameterError("polygon needs (M, 2) vertices with M >= 3, got shape "
                                 f"{pts.shape}")
        if not np.all(np.isfinite(pts)):
            raise ParameterError("polygon vertices must be finite")
        poly = shapely.Polygon(pts)
        if not poly.is_valid or poly.area <= 0:
            raise ParameterError("polygon must be simple (no self-intersection) with positive area")
        poly = shapely.geometry.polygon.orient(poly, 1.0)
        outline = np.asarray(poly.exterior.coords)[:-1]
        origin = shapely.Point(0.0, 0.0)
        inscribed = poly.exterior.distance(origin) if poly.contains(origin) else 0.0
        circumscribed = float(np.max(np.hypot(outline[:, 0], outline[:, 1])))
        return cls("polygon", 0.0, outline, float(inscribed), circumscribed)

    @property
    def rotation_invariant(self) -> bool:
        """True for point and circle footprints: validity does not depend on the yaw."""
        return self.kind in ("point", "circle")

    def shape_at(self, x: float, y: float, yaw: float = 0.0) -> shapely.Geometry:
        """The footprint posed at world ``(x, y, yaw)`` as a shapely geometry."""
        if self.kind == "point":
            return shapely.Point(x, y)
        if self.kind == "circle":
            return shapely.Point(x, y).buffer(self.radius, quad_segs=64)
        c, s = math.cos(yaw), math.sin(yaw)
        pts = self.outline @ np.array([[c, s], [-s, c]]) + (x, y)
        return shapely.Polygon(pts)

    def _fcl_geometries(self) -> list[fcl.CollisionGeometry]:
        if self.kind == "point":
            return [fcl.Sphere(_POINT_RADIUS)]
        if self.kind == "circle":
            # A sphere centred in the obstacles' z-range: its cross-section at z = 0 is the
            # circle, and every other slice lies inside it.
            return [fcl.Sphere(self.radius)]
        if self.kind == "rectangle":
            hl, hw = self.outline[2]
            return [fcl.Box(2 * hl, 2 * hw, _ROBOT_HEIGHT)]
        return [_prism(tri) for tri in _convex_pieces(self.outline)]


def _positive(value: float, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"{name} must be a positive finite number, got {value!r}")
    return v


def _convex_pieces(outline: np.ndarray) -> list[np.ndarray]:
    """The polygon itself when convex, else its constrained Delaunay triangles."""
    poly = shapely.Polygon(outline)
    if abs(poly.convex_hull.area - poly.area) <= 1e-12 * max(poly.area, 1.0):
        hull = shapely.geometry.polygon.orient(poly.convex_hull, 1.0)
        return [np.asarray(hull.exterior.coords)[:-1]]
    pieces = []
    for tri in shapely.get_parts(shapely.constrained_delaunay_triangles(poly)):
        tri = shapely.geometry.polygon.orient(tri, 1.0)
        pieces.append(np.asarray(tri.exterior.coords)[:-1])
    return pieces


def _prism(ccw: np.ndarray, half_height: float = _ROBOT_HEIGHT / 2) -> fcl.Convex:
    """A convex polygon (counter-clockwise) extruded to ``z in [-h, h]``."""
    n = len(ccw)
    verts = np.vstack([np.c_[ccw, np.full(n, -half_height)], np.c_[ccw, np.full(n, half_height)]])
    faces = [n, *range(n - 1, -1, -1), n, *range(n, 2 * n)]  # bottom faces down, top up
    for i in range(n):
        j = (i + 1) % n
        faces += [4, i, j, n + j, n + i]
    return fcl.Convex(verts, n + 2, np.array(faces, dtype=np.int64))


# -- worlds ---------------------------------------------------------------------------------
def _merge_cells(occupancy: np.ndarray) -> np.ndarray:
    """Obstacle cells as few axis-aligned boxes ``(K, 4)`` of cell bounds
    ``[x0, y0, x1, y1)``: each row's runs, with a run extended upward while the next row has
    the identical run (a run-merging sweep; exact cover, no overlaps)."""
    h, w = occupancy.shape
    boxes: list[list[int]] = []
    open_runs: dict[tuple[int, int], int] = {}
    for y in range(h):
        row = np.concatenate([[False], occupancy[y], [False]])
        edges = np.flatnonzero(row[1:] != row[:-1])
        runs = set(zip(edges[0::2].tolist(), edges[1::2].tolist(), strict=True))
        still_open = {}
        for run in runs:
            idx = open_runs.get(run)
            if idx is None:
                idx = len(boxes)
                boxes.append([run[0], y, run[1], y + 1])
            else:
                boxes[idx][3] = y + 1
            still_open[run] = idx
        open_runs = still_open
    return np.array(boxes, dtype=np.int64).reshape(-1, 4)


class CollisionWorld:
    """Static obstacles in an FCL ``DynamicAABBTreeCollisionManager`` (and, for exact 2-D
    distances, a shapely ``STRtree``).

    Build with :meth:`from_grid` or :meth:`from_polygons`. ``boxes`` is ``(K, 4)``
    ``[xmin, ymin, xmax, ymax]`` in metres for box obstacles (grid worlds), ``grid`` the map a
    grid world came from (else None), ``bounds`` ``[[xmin, ymin], [xmax, ymax]]`` when the
    world is walled in.
    """

    def __init__(self, boxes: np.ndarray, polygons: list, bounds: np.ndarray | None,
                 grid: GridMap | None = None):
        self.boxes = np.asarray(boxes, dtype=float).reshape(-1, 4)
        self.polygons = list(polygons)
        self.bounds = None if bounds is None else np.asarray(bounds, dtype=float)
        self.grid = grid
        walls = [] if self.bounds is None else _walls(self.bounds)
        all_boxes = np.vstack([self.boxes, np.asarray(walls, dtype=float).reshape(-1, 4)])
        self._objects = [_box_object(b) for b in all_boxes]
        for poly in self.polygons:
            for piece in _convex_pieces(np.asarray(poly.exterior.coords)[:-1]):
                self._objects.append(fcl.CollisionObject(_prism(piece, _OBSTACLE_HALF_HEIGHT)))
        self.only_boxes = not self.polygons
        self.manager = fcl.DynamicAABBTreeCollisionManager()
        if self._objects:
            self.manager.registerObjects(self._objects)
        self.manager.setup()
        shapes = [shapely.box(*b) for b in all_boxes] + self.polygons
        self._shapes = np.array(shapes, dtype=object)
        self._tree = shapely.STRtree(self._shapes) if shapes else None

    @classmethod
    def from_grid(cls, grid: GridMap, *, border: bool = True) -> CollisionWorld:
        """Obstacle cells of ``grid`` merged into boxes, in world coordinates. With
        ``border=True`` the outside of the map is an obstacle too."""
        grid.check_unrotated("CollisionWorld.from_grid")  # axis-aligned boxes
        cells = _merge_cells(grid.occupancy)
        ox, oy = grid.origin
        boxes = cells * grid.resolution + np.array([ox, oy, ox, oy])
        bounds = None
        if border:
            bounds = np.array([[ox, oy], [ox + grid.resolution * grid.width,
                                          oy + grid.resolution * grid.height]])
        return cls(boxes, [], bounds, grid)

    @classmethod
    def from_polygons(cls, polygons: Iterable, *, bounds=None) -> CollisionWorld:
        """Shapely polygons (or MultiPolygons) in world coordinates, non-convex allowed
        (holes are not supported: split such a polygon). ``bounds``
        ``[[xmin, ymin], [xmax, ymax]]`` adds walls outside that rectangle."""
        polys = []
        for geom in polygons:
            for part in shapely.get_parts(geom):
                if not isinstance(part, shapely.Polygon) or part.is_empty:
                    raise ParameterError(f"expected polygons, got {part.geom_type}")
                if not part.is_valid:
                    raise ParameterError("obstacle polygons must be valid (no self-intersection)")
                if len(part.interiors):
                    raise ParameterError("obstacle polygons with holes are not supported")
                polys.append(shapely.geometry.polygon.orient(part, 1.0))
        b = None if bounds is None else np.asarray(bounds, dtype=float).reshape(2, 2)
        return cls(np.zeros((0, 4)), polys, b)

    @property
    def size(self) -> int:
        """Number of FCL objects in the broad phase (walls and convex pieces included)."""
        return len(self._objects)

    def robot(self, footprint: Footprint) -> _PosedRobot:
        """A reusable posed robot for fast repeated queries against this world."""
        return _PosedRobot(self, footprint)

    def collides(self, footprint: Footprint, x: float, y: float, yaw: float = 0.0) -> bool:
        return self.robot(footprint).collides(x, y, yaw)

    def distance(self, footprint: Footprint, x: float, y: float, yaw: float = 0.0) -> float:
        return self.robot(footprint).distance(x, y, yaw)


def _walls(bounds: np.ndarray) -> list[list[float]]:
    (x0, y0), (x1, y1) = bounds
    t = max(x1 - x0, y1 - y0)  # thicker than any robot that fits the map
    return [[x0 - t, y0 - t, x1 + t, y0], [x0 - t, y1, x1 + t, y1 + t],
            [x0 - t, y0, x0, y1], [x1, y0, x1 + t, y1]]


def _box_object(b: np.ndarray) -> fcl.CollisionObject:
    x0, y0, x1, y1 = b
    geom = fcl.Box(x1 - x0, y1 - y0, 2 * _OBSTACLE_HALF_HEIGHT)
    return fcl.CollisionObject(geom, fcl.Transform(np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.0])))


class _PosedRobot:
    """FCL objects of one footprint, re-posed for each query against one world."""

    def __init__(self, world: CollisionWorld, footprint: Footprint):
        self.world = world
        self.footprint = footprint
        self.objects = [fcl.CollisionObject(g) for g in footprint._fcl_geometries()]
        self._spherical = footprint.rotation_invariant
        self._fcl_distance = self._spherical and world.only_boxes

    def _pose(self, x: float, y: float, yaw: float) -> None:
        t = np.array([x, y, 0.0])
        if self._spherical:
            for o in self.objects:
                o.setTranslation(t)
        else:
            q = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
            tf = fcl.Transform(q, t)
            for o in self.objects:
                o.setTransform(tf)

    def collides(self, x: float, y: float, yaw: float = 0.0) -> bool:
        """True when the footprint at ``(x, y, yaw)`` overlaps (or touches) an obstacle."""
        self._pose(x, y, yaw)
        for o in self.objects:
            data = fcl.CollisionData()
            self.world.manager.collide(o, data, fcl.defaultCollisionCallback)
            if data.result.is_collision:
                return True
        return False

    def distance(self, x: float, y: float, yaw: float = 0.0) -> float:
        """Distance (metres) from the footprint at ``(x, y, yaw)`` to the nearest obstacle;
        0 when in collision; ``inf`` in an empty world."""
        if self.collides(x, y, yaw):
            return 0.0
        if self._fcl_distance:
            data = fcl.DistanceData()
            self.world.manager.distance(self.objects[0], data, fcl.defaultDistanceCallback)
            d = data.result.min_distance
            return max(0.0, d + (_POINT_RADIUS if self.footprint.kind == "point" else 0.0))
        tree = self.world._tree
        if tree is None:
            return math.inf
        shape = self.footprint.shape_at(x, y, yaw)
        _, dist = tree.query_nearest(shape, return_distance=True, all_matches=False)
        return float(dist[0]) if len(dist) else math.inf
