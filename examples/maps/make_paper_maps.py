"""Regenerate the paper's four 20 x 20 environments (ROS map_server YAML + ASCII PGM) and
``paper.scen`` (their start and goal, MovingAI scenario format).

The paper's maps were never published; these are drawn after its description and
figures: start bottom-left (0, 0), goal top-right (19, 19), y up as in map_server.

* single_obstacle: one square block across the diagonal.
* narrow_channel: two overlapping walls leaving a channel two cells wide between them.
  Both are sized so that basic A* has the paper's length and node count (29.21 / 24 and
  37.56 / 34).
* random20 / random30: exactly 20 % / 30 % of the cells blocked (start and goal kept free),
  from a seeded generator (:func:`random_occupancy`). The chosen seeds are written into the
  YAML as a comment.

  - random20 (Table 2): the first seed in 0..999 whose map connects start and goal and whose
    basic A* length is closest to the paper's 29.21.
  - random30 (Table 1): the first seed in 0..SEEDS_TRIED-1 whose k = 0 row matches the whole
    of the paper's k = 0 row: length 30.38 (= 13 sqrt(2) + 12, 25 steps), 24 path nodes in
    Table 1's convention (the cells without start and goal: 26 cells) and 13 inflection
    points, for every search that row of our Table 1 shows at k = 0: basic A* (jump point
    search), textbook A* (every cell a state), improved A* k = 0 in paper mode (Euclidean
    heuristic, eq. 2, as the paper) and in exact mode. The paper's k = 0 is its basic A*; we
    have four searches that are all "k = 0", and they return different equally short paths,
    so the rule asks all four to be the paper's. Diagonal rule: no corner cutting (a diagonal
    step needs both cells beside it free, the MovingAI rule and our default); an inflection
    point is a path vertex where the move direction changes (``metrics.inflection_points``).
    Only k = 0 is used to choose: the paper's rows for k > 0 are what the reproduction
    compares against, not a criterion. :func:`table1_seed_scan` reports how many seeds
    were tried and how many matched (last run: 20,000 seeds tried, 60 with length 30.38, 9
    of those with basic A*'s 26 cells and 13 inflection points, 2 with all four searches
    matching: 13656 and 15751; the first, 13656, is the map).

Run: ``python examples/maps/make_paper_maps.py`` (deterministic; rewrites the files).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from improved_astar import GridMap, plan
from improved_astar.bench.configs import load_planners
from improved_astar.bench.reproduce import PAPER_TABLE1

HERE = Path(__file__).resolve().parent
SIZE = 20
START, GOAL = (0, 0), (SIZE - 1, SIZE - 1)


def single_obstacle() -> np.ndarray:
    occ = np.zeros((SIZE, SIZE), bool)
    occ[8:11, 8:11] = True  # [y, x]
    return occ


def narrow_channel() -> np.ndarray:
    occ = np.zeros((SIZE, SIZE), bool)
    occ[3:6, 0:13] = True   # lower wall, open on the right
    occ[8:11, 11:20] = True  # upper wall, open on the left: a 2-wide channel between
    return occ


#: Table 1's k = 0 row in the paper: length, path nodes without start and goal, inflections.
PAPER_K0_ROW = PAPER_TABLE1[0][:3]
#: How many seeds the random30 rule scans (0 .. SEEDS_TRIED - 1).
SEEDS_TRIED = 20_000
#: The k = 0 searches of our Table 1, with the reproduction's planner configurations
#: (``planners/*.toml``): basic A*, textbook A*, improved A* k = 0 in paper and exact mode.
K0_SEARCHES = {cfg.name: cfg.params for cfg in load_planners(
    None, ["astar", "textbook", "improved_k0_paper", "improved_k0_exact"])}


# the flat indices of every cell but start and goal, in order
_CANDIDATES = np.setdiff1d(np.arange(SIZE * SIZE),
                           [START[1] * SIZE + START[0], GOAL[1] * SIZE + GOAL[0]])


def random_occupancy(density: float, seed: int) -> np.ndarray:
    """Exactly ``round(density * 400)`` blocked cells of the 20 x 20 map (start and goal
    free), drawn by NumPy's PCG64 seeded with ``seed``; ``[y, x]``."""
    n_blocked = round(density * SIZE * SIZE)
    rng = np.random.default_rng(seed)
    blocked = rng.choice(_CANDIDATES, size=n_blocked, replace=False)
    occ = np.zeros(SIZE * SIZE, bool)
    occ[blocked] = True
    return occ.reshape(SIZE, SIZE)


def k0_row(occ: np.ndarray, search: dict) -> tuple[float, int, int] | None:
    """``(length, nodes without start and goal, inflection points)`` of one k = 0 search from
    START to GOAL (no corner cutting), or None when there is no path."""
    from improved_astar.metrics import inflection_points

    r = plan(GridMap(occ), START, GOAL, **{"diagonal": "no-corner-cutting", **search})
    if not r.found:
        return None
    return round(r.length, 2), len(r.cells) - 2, inflection_points(r.path)


def matches_paper_k0(occ: np.ndarray) -> bool:
    """Whether every k = 0 search of Table 1 gives the paper's k = 0 row on ``occ``."""
    return all(k0_row(occ, s) == PAPER_K0_ROW for s in K0_SEARCHES.values())


def table1_seed_scan(seeds: int = SEEDS_TRIED) -> dict:
    """Scan seeds 0..seeds-1 of the 30 % map for the Table 1 rule (module docstring):
    ``{"seed": first match or None, "tried": seeds, "length_hits": ..., "basic_hits": ...,
    "matches": [...]}``. Only k = 0 is computed."""
    first, length_hits, basic_hits, matches = None, 0, 0, []
    for seed in range(seeds):
        occ = random_occupancy(0.3, seed)
        basic = k0_row(occ, K0_SEARCHES["astar"])
        if basic is None or basic[0] != PAPER_K0_ROW[0]:
            continue
        length_hits += 1
        if basic != PAPER_K0_ROW:
            continue
        basic_hits += 1
        if matches_paper_k0(occ):
            matches.append(seed)
            first = seed if first is None else first
    return {"seed": first, "tried": seeds, "length_hits": length_hits,
            "basic_hits": basic_hits, "matches": matches}


def random_map(density: float, target_length: float) -> tuple[np.ndarray, int]:
    """The random20 rule: the first seed in 0..999 whose basic A* length is closest to
    ``target_length``."""
    best = None
    for seed in range(1000):
        occ = random_occupancy(density, seed)
        r = plan(GridMap(occ), START, GOAL, method="astar", heuristic="euclidean")
        if not r.found:
            continue
        err = abs(r.length - target_length)
        if best is None or err < best[0] - 1e-9:
            best = (err, seed, occ)
    assert best is not None
    return best[2], best[1]


def write_ros_map(name: str, occ: np.ndarray, comment: str = "") -> None:
    # map_server: the image's top row is the largest y; black (0) = occupied, white = free
    image = np.where(occ[::-1], 0, 254).astype(int)
    lines = ["P2", f"# {name}: {SIZE} x {SIZE}, 0 = obstacle", f"{SIZE} {SIZE}", "255"]
    lines += [" ".join(f"{v:3d}" for v in row) for row in image]
    (HERE / f"{name}.pgm").write_text("\n".join(lines) + "\n")
    meta = [
        f"# {name}: the paper's environment, redrawn (see make_paper_maps.py){comment}",
        f"image: {name}.pgm",
        "mode: trinary",
        "resolution: 1.0",
        "origin: [0.0, 0.0, 0.0]",
        "negate: 0",
        "occupied_thresh: 0.65",
        "free_thresh: 0.196",
    ]
    (HERE / f"{name}.yaml").write_text("\n".join(meta) + "\n")


def main() -> None:
    maps = {"single_obstacle": (single_obstacle(), ""),
            "narrow_channel": (narrow_channel(), "")}
    occ, seed = random_map(0.2, 29.21)
    maps["random20"] = (occ, f"; seed {seed}")
    scan = table1_seed_scan()
    if scan["seed"] is None:
        raise SystemExit(f"no seed in 0..{scan['tried'] - 1} matches Table 1's k = 0 row")
    print(f"random30: {scan['tried']} seeds tried, {scan['length_hits']} with basic A* length "
          f"{PAPER_K0_ROW[0]}, {scan['basic_hits']} with basic A*'s whole k = 0 row, "
          f"{len(scan['matches'])} with every k = 0 search matching ({scan['matches']}); "
          f"first: {scan['seed']}")
    maps["random30"] = (random_occupancy(0.3, scan["seed"]),
                        f"; seed {scan['seed']}, the first of {scan['tried']} tried whose k = 0 "
                        "row is the paper's")
    rows = ["version 1"]
    for name, (occ, comment) in maps.items():
        write_ros_map(name, occ, comment)
        r = plan(GridMap(occ), START, GOAL, method="astar")
        rows.append("\t".join(map(str, [0, f"{name}.yaml", SIZE, SIZE, *START, *GOAL,
                                        f"{r.length:.8f}"])))
        print(f"{name:16s} obstacles {occ.mean():5.1%}  basic A* length {r.length:.2f}"
              f"{comment}")
    (HERE / "paper.scen").write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
