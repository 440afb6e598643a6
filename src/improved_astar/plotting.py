"""Figures: a map with its start, goal and any number of paths, drawn in world coordinates
(x right, y up, so map row 0 is at the bottom, as in map_server)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .errors import ParameterError
from .maps import GridMap

__all__ = ["figure_path", "plot_paths", "save_figure"]

# basic A* blue and improved red as in the paper's figures 4-6; then a qualitative cycle
_COLOURS = ["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown",
            "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]


def plot_paths(grid: GridMap, paths: Mapping[str, np.ndarray], *, start=None, goal=None,
               title: str | None = None, ax=None, styles: Mapping[str, dict] | None = None):
    """Draw ``grid`` (obstacles black) and each labelled ``(N, 2)`` path in map coordinates.

    ``start`` and ``goal`` are cells ``(x, y)`` (green circle, purple cross, as in the
    paper). ``styles`` may give matplotlib line keywords per label. Returns the Figure.
    """
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    own_figure = ax is None
    if own_figure:
        side = 6.0
        aspect = grid.height / grid.width
        fig, ax = plt.subplots(figsize=(side, max(side * aspect, 2.5)))
    else:
        fig = ax.figure
    ox, oy = grid.origin
    r = grid.resolution
    extent = (ox, ox + grid.width * r, oy, oy + grid.height * r)
    image = ax.imshow(grid.occupancy, origin="lower", extent=extent, cmap="gray_r", vmin=0,
                      vmax=1, interpolation="nearest")
    limits = extent
    if grid.yaw:  # the map frame is rotated about the origin (map_server's yaw): so is its image
        from matplotlib.transforms import Affine2D

        image.set_transform(Affine2D().rotate_around(ox, oy, grid.yaw) + ax.transData)
        corners = grid.to_world(np.array([[0, 0], [grid.width, 0], [0, grid.height],
                                          [grid.width, grid.height]]))
        limits = (*_span(corners[:, 0]), *_span(corners[:, 1]))
    elif max(grid.width, grid.height) <= 60:  # the cell grid on small maps, as the paper does
        ax.set_xticks(np.arange(extent[0], extent[1] + 1e-9, r), minor=True)
        ax.set_yticks(np.arange(extent[2], extent[3] + 1e-9, r), minor=True)
        ax.grid(which="minor", color="0.8", linewidth=0.5)
    for i, (label, path) in enumerate(paths.items()):
        p = np.asarray(path, dtype=float)
        if len(p) == 0:
            continue
        w = grid.to_world(p)
        style = {"color": _COLOURS[i % len(_COLOURS)], "linewidth": 1.8}
        style.update((styles or {}).get(label, {}))
        ax.plot(w[:, 0], w[:, 1], label=label, **style)
    if start is not None:
        s = grid.to_world(np.asarray(start, float) + 0.5)
        ax.plot(*s, "o", color="green", markersize=9, label="start", zorder=5)
    if goal is not None:
        g = grid.to_world(np.asarray(goal, float) + 0.5)
        ax.plot(*g, "x", color="purple", markersize=10, markeredgewidth=2.5, label="goal",
                zorder=5)
    ax.set_xlim(limits[0], limits[1])
    ax.set_ylim(limits[2], limits[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if title:
        ax.set_title(title)
    if paths:
        if own_figure:  # beside the map, where it hides nothing
            ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, borderaxespad=0)
        else:  # a panel of someone else's figure: stay inside it
            ax.legend(loc="best", fontsize=7, framealpha=0.85)
    return fig


def _span(values: np.ndarray) -> tuple[float, float]:
    return float(values.min()), float(values.max())


def figure_path(path: str | Path) -> Path:
    """The file :func:`save_figure` writes for ``path``: ``.png`` is added to a name without
    an extension (as matplotlib does, so the path printed is the path written); an
    extension matplotlib cannot write raises :class:`~improved_astar.errors.ParameterError`."""
    from matplotlib.backend_bases import FigureCanvasBase

    out = Path(path)
    if not out.suffix:
        out = out.with_name(out.name + ".png")
    formats = FigureCanvasBase.get_supported_filetypes()
    if out.suffix[1:].lower() not in formats:
        raise ParameterError(f"cannot draw a figure as '{out.suffix}' ({out}): use one of "
                             f"{', '.join('.' + f for f in sorted(formats))}")
    return out


def save_figure(fig, path: str | Path) -> Path:
    """Save and close ``fig`` (creating the folder) at :func:`figure_path` ``(path)``; returns
    the path written."""
    import matplotlib.pyplot as plt

    out = figure_path(path)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, format=out.suffix[1:].lower(), dpi=120, bbox_inches="tight")
    finally:
        plt.close(fig)
    return out
