"""Map-file readers: :func:`load_map` turns a MovingAI ``.map``, a ROS map_server YAML, a bare
image or a ``.npy`` array into a :class:`~improved_astar.maps.grid.GridMap`.

Images (map_server YAML + PGM/PNG, or a bare image) follow map_server: the image's bottom
row is ``y = 0`` and ``origin`` is the world pose of that lower-left corner, so world ``y``
grows upward. MovingAI text maps and ``.npy`` arrays are stored as written (row ``y`` of the
file is row ``y`` of the grid). Malformed files raise :class:`~improved_astar.errors.MapFormatError`
naming the file and line.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import MapFormatError
from .grid import GridMap

__all__ = ["load_map"]

_MOVINGAI_FREE = frozenset(".GS")
_MOVINGAI_BLOCKED = frozenset("@OTW")


def load_map(path: str | Path, *, unknown_is_obstacle: bool = True) -> GridMap:
    """Read an occupancy grid from disk, choosing the reader by extension.

    * ``.map``: MovingAI octile map (``.``/``G``/``S`` free; ``@``/``O``/``T``/``W`` blocked;
      LF or CRLF line endings).
    * ``.yaml``/``.yml``: ROS map_server metadata with its PGM/PNG image (``image``,
      ``resolution``, ``origin``, ``negate``, ``occupied_thresh``, ``free_thresh``, ``mode``).
    * ``.png``/``.pgm``/``.bmp``/...: a bare image read with map_server's defaults
      (``occupied_thresh`` 0.65, ``free_thresh`` 0.196, ``negate`` 0, trinary).
    * ``.npy``: a 2-D array indexed ``[y, x]``, nonzero = obstacle.

    Unknown cells (trinary mode, between the thresholds) are obstacles unless
    ``unknown_is_obstacle`` is False. Raises :class:`MapFormatError` naming the file (and the
    line, for text formats) on malformed input, ``FileNotFoundError`` if it does not exist.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"map file not found: {p}")
    suffix = p.suffix.lower()
    if suffix == ".map":
        return _read_movingai(p)
    if suffix in (".yaml", ".yml"):
        return _read_ros_yaml(p, unknown_is_obstacle)
    if suffix == ".npy":
        return _read_npy(p)
    if suffix in (".png", ".pgm", ".ppm", ".bmp", ".jpg", ".jpeg", ".tif", ".tiff"):
        occ = _image_occupancy(p, negate=False, occupied_thresh=0.65, free_thresh=0.196,
                               mode="trinary", unknown_is_obstacle=unknown_is_obstacle)
        return GridMap(occ, 1.0, (0.0, 0.0), p.stem)
    raise MapFormatError(p, f"unsupported map format '{p.suffix}' "
                            "(expected .map, .yaml, .png, .pgm or .npy)")


def _read_movingai(p: Path) -> GridMap:
    try:
        text = p.read_text(encoding="ascii")
    except UnicodeDecodeError as exc:
        raise MapFormatError(p, f"not an ASCII MovingAI map ({exc.reason})") from None
    lines = text.splitlines()  # handles LF and CRLF alike
    header: dict[str, str] = {}
    i = 0
    while i < len(lines):
        raw = lines[i].strip()
        i += 1
        if not raw:
            continue
        if raw.lower() == "map":
            break
        key, _, value = raw.partition(" ")
        if key.lower() not in ("type", "height", "width"):
            raise MapFormatError(p, f"unexpected header line '{raw}'", i)
        header[key.lower()] = value.strip()
    else:
        raise MapFormatError(p, "missing the 'map' line that ends the header", i or None)
    for key in ("type", "height", "width"):
        if key not in header:
            raise MapFormatError(p, f"header has no '{key}' line", i)
    if header["type"] != "octile":
        raise MapFormatError(p, f"map type '{header['type']}' is not supported (only 'octile')")
    try:
        height, width = int(header["height"]), int(header["width"])
    except ValueError:
        raise MapFormatError(p, "height and width must be integers") from None
    if height < 1 or width < 1:
        raise MapFormatError(p, f"height and width must be >= 1, got {height} x {width}")
    rows = lines[i:i + height]
    if len(rows) < height or any(not r.strip() for r in rows):
        raise MapFormatError(p, f"expected {height} map rows after the header, "
                                f"found {sum(1 for r in rows if r.strip())}", i + len(rows))
    occ = np.zeros((height, width), dtype=bool)
    for y, row in enumerate(rows):
        lineno = i + y + 1
        row = row.rstrip("\r")
        if len(row) != width:
            raise MapFormatError(p, f"row {y} has {len(row)} characters, expected {width}",
                                 lineno)
        bad = set(row) - _MOVINGAI_FREE - _MOVINGAI_BLOCKED
        if bad:
            raise MapFormatError(p, f"unknown terrain character(s) {sorted(bad)!r}", lineno)
        occ[y] = [c in _MOVINGAI_BLOCKED for c in row]
    extra = [j for j in range(i + height, len(lines)) if lines[j].strip()]
    if extra:
        raise MapFormatError(p, f"more than {height} map rows", extra[0] + 1)
    return GridMap(occ, 1.0, (0.0, 0.0), p.stem)


def _read_npy(p: Path) -> GridMap:
    try:
        arr = np.load(p, allow_pickle=False)
    except ValueError as exc:
        raise MapFormatError(p, f"not a readable .npy array ({exc})") from None
    if arr.ndim != 2 or arr.size == 0:
        raise MapFormatError(p, f"expected a non-empty 2-D array, got shape {arr.shape}")
    if not (np.issubdtype(arr.dtype, np.number) or arr.dtype == np.bool_):
        raise MapFormatError(p, f"expected a numeric or boolean array, got dtype {arr.dtype}")
    if np.issubdtype(arr.dtype, np.floating) and not np.all(np.isfinite(arr)):
        raise MapFormatError(p, "array contains NaN or infinite values")
    return GridMap(arr != 0, 1.0, (0.0, 0.0), p.stem)


def _read_ros_yaml(p: Path, unknown_is_obstacle: bool) -> GridMap:
    import yaml

    try:
        meta = yaml.safe_load(p.read_text())
    except yaml.YAMLError as exc:
        line = getattr(getattr(exc, "problem_mark", None), "line", None)
        raise MapFormatError(p, f"invalid YAML ({getattr(exc, 'problem', exc)})",
                             None if line is None else line + 1) from None
    if not isinstance(meta, dict):
        raise MapFormatError(p, "expected a YAML mapping with map_server keys")

    def key_line(key: str) -> int | None:
        for n, text in enumerate(p.read_text().splitlines(), 1):
            if text.lstrip().startswith(f"{key}:"):
                return n
        return None

    def need(key: str):
        if key not in meta:
            raise MapFormatError(p, f"missing required key '{key}'")
        return meta[key]

    def number(key: str, default=None) -> float:
        value = meta.get(key, default) if default is not None else need(key)
        try:
            out = float(value)
        except (TypeError, ValueError):
            raise MapFormatError(p, f"'{key}' must be a number, got {value!r}",
                                 key_line(key)) from None
        if not math.isfinite(out):
            raise MapFormatError(p, f"'{key}' must be finite, got {value!r}", key_line(key))
        return out

    image = need("image")
    resolution = number("resolution")
    if resolution <= 0:
        raise MapFormatError(p, f"'resolution' must be > 0, got {resolution}",
                             key_line("resolution"))
    origin = need("origin")
    if not (isinstance(origin, list) and len(origin) >= 2):
        raise MapFormatError(p, f"'origin' must be [x, y, yaw], got {origin!r}", key_line("origin"))
    try:
        ox, oy = float(origin[0]), float(origin[1])
        yaw = float(origin[2]) if len(origin) > 2 else 0.0
    except (TypeError, ValueError):
        raise MapFormatError(p, f"'origin' must hold numbers, got {origin!r}",
                             key_line("origin")) from None
    if not all(math.isfinite(v) for v in (ox, oy, yaw)):
        raise MapFormatError(p, f"'origin' must be finite, got {origin!r}", key_line("origin"))
    if abs(yaw) > 1e-9:
        raise MapFormatError(p, "rotated map origins (yaw != 0) are not supported",
                             key_line("origin"))
    occ_t = number("occupied_thresh", 0.65)
    free_t = number("free_thresh", 0.196)
    if not (0.0 <= free_t <= occ_t <= 1.0):
        raise MapFormatError(p, f"need 0 <= free_thresh ({free_t}) <= occupied_thresh ({occ_t})"
                                " <= 1", key_line("free_thresh"))
    negate = meta.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise MapFormatError(p, f"'negate' must be 0 or 1, got {negate!r}", key_line("negate"))
    mode = str(meta.get("mode", "trinary"))
    if mode not in ("trinary", "scale", "raw"):
        raise MapFormatError(p, f"'mode' must be trinary, scale or raw, got {mode!r}",
                             key_line("mode"))
    image_path = Path(str(image))
    if not image_path.is_absolute():
        image_path = p.parent / image_path
    if not image_path.is_file():
        raise MapFormatError(p, f"image file '{image}' not found", key_line("image"))
    occ = _image_occupancy(image_path, negate=bool(negate), occupied_thresh=occ_t,
                           free_thresh=free_t, mode=mode, unknown_is_obstacle=unknown_is_obstacle)
    return GridMap(occ, resolution, (ox, oy), p.stem)


def _image_occupancy(path: Path, *, negate: bool, occupied_thresh: float, free_thresh: float,
                     mode: str, unknown_is_obstacle: bool) -> np.ndarray:
    """map_server's image semantics -> boolean occupancy with row 0 = bottom image row."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            im.load()
            bands = im.getbands()
            if mode == "raw" or bands in (("L",), ("P",), ("1",), ("I",), ("I;16",)):
                pixels = np.asarray(im.convert("L") if bands != ("I",) else im, dtype=float)
            else:
                # map_server averages the colour channels; alpha is ignored here
                rgb = np.asarray(im.convert("RGB"), dtype=float)
                pixels = rgb.mean(axis=2)
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        raise MapFormatError(path, f"cannot read image ({exc})") from None
    if pixels.ndim != 2 or pixels.size == 0:
        raise MapFormatError(path, "image is empty")
    if mode == "raw":
        # raw pixels are occupancy percentages (0..100); anything above 100 is unknown
        occ = (pixels <= 100) & (pixels / 100.0 > occupied_thresh)
        unknown = pixels > 100
    else:
        prob = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
        occ = prob > occupied_thresh
        unknown = ~occ & ~(prob < free_thresh)
    if unknown_is_obstacle:
        occ = occ | unknown
    return np.ascontiguousarray(occ[::-1])  # map_server: bottom image row is y = 0
