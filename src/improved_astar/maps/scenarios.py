"""MovingAI scenario files (``.scen``): start/goal pairs with their published optimal lengths."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from ..errors import MapFormatError
from ._files import read_bytes

__all__ = ["MAX_SCENARIO_BYTES", "Scenario", "load_scenarios"]

#: The largest ``.scen`` file read (MovingAI's largest are a few MiB).
MAX_SCENARIO_BYTES = 1 << 26


@dataclass(frozen=True)
class Scenario:
    """One MovingAI problem. Coordinates are cells ``(x, y)``: x = column, y = row."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def load_scenarios(path: str | Path) -> list[Scenario]:
    """Read a MovingAI ``.scen`` file, ``version 1`` (tab-separated) or ``version 1.0``
    (space-separated). Raises :class:`MapFormatError` with the line number on bad lines (and
    for a path that is not a regular file, or one larger than :data:`MAX_SCENARIO_BYTES`),
    ``FileNotFoundError`` when nothing is there."""
    p = Path(path)
    data = read_bytes(p, MAX_SCENARIO_BYTES, "scenario file")
    try:
        lines = data.decode("utf-8").splitlines()
    except UnicodeDecodeError as exc:
        raise MapFormatError(p, f"not a text scenario file ({exc.reason})") from None
    if not lines or not lines[0].strip().lower().startswith("version"):
        raise MapFormatError(p, "first line must be 'version 1' or 'version 1.0'", 1)
    version = lines[0].split()[1:] or [""]
    if version[0] not in ("1", "1.0"):
        raise MapFormatError(p, f"unsupported scenario version '{version[0]}'", 1)
    out: list[Scenario] = []
    for lineno, raw in enumerate(lines[1:], start=2):
        line = raw.strip()
        if not line:
            continue
        fields = line.split("\t") if "\t" in line else line.split()
        if len(fields) != 9:
            raise MapFormatError(p, f"expected 9 fields, found {len(fields)}", lineno)
        try:
            bucket, width, height, sx, sy, gx, gy = (
                int(fields[i]) for i in (0, 2, 3, 4, 5, 6, 7))
            optimal = float(fields[8])
        except ValueError:
            raise MapFormatError(p, f"non-numeric field in '{line}'", lineno) from None
        if not math.isfinite(optimal) or optimal < 0:
            raise MapFormatError(p, f"optimal length must be finite and >= 0, got {optimal}",
                                 lineno)
        if width < 1 or height < 1:
            raise MapFormatError(p, f"map size must be positive, got {width} x {height}", lineno)
        for name, (x, y) in (("start", (sx, sy)), ("goal", (gx, gy))):
            if not (0 <= x < width and 0 <= y < height):
                raise MapFormatError(p, f"{name} ({x}, {y}) is outside the {width} x {height} "
                                        "map", lineno)
        out.append(Scenario(bucket, fields[1].strip(), width, height, (sx, sy), (gx, gy),
                            optimal))
    return out
