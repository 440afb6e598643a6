"""Regenerate the paper's four 20 x 20 environments (ROS map_server YAML + ASCII PGM) and
``paper.scen`` (their start and goal, MovingAI scenario format).

The paper's maps were never published; these are drawn after its description and
figures: start bottom-left (0, 0), goal top-right (19, 19), y up as in map_server.

* single_obstacle: one square block across the diagonal.
* narrow_channel: two overlapping walls leaving a channel two cells wide between them.
  Both are sized so that basic A* has the paper's length and node count (29.21 / 24 and
  37.56 / 34).
* random20 / random30: exactly 20 % / 30 % of the cells blocked (start and goal kept free),
  from a seeded generator; the seed is the first in 0..999 whose map connects start and goal
  and whose basic A* length is closest to the paper's (29.21 and 30.38). The chosen seeds
  are written into the YAML as a comment.

Run: ``python examples/maps/make_paper_maps.py`` (deterministic; rewrites the files).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from improved_astar import GridMap, plan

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


def random_map(density: float, target_length: float) -> tuple[np.ndarray, int]:
    n_blocked = round(density * SIZE * SIZE)
    best = None
    for seed in range(1000):
        rng = np.random.default_rng(seed)
        candidates = [i for i in range(SIZE * SIZE)
                      if i not in (START[1] * SIZE + START[0], GOAL[1] * SIZE + GOAL[0])]
        blocked = rng.choice(candidates, size=n_blocked, replace=False)
        occ = np.zeros(SIZE * SIZE, bool)
        occ[blocked] = True
        occ = occ.reshape(SIZE, SIZE)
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
    for density, target in ((0.2, 29.21), (0.3, 30.38)):
        occ, seed = random_map(density, target)
        maps[f"random{round(density * 100)}"] = (occ, f"; seed {seed}")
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
