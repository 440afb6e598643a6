"""Opening map files safely: a path must name a regular file (a directory, a named pipe or a
device is refused before anything opens it, so nothing blocks), and reads are bounded."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import MapFormatError

__all__ = ["read_bytes", "regular_file_size"]

_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a named pipe"),
          (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"))


def regular_file_size(path: Path, what: str, *, owner: Path | None = None,
                      line: int | None = None) -> int:
    """The size in bytes of ``path``, which must be a regular file (symbolic links followed).

    ``FileNotFoundError`` when nothing is there; :class:`MapFormatError` for anything else
    that is wrong (not a regular file, a name too long, no permission), naming ``owner`` (the
    file that refers to ``path``, at ``line``) when given, else ``path``.
    """
    def fail(problem: str):
        if owner is None:
            return MapFormatError(path, f"{what} {problem}")
        return MapFormatError(owner, f"{what} '{path}' {problem}", line)

    try:
        st = os.stat(path)
    except FileNotFoundError:
        if owner is None:
            raise FileNotFoundError(f"{what} not found: {path}") from None
        raise fail("not found") from None
    except (OSError, ValueError) as exc:  # ENAMETOOLONG, EACCES, ELOOP, ENOTDIR; NUL bytes
        raise fail(f"cannot be opened ({getattr(exc, 'strerror', None) or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        kind = next((name for test, name in _KINDS if test(st.st_mode)), "not a regular file")
        raise fail(f"is {kind}, not a file")
    return st.st_size


def read_bytes(path: Path, limit: int, what: str) -> bytes:
    """The whole of ``path`` (a regular file of at most ``limit`` bytes), else
    :class:`MapFormatError` naming it and the limit."""
    size = regular_file_size(path, what)
    if size > limit:
        raise MapFormatError(path, f"{what} is {size:,} bytes, more than the {limit:,} a "
                                   "readable one can have")
    try:
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise MapFormatError(path, f"cannot read the {what} ({exc.strerror or exc})") from None
    if len(data) > limit:  # it grew since the check
        raise MapFormatError(path, f"{what} is more than {limit:,} bytes")
    return data
