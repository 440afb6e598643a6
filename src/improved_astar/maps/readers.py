"""Map-file readers: :func:`load_map` turns a MovingAI ``.map``, a ROS map_server YAML, a bare
image or a ``.npy`` array into a :class:`~improved_astar.maps.grid.GridMap`.

Images (map_server YAML + PGM/PNG, or a bare image) follow map_server: the image's bottom
row is ``y = 0`` and ``origin`` is the world pose of that lower-left corner, so world ``y``
grows upward. MovingAI text maps and ``.npy`` arrays are stored as written (row ``y`` of the
file is row ``y`` of the grid).

Every reader checks what a file declares (its size, its types) against the file itself and
against the limits below before it allocates anything; a file that fails raises
:class:`~improved_astar.errors.MapFormatError` naming it (and the line, for text formats).

How a pixel becomes a cell, per PIL mode (the rules of nav2's map_server up to Humble, which
are ROS 1's: a pixel's shade is the mean of its colour channels, ``value / maxval``)
    ``L`` (8-bit grey), ``1`` (bilevel) and ``P`` (palette, through its RGB colours)
        the grey value / 255 (a palette colour: its channel mean);
    ``I;16`` (16-bit PNG, TIFF) and ``I`` (PGM with ``maxval`` > 255, which PIL scales to
    0-65535, 16-bit PNG, TIFF)
        the value / 65535 (a TIFF ``I``: / 2^bits - 1);
    ``RGB``
        the mean of R, G, B / 255;
    ``LA``, ``RGBA``, ``PA`` and images with a transparent colour (``tRNS``)
        ``trinary``: the mean of R, G, B and alpha (map_server averages alpha in);
        ``scale``: a pixel that is not opaque is unknown, else the mean of R, G, B;
        ``raw``: the mean of R, G, B.
    Other modes (``F``, ``CMYK``, ``YCbCr``, ``LAB``, ``HSV``, signed ``I;16S``, ...) are refused.
Then ``p = 1 - shade`` (``negate: 1``: ``p = shade``) is occupied if ``p > occupied_thresh``,
free if ``p < free_thresh``, else unknown (``trinary``) or a cost ``rint(100 (p - free) /
(occupied - free))`` (``scale``: :attr:`GridMap.cost`; the cell stays unknown in
``occupancy``); ``raw`` reads ``round(255 shade)`` as the occupancy in percent (above 100:
unknown).
"""

from __future__ import annotations

import functools
import math
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import MapFormatError, ParameterError
from ._files import read_bytes, regular_file_size
from .grid import GridMap

__all__ = ["IMAGE_MODES", "MAX_CELLS", "MAX_YAML_BYTES", "YAML_KEYS", "load_map"]

#: The largest map any reader accepts, in cells (8192 x 8192; a PGM of this size is 64 MiB).
#: Declared sizes are checked against it before anything is allocated.
MAX_CELLS = 1 << 26
#: The largest map_server YAML accepted (real ones are a few hundred bytes).
MAX_YAML_BYTES = 1 << 16
#: The PIL image modes read (see the module documentation for how each becomes a cell).
IMAGE_MODES = ("1", "L", "LA", "P", "PA", "RGB", "RGBA", "I;16", "I;16L", "I;16B", "I;16N", "I")
#: The map_server YAML keys read, with their types; other keys are ignored, as map_server does.
YAML_KEYS = {
    "image": "string, the image file (relative to the YAML's folder unless absolute)",
    "resolution": "number > 0, metres per cell",
    "origin": "[x, y] or [x, y, yaw], numbers (metres, radians)",
    "negate": "0, 1, true or false (default 0)",
    "occupied_thresh": "number in [0, 1] (default 0.65)",
    "free_thresh": "number in [0, 1], <= occupied_thresh (default 0.196)",
    "mode": "trinary, scale or raw (default trinary)",
}

_MOVINGAI_FREE = b".GS"
_MOVINGAI_BLOCKED = b"@OTW"
# a text map: rows of ``width`` characters and a line end (CRLF at most 2), and its header
_MAX_TEXT_MAP_BYTES = 3 * MAX_CELLS + (1 << 16)
_MAX_HEADER_LINES = 64
_IMAGE_SUFFIXES = (".png", ".pgm", ".ppm", ".pbm", ".bmp", ".gif", ".jpg", ".jpeg", ".tif",
                   ".tiff")
# what PIL may decode (no plugin that runs external programs, such as EPS)
_IMAGE_FORMATS = ("PNG", "PPM", "BMP", "GIF", "JPEG", "TIFF")
# the least bytes a netpbm file holds for its declared pixels (1 byte a sample, 1 bit in P4)
_NETPBM_CHANNELS = {b"P1": 1, b"P2": 1, b"P3": 3, b"P5": 1, b"P6": 3}
_BAND_CELLS = 1 << 20  # images are converted in bands of rows of about this many cells


def load_map(path: str | Path, *, unknown_is_obstacle: bool = True) -> GridMap:
    """Read an occupancy grid from disk, choosing the reader by extension.

    * ``.map``: MovingAI octile map (``.``/``G``/``S`` free; ``@``/``O``/``T``/``W`` blocked;
      LF or CRLF line endings).
    * ``.yaml``/``.yml``: ROS map_server metadata (:data:`YAML_KEYS`) with its image.
    * ``.png``/``.pgm``/``.ppm``/``.pbm``/``.bmp``/``.gif``/``.jpg``/``.tif``: a bare image
      read with map_server's defaults (``occupied_thresh`` 0.65, ``free_thresh`` 0.196,
      ``negate`` 0, trinary).
    * ``.npy``: a 2-D boolean, integer or float array indexed ``[y, x]``, nonzero = obstacle.

    Image maps keep map_server's value per cell in :attr:`GridMap.cost`. Unknown cells
    (trinary mode between the thresholds, scale mode's costs and transparent pixels, raw
    values above 100) are obstacles unless ``unknown_is_obstacle`` is False. No map may have
    more than :data:`MAX_CELLS` cells.

    Raises
    ------
    FileNotFoundError
        Nothing is at ``path``.
    MapFormatError
        Anything else: not a regular file (a directory, a named pipe), unreadable, malformed,
        too large; the message names the file (and the line, for text formats).
    """
    p = Path(path)
    regular_file_size(p, "map file")
    suffix = p.suffix.lower()
    if suffix == ".map":
        return _read_movingai(p)
    if suffix in (".yaml", ".yml"):
        return _read_ros_yaml(p, unknown_is_obstacle)
    if suffix == ".npy":
        return _read_npy(p)
    if suffix in _IMAGE_SUFFIXES:
        occ, cost = _image_map(p, _Rules(), unknown_is_obstacle)
        return _grid(p, occ, 1.0, (0.0, 0.0), 0.0, cost)
    raise MapFormatError(p, f"unsupported map format '{_clip(p.suffix)}' "
                            "(expected .map, .yaml, .png, .pgm or .npy)")


def _grid(p: Path, occ, resolution, origin, yaw=0.0, cost=None, line=None) -> GridMap:
    try:
        return GridMap(occ, resolution, origin, p.stem, yaw, cost)
    except ParameterError as exc:  # the file's values (a resolution that overflows, ...)
        raise MapFormatError(p, str(exc), line) from None


def _clip(text: str, n: int = 60) -> str:
    """``text`` shortened for a one-line message."""
    return text if len(text) <= n else text[:n] + "..."


def _cells_limit(p: Path, width: int, height: int, what: str = "declares") -> None:
    if width * height > MAX_CELLS:
        raise MapFormatError(p, f"{what} {width} x {height} = {width * height:,} cells, more "
                                f"than the limit of {MAX_CELLS:,} cells")


# -- MovingAI ---------------------------------------------------------------------------------
def _read_movingai(p: Path) -> GridMap:
    data = read_bytes(p, _MAX_TEXT_MAP_BYTES, "MovingAI map")
    raw = np.frombuffer(data, np.uint8)
    if raw.size and raw.max() >= 128:
        at = int(np.argmax(raw >= 128))
        raise MapFormatError(p, f"not an ASCII MovingAI map (byte 0x{raw[at]:02x} at offset {at})")
    if b"\r" in data:  # CRLF (or CR) line ends
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    if not data.endswith(b"\n"):
        data += b"\n"
    header: dict[str, str] = {}
    pos = lineno = 0
    while True:
        if pos >= len(data) or lineno >= _MAX_HEADER_LINES:
            where = "" if pos >= len(data) else f" in the first {_MAX_HEADER_LINES} lines"
            raise MapFormatError(p, f"missing the 'map' line that ends the header{where}",
                                 lineno or None)
        end = data.index(b"\n", pos)
        text = data[pos:end].decode("ascii").strip()
        pos, lineno = end + 1, lineno + 1
        if not text:
            continue
        if text.lower() == "map":
            break
        key, _, value = text.partition(" ")
        if key.lower() not in ("type", "height", "width"):
            raise MapFormatError(p, f"unexpected header line '{_clip(text)}'", lineno)
        header[key.lower()] = value.strip()
    for key in ("type", "height", "width"):
        if key not in header:
            raise MapFormatError(p, f"header has no '{key}' line", lineno)
    if header["type"] != "octile":
        raise MapFormatError(p, f"map type '{_clip(header['type'])}' is not supported "
                                "(only 'octile')")
    try:
        height, width = int(header["height"]), int(header["width"])
    except ValueError:
        raise MapFormatError(p, "height and width must be integers") from None
    if height < 1 or width < 1:
        raise MapFormatError(p, f"height and width must be >= 1, got {height} x {width}")
    _cells_limit(p, width, height, "header declares")
    # the rows are a view of the file's bytes: nothing is allocated for what it declares
    body = np.frombuffer(data, np.uint8, offset=pos)
    stride = width + 1
    full = min(height, body.size // stride)
    rows = body[:full * stride].reshape(full, stride)
    broken = np.flatnonzero((rows[:, width] != 10) | (rows[:, :width] == 10).any(axis=1))
    first = int(broken[0]) if len(broken) else full
    if first < height:  # row `first` is not `width` characters and a line end
        start = pos + first * stride
        end = data.find(b"\n", start)
        line = data[start:end if end >= 0 else len(data)]
        if not line.strip():
            raise MapFormatError(p, f"expected {height} map rows after the header, found "
                                    f"{first}", lineno + first + 1)
        raise MapFormatError(p, f"row {first} has {len(line)} characters, expected {width}",
                             lineno + first + 1)
    chars = rows[:, :width]
    known = np.zeros(256, bool)
    known[list(_MOVINGAI_FREE + _MOVINGAI_BLOCKED)] = True
    bad_rows = np.flatnonzero(~known[chars].all(axis=1))
    if len(bad_rows):
        y = int(bad_rows[0])
        bad = sorted({chr(c) for c in chars[y].tolist()} - set(
            (_MOVINGAI_FREE + _MOVINGAI_BLOCKED).decode()))
        raise MapFormatError(p, f"unknown terrain character(s) {bad!r}", lineno + y + 1)
    rest = body[height * stride:]
    extra = np.flatnonzero(~np.isin(rest, np.frombuffer(b" \t\n\x0b\x0c", np.uint8)))
    if len(extra):
        after = int(np.count_nonzero(rest[:extra[0]] == 10))
        raise MapFormatError(p, f"more than {height} map rows", lineno + height + after + 1)
    blocked = np.zeros(256, bool)
    blocked[list(_MOVINGAI_BLOCKED)] = True
    return _grid(p, blocked[chars], 1.0, (0.0, 0.0))


# -- .npy -------------------------------------------------------------------------------------
def _read_npy(p: Path) -> GridMap:
    from numpy.lib import format as npy

    size = regular_file_size(p, "map file")
    try:
        with open(p, "rb") as fh:
            version = npy.read_magic(fh)
            if version == (1, 0):
                shape, fortran, dtype = npy.read_array_header_1_0(fh)
            elif version == (2, 0):
                shape, fortran, dtype = npy.read_array_header_2_0(fh)
            else:
                shape = None
            offset = fh.tell()
    except OSError as exc:
        raise MapFormatError(p, f"cannot read the file ({exc.strerror or exc})") from None
    except Exception as exc:  # noqa: BLE001 - numpy parsing an untrusted header: any failure
        # (an empty file, a bad magic, a header that is not a dict literal: ValueError,
        # SyntaxError, tokenize's TokenError, ...)
        raise MapFormatError(p, f"not a readable .npy array ({_failure(exc)})") from None
    if shape is None:
        raise MapFormatError(p, f".npy format version {version[0]}.{version[1]} is not "
                                "supported (1.0 or 2.0; 3.0 is only for structured arrays)")
    if len(shape) != 2 or min(shape) < 1:
        raise MapFormatError(p, f"expected a non-empty 2-D array, got shape {shape}")
    if dtype.kind not in "biuf" or dtype.fields is not None or dtype.shape:
        raise MapFormatError(p, f"expected a boolean, integer or float array, got dtype {dtype}")
    height, width = shape
    _cells_limit(p, width, height, "header declares")
    need = height * width * dtype.itemsize
    have = size - offset
    if have != need:
        raise MapFormatError(p, f"header declares a {height} x {width} {dtype} array ({need:,} "
                                f"bytes of data) but the file holds {have:,}")
    try:
        with open(p, "rb") as fh:
            fh.seek(offset)
            data = fh.read(need)
    except OSError as exc:
        raise MapFormatError(p, f"cannot read the file ({exc.strerror or exc})") from None
    if len(data) != need:
        raise MapFormatError(p, "the file changed while it was read")
    arr = np.frombuffer(data, dtype).reshape(shape, order="F" if fortran else "C")
    if dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise MapFormatError(p, "array contains NaN or infinite values")
    return _grid(p, arr != 0, 1.0, (0.0, 0.0))


# -- map_server YAML --------------------------------------------------------------------------
@functools.cache
def _yaml_loader():
    """PyYAML's safe loader, refusing aliases: an alias (``*a``) shares what its anchor built,
    and a few nested ones (the "billion laughs") expand without bound when used."""
    import yaml

    class MapYAMLLoader(yaml.SafeLoader):
        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                raise yaml.composer.ComposerError(
                    None, None, "aliases (*name) are not accepted in a map YAML",
                    self.peek_event().start_mark)
            return super().compose_node(parent, index)

    return MapYAMLLoader


def _parse_yaml(p: Path, data: bytes):
    import yaml

    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MapFormatError(p, f"not a UTF-8 text file (byte 0x{data[exc.start]:02x} at "
                                f"offset {exc.start})") from None
    try:
        return yaml.load(text, Loader=_yaml_loader()), text
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = None if mark is None else mark.line + 1
        # the problem alone: str(exc) spreads the context over several lines
        problem = getattr(exc, "problem", None) or getattr(exc, "reason", None) or str(exc)
        raise MapFormatError(p, f"invalid YAML ({_clip(' '.join(str(problem).split()), 120)})",
                             line) from None
    except RecursionError:
        raise MapFormatError(p, "invalid YAML (nested too deeply)") from None
    except (ValueError, OverflowError, TypeError) as exc:  # PyYAML's int(), date() on odd scalars
        raise MapFormatError(p, f"invalid YAML ({_clip(str(exc), 120)})") from None


@dataclass(frozen=True)
class _Rules:
    """How map_server reads the image: its YAML's ``mode``, ``negate`` and thresholds."""

    mode: str = "trinary"
    negate: bool = False
    occupied_thresh: float = 0.65
    free_thresh: float = 0.196


def _read_ros_yaml(p: Path, unknown_is_obstacle: bool) -> GridMap:
    meta, text = _parse_yaml(p, read_bytes(p, MAX_YAML_BYTES, "map YAML"))
    if not isinstance(meta, dict):
        raise MapFormatError(p, "expected a YAML mapping with map_server keys")

    def key_line(key: str) -> int | None:
        pattern = re.compile(rf"^\s*['\"]?{key}['\"]?\s*:")
        return next((n for n, t in enumerate(text.splitlines(), 1) if pattern.match(t)), None)

    def fail(key: str, problem: str):
        return MapFormatError(p, f"'{key}' {problem}", key_line(key))

    def need(key: str):
        if key not in meta:
            raise MapFormatError(p, f"missing required key '{key}'")
        return meta[key]

    def real(key: str, value, what: str = "a number") -> float:
        # a quoted number is a number, as yaml-cpp reads it (and PyYAML reads 1e-2 as a string)
        if isinstance(value, bool) or not isinstance(value, int | float | str):
            raise fail(key, f"must be {what}, got {_clip(repr(value))}")
        try:
            out = float(value)
        except (ValueError, OverflowError):
            raise fail(key, f"must be {what}, got {_clip(repr(value))}") from None
        if not math.isfinite(out):
            raise fail(key, f"must be finite, got {_clip(repr(value))}")
        return out

    image = need("image")
    if not isinstance(image, str) or not image.strip():
        raise fail("image", f"must be a non-empty string (the image file), got "
                            f"{_clip(repr(image))}")
    resolution = real("resolution", need("resolution"))
    if resolution <= 0:
        raise fail("resolution", f"must be > 0, got {resolution:g}")
    origin = need("origin")
    if not (isinstance(origin, list) and len(origin) in (2, 3)):
        raise fail("origin", f"must be [x, y, yaw], got {_clip(repr(origin))}")
    ox, oy, yaw = (real("origin", v, "[x, y, yaw] of numbers") for v in [*origin, 0.0][:3])
    occ_t = real("occupied_thresh", meta.get("occupied_thresh", _Rules.occupied_thresh))
    free_t = real("free_thresh", meta.get("free_thresh", _Rules.free_thresh))
    if not (0.0 <= free_t <= occ_t <= 1.0):
        raise fail("free_thresh", f"and 'occupied_thresh' need 0 <= free_thresh ({free_t:g}) "
                                  f"<= occupied_thresh ({occ_t:g}) <= 1")
    negate = meta.get("negate", 0)
    if not (isinstance(negate, int | float) and negate in (0, 1)):
        raise fail("negate", f"must be 0 or 1, got {_clip(repr(negate))}")
    mode = meta.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):  # a str only: 1 == True would not pass either
        raise fail("mode", f"must be trinary, scale or raw, got {_clip(repr(mode))}")
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = p.parent / image_path
    rules = _Rules(str(mode), bool(negate), occ_t, free_t)
    occ, cost = _image_map(image_path, rules, unknown_is_obstacle, owner=p,
                           line=key_line("image"))
    return _grid(p, occ, resolution, (ox, oy), yaw, cost, key_line("origin"))


# -- images -----------------------------------------------------------------------------------
def _image_map(path: Path, rules: _Rules, unknown_is_obstacle: bool, *,
               owner: Path | None = None, line: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """map_server's reading of the image at ``path``: boolean occupancy and the ``int8`` cost
    (-1 unknown, 0-100), both with row 0 = the bottom image row. ``owner`` (the YAML naming
    the image, at ``line``) is named when the image is missing or not a file."""
    from PIL import Image

    size = regular_file_size(path, "image", owner=owner, line=line)
    with warnings.catch_warnings():
        # Nothing on stderr: PIL's warnings on odd metadata are of no use here, and the one
        # it gives between its own size limit and twice it is an error (ours is lower).
        warnings.simplefilter("ignore")
        warnings.simplefilter("error", Image.DecompressionBombWarning)
        try:
            im = Image.open(path, formats=_IMAGE_FORMATS)
        except (Image.DecompressionBombError, Image.DecompressionBombWarning):
            raise MapFormatError(path, f"image declares more than the limit of {MAX_CELLS:,} "
                                       "cells") from None
        except Exception as exc:  # noqa: BLE001 - PIL parsing untrusted bytes: any failure
            raise MapFormatError(path, f"cannot read image ({_failure(exc)})") from None
        with im:
            return _decode(path, im, size, rules, unknown_is_obstacle)


def _decode(path: Path, im, size: int, rules: _Rules,
            unknown_is_obstacle: bool) -> tuple[np.ndarray, np.ndarray]:
    """The checks on what the opened image ``im`` declares, then its pixels band by band."""
    width, height = im.size
    if width < 1 or height < 1:
        raise MapFormatError(path, f"image is empty ({width} x {height})")
    _cells_limit(path, width, height, "image declares")
    _check_netpbm_size(path, im, size)
    if im.mode not in IMAGE_MODES:
        raise MapFormatError(path, f"image mode '{im.mode}' is not supported (accepted: "
                                   f"{', '.join(IMAGE_MODES)})")
    maxval = _maxval(path, im)
    occupied = np.empty((height, width), bool)
    cost = np.empty((height, width), np.int8)
    band = max(1, _BAND_CELLS // width)
    for y0 in range(0, height, band):
        y1 = min(height, y0 + band)
        try:
            pixels = np.asarray(_channels(im.crop((0, y0, width, y1))))
        except Exception as exc:  # noqa: BLE001 - a decoder failing on a truncated file
            raise MapFormatError(path, f"cannot read image ({_failure(exc)})") from None
        total, channels, alpha = _shades(pixels, rules.mode)
        if total.size and (total.min() < 0 or total.max() > channels * maxval):
            raise MapFormatError(path, f"pixel values outside 0-{maxval} (the image's "
                                       "bit depth)")
        occ, unknown, c = _classify(total / float(channels * maxval), alpha, rules)
        # map_server: the bottom image row is y = 0
        occupied[height - y1:height - y0] = (occ | (unknown & unknown_is_obstacle))[::-1]
        cost[height - y1:height - y0] = c[::-1]
    return occupied, cost


def _failure(exc: Exception) -> str:
    """A third-party parser's exception, for a one-line message."""
    return _clip(f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__, 120)


def _check_netpbm_size(path: Path, im, size: int) -> None:
    """A netpbm header declares its pixels before any compression: the file must hold at
    least a byte a sample (a bit a pixel in P4), or it is refused before decoding."""
    if im.format != "PPM":
        return
    try:
        with open(path, "rb") as fh:
            magic = fh.read(2)
    except OSError as exc:
        raise MapFormatError(path, f"cannot read image ({exc.strerror or exc})") from None
    width, height = im.size
    least = (-(-width // 8) * height if magic == b"P4"
             else width * height * _NETPBM_CHANNELS.get(magic, 1))
    if size < least:
        raise MapFormatError(path, f"header declares {width} x {height} pixels, at least "
                                   f"{least:,} bytes, but the file has {size:,}")


def _maxval(path: Path, im) -> int:
    """The white of the image's samples: 255, 65535 for 16 bits (PIL scales a PGM's maxval
    to it), 2^bits - 1 for a TIFF's unsigned ``I``."""
    if not im.mode.startswith("I"):
        return 255
    if im.mode == "I" and im.format == "TIFF":
        bits = im.tag_v2.get(258, (32,))
        fmt = im.tag_v2.get(339, (1,))
        bits, fmt = (v[0] if isinstance(v, tuple) else v for v in (bits, fmt))
        if fmt != 1:  # SampleFormat 1: unsigned; what white a signed sample has is unclear
            raise MapFormatError(path, "signed TIFF samples are not supported (save the map "
                                       "as 8- or 16-bit unsigned grey)")
        return (1 << int(bits)) - 1
    return 65535


def _channels(band):
    """A band of the image in a mode whose channels map_server averages: a palette as its
    colours, a transparent colour (``tRNS``) as an alpha channel, bilevel as grey."""
    if band.mode == "1":
        return band.convert("L")
    if band.mode in ("P", "PA") or (band.mode in ("L", "RGB") and "transparency" in band.info):
        transparent = (band.mode == "PA" or "transparency" in band.info
                       or (band.palette is not None and "A" in band.palette.mode))
        return band.convert("RGBA" if transparent else "RGB")
    return band


def _shades(a: np.ndarray, mode: str) -> tuple[np.ndarray, int, np.ndarray | None]:
    """For a band's pixels ``(rows, width[, channels])``: the sum of the channels map_server
    averages (int64), how many they are, and the alpha channel where ``scale`` mode marks
    non-opaque pixels unknown."""
    if a.ndim == 2:  # grey: R = G = B
        return a.astype(np.int64), 1, None
    a = a.astype(np.int64)
    colour = a[..., 0] if a.shape[2] == 2 else a[..., :3].sum(axis=2)
    n = 1 if a.shape[2] == 2 else 3
    if a.shape[2] in (2, 4):
        alpha = a[..., -1]
        if mode == "trinary":  # R, G, B and alpha averaged (grey counts as three channels)
            return (3 * colour if n == 1 else colour) + alpha, 4, None
        return colour, n, alpha if mode == "scale" else None
    return colour, n, None


def _classify(shade: np.ndarray, alpha: np.ndarray | None,
              rules: _Rules) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """map_server's rules on shades in [0, 1]: (occupied, unknown, cost) arrays."""
    if rules.mode == "raw":
        value = np.floor(shade * 255.0 + 0.5)  # std::round of a value >= 0
        known = value <= 100
        occupied = known & (value / 100.0 > rules.occupied_thresh)
        return occupied, ~known, np.where(known, value, -1).astype(np.int8)
    p = shade if rules.negate else 1.0 - shade
    occupied = p > rules.occupied_thresh
    free = p < rules.free_thresh
    unknown = ~(occupied | free)
    cost = np.where(occupied, 100, np.where(free, 0, -1)).astype(np.int8)
    if rules.mode == "scale":
        span = rules.occupied_thresh - rules.free_thresh
        ratio = (p[unknown] - rules.free_thresh) / span if span > 0 else 0.0
        cost[unknown] = np.rint(100.0 * ratio)
        if alpha is not None:
            clear = alpha < 255
            occupied &= ~clear
            unknown |= clear
            cost[clear] = -1
    return occupied, unknown, cost
