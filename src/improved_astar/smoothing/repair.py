"""The RK4 smoother's guarantee, after the iterations: :func:`repair_path` makes the
integrated path valid as a continuous curve and within its clearance targets, never less
valid than the (resampled) input it came from.

How: the paper corrects points inside obstacles by linear
interpolation between their valid neighbours; this is done first. Then every segment is
checked as a continuous curve (exactly on a grid, through the validity checker at a fine
resolution otherwise), and against its clearance target. On each stretch that still fails
the points are pulled back toward the (resampled) input,
``P = P_in + lam * (P_smoothed - P_in)`` with ``lam`` halved round by round (and tapered
over a few neighbours to avoid kinks) until it passes; ``lam = 0`` is the input itself, so
the result is never less valid than the input. End points are kept. With the constraint in
the integration the clearance part of this is a safety net (``report.clearance_repairs``:
0 on the 100 maps of :mod:`improved_astar.smoothing.rk4`).
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import grey_erosion

from .checkers import PathChecker
from .rk4_report import RK4Report

__all__ = ["repair_path"]

# lam below this becomes 0 (the stretch is put back on the input path).
_LAM_FLOOR = 1.0 / 32.0
# Repair rounds before giving up on blending and reverting every unresolved stretch.
_MAX_REPAIR_ROUNDS = 40
# A segment meets its clearance target when within this of it (the exact distances of the
# input that set the targets are computed the same way, so the input always passes).
_CLEARANCE_EPS = 1e-9


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs ``[start, stop)`` of True in a 1-D bool array."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def repair_path(p: np.ndarray, p0: np.ndarray, input_ok: np.ndarray, world: PathChecker,
                report: RK4Report, fixed: bool, targets: np.ndarray | None = None
                ) -> np.ndarray:
    """The integrated points ``p`` ``(M, 2)`` made valid: the points inside obstacles
    interpolated, then every stretch that fails the continuous check or its clearance target
    pulled back toward the input points ``p0`` ``(M, 2)`` until it passes (the module
    documentation). ``input_ok`` ``(M - 1,)`` int8: each input segment valid (1), invalid (0)
    or not yet checked (-1, checked here where needed; updated in place); ``fixed``: the end
    points are put back on the input's exactly; ``targets`` ``(M - 1,)``: each segment's
    clearance target in the checker's clearance units, or None. Fills ``report``'s repair
    fields (``interpolated``, ``clearance_repairs``, ``repair_rounds``, ``pulled_back``,
    ``reverted``, ``valid``, ``input_valid``, ``blend``) and returns the result ``(M, 2)``;
    ``p`` is modified.

    Examples
    --------
    >>> import numpy as np
    >>> from improved_astar import GridMap
    >>> from improved_astar.smoothing.checkers import GridChecker
    >>> occ = np.zeros((3, 3), bool)
    >>> occ[1, 1] = True
    >>> p0 = np.array([[0.5, 0.5], [0.5, 2.5], [2.5, 2.5]])
    >>> cut = np.array([[0.5, 0.5], [1.5, 1.5], [2.5, 2.5]])  # through the blocked cell
    >>> report = RK4Report()
    >>> repair_path(cut, p0, np.ones(2, np.int8), GridChecker(GridMap(occ)), report,
    ...             True).tolist()  # lam 1 -> 0.5 (touches the square's corner) -> 0.25
    [[0.5, 0.5], [0.75, 2.25], [2.5, 2.5]]
    >>> report.valid, report.interpolated, report.pulled_back, report.repair_rounds
    (True, 1, 1, 2)
    """
    m = len(p)
    if fixed:  # exactly, not to round-off
        p[0], p[-1] = p0[0], p0[-1]
    # 1. The paper's correction: points inside obstacles -> linear interpolation between the
    #    nearest valid points, by the input's arc length.
    bad = ~world.points_valid(p)
    bad[[0, -1]] = False  # end points are valid input points (or fixed)
    if bad.any():
        s0 = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p0, axis=0).T))])
        for a, b in _runs(bad):
            lo, hi = a - 1, b
            t = (s0[a:b] - s0[lo]) / max(s0[hi] - s0[lo], 1e-300)
            p[a:b] = p[lo] + t[:, None] * (p[hi] - p[lo])
        report.interpolated = int(bad.sum())
    # 2. Continuous check (validity, and the clearance targets); pull failing stretches back
    #    toward the input until they pass. The input passes by construction (its own
    #    clearance bounds each target), so this ends.
    smoothed = p.copy()
    lam = np.ones(m)
    taper = 3
    cone = -np.abs(np.arange(-taper, taper + 1)) / (taper + 1.0)
    check = np.arange(m - 1)
    seg_ok = np.ones(m - 1, bool)
    clear_ok = np.ones(m - 1, bool)
    constrained = (np.zeros(m - 1, bool) if targets is None else targets > 0)
    rounds = 0
    while True:
        current = p0 + lam[:, None] * (smoothed - p0)
        seg_ok[check] = world.segments_valid(current, lam, check)
        need = check[constrained[check] & seg_ok[check]]
        if len(need):
            got = world.segments_clearance(current, lam, need, float(targets[need].max()))
            ok = np.asarray(got) >= targets[need] - _CLEARANCE_EPS
            if rounds == 0:
                report.clearance_repairs = int(np.count_nonzero(~ok))
            clear_ok[need] = ok
        clear_ok[check[~seg_ok[check]]] = True  # invalid: repaired as such
        # Acceptable: valid, or exactly an (invalid) input segment - never worse than it.
        on_input = (lam[:-1] == 0) & (lam[1:] == 0)
        unknown = np.flatnonzero(~seg_ok & on_input & (input_ok < 0))
        if len(unknown):
            input_ok[unknown] = world.segments_valid(p0, np.zeros(m), unknown)
        bad_seg = np.flatnonzero((~seg_ok & ~(on_input & (input_ok == 0)))
                                 | (~clear_ok & ~on_input))
        if len(bad_seg) == 0:
            break
        rounds += 1
        target = lam.copy()
        ends = np.unique(np.concatenate([bad_seg, bad_seg + 1]))
        if rounds > _MAX_REPAIR_ROUNDS:
            target[ends] = 0.0
        else:
            target[ends] *= 0.5
        target[target < _LAM_FLOOR] = 0.0
        # Taper: no point may keep more than its neighbour's lam plus a ramp (no kinks).
        new_lam = np.minimum(lam, grey_erosion(target, structure=cone, mode="nearest"))
        new_lam[new_lam < _LAM_FLOOR] = 0.0
        changed = np.flatnonzero(new_lam != lam)
        lam = new_lam
        check = np.unique(np.clip(np.concatenate([changed - 1, changed]), 0, m - 2))
    report.repair_rounds = rounds
    moved = np.any(smoothed != p0, axis=1)
    report.pulled_back = int(np.sum((lam > 0) & (lam < 1) & moved))
    report.reverted = int(np.sum((lam == 0) & moved))
    report.valid = bool(seg_ok.all())
    if report.input_valid is None and np.any(input_ok == 0):
        report.input_valid = False
    report.blend = lam
    return p0 + lam[:, None] * (smoothed - p0)
