"""The clearance constraint of the RK4 smoother: what each segment of the result must keep
(:func:`clearance_targets`), how eq. 9 hands over to the projection below it
(:func:`repulsion_floors`) and how many passes the projection makes after each RK4 step
(:data:`PROJECTION_SWEEPS`). The projection itself is the checker's ``project``
(:func:`improved_astar._kernels.rk4.project_clearance` on a grid); the check after the
iterations is :func:`improved_astar.smoothing.repair.repair_path`.

The constraint (``min_clearance = c``, :func:`~improved_astar.smoothing.rk4.smooth_rk4`):
segment ``i`` of the result is at least ``min(c, e_i)`` from the obstacles, ``e_i`` the
clearance of segment ``i`` of the (resampled) input, as a continuous segment: never closer than
``c`` except where the input already is, and there never closer than the input. Default ``c``:
the input's own clearance (its minimum), so a grid path keeps 0.5 cells; ``0`` switches it off
(the paper's behaviour, a shorter and tighter path). It is part of the integration: after every
RK4 step each segment closer than its target is pushed out along the normal from its nearest
obstacle point, and a segment that pushes cannot settle (two constraints meeting exactly, e.g. a
gap exactly ``2 c`` wide) has its step there shortened (its end points pulled toward the points
before the step, which met the constraint): see
:func:`improved_astar._kernels.rk4.project_clearance`. Below its target a point is the
projection's business, so there eq. 9 is held at its value at the target
(:func:`repulsion_floors`): otherwise the RK4 stages, which are not projected, run into a stiff
wall inside the constraint and collapse the step (to its 1/1000 floor on grid paths: 20 ms a
20 x 20 path instead of 2.8 ms, for paths 3.2 % shorter instead of 3.1 %). On a grid this is exact
(distances to the squares, map border included; "at least" to 1e-9 cells of float round-off);
through another checker it needs ``segments_clearance`` and ``project``
(:class:`~improved_astar.smoothing.checkers.PathChecker`).
"""

from __future__ import annotations

import math

import numpy as np

from .checkers import PathChecker
from .rk4_params import RK4Params

__all__ = ["PROJECTION_SWEEPS", "clearance_targets", "repulsion_floors"]

#: Passes of pushes of the projection after each RK4 step (a push away from one obstacle can
#: bring a segment closer to another); what they leave is pulled toward the input (see
#: :func:`improved_astar._kernels.rk4.project_clearance`).
#: The projection counts a segment as meeting its target within the kernel's ``_SLACK``
#: (1e-10 cells; the repair's check accepts 1e-9): where two constraints meet exactly (a gap
#: exactly as wide as the target) pushes converge only geometrically, and a step short by
#: less is not worth undoing.
PROJECTION_SWEEPS = 64


def clearance_targets(p0: np.ndarray, world: PathChecker, params: RK4Params,
                      input_ok: np.ndarray | None = None) -> np.ndarray | None:
    """Each segment's clearance target ``(M - 1,)`` in the checker's clearance units,
    ``min(c, e_i)`` (see :func:`~improved_astar.smoothing.rk4.smooth_rk4`), or None when
    there is no constraint (``c = 0``, or a checker without ``segments_clearance``).
    Segments known invalid get 0."""
    c = params.min_clearance
    measure = getattr(world, "segments_clearance", None)
    if c == 0 or measure is None:
        return None
    m = len(p0)
    # Only distances up to the target matter (a search radius, not the whole map). For the
    # input's own clearance, its minimum: no segment is farther than its end points, so the
    # smallest point distance bounds it.
    limit = float(c) if c is not None else math.inf
    bound = getattr(world, "points_clearance_bound", None)
    if c is None and bound is not None:
        limit = float(bound(p0))
    clear = np.asarray(measure(p0, np.zeros(m), np.arange(m - 1), limit), float)
    if input_ok is not None:
        clear = np.where(input_ok == 0, 0.0, clear)
    if c is None:  # the input's own clearance: the smallest (exact, it is below the bound)
        limit = float(clear.min())
        if not math.isfinite(limit) or limit <= 0:
            return None
    targets = np.minimum(clear, limit)
    return targets if np.any(targets > 0) else None


def repulsion_floors(targets: np.ndarray | None, m: int, params: RK4Params) -> np.ndarray:
    """Each point's floor of ``d`` in eq. 9 ``(m,)``: ``min_distance``, and under the
    clearance constraint the smaller target of the point's two segments (path units). Below
    its target a point is the projection's business: eq. 9 there would only be a stiff wall
    inside the constraint that the RK4 stages run into, collapsing the step (to the 1/1000
    floor on grid paths) without moving the result. With ``r`` at or below the target
    (the default ``r = 0.5`` and a grid path's 0.5) the repulsion is then off there."""
    floors = np.full(m, float(params.min_distance))
    if targets is not None:
        vertex = np.minimum(np.concatenate([[targets[0]], targets]),
                            np.concatenate([targets, [targets[-1]]]))
        floors = np.maximum(floors, vertex)
    return floors
