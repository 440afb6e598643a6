"""Bytes of hostile files, built on the fly: headers that declare more than the file holds."""

from __future__ import annotations

import io
import struct
import zlib

import numpy as np


def npy_bytes(shape: tuple[int, ...], descr: str = "|b1", data: bytes = b"") -> bytes:
    """A ``.npy`` file: a version 1.0 header declaring ``shape`` and ``descr``, then ``data``."""
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": descr, "fortran_order": False,
                                               "shape": shape})
    return buf.getvalue() + data


def png_bytes(width: int, height: int, data: bytes = b"\0" * 64) -> bytes:
    """A grey 8-bit PNG whose header declares ``width x height`` over the pixels ``data``."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (struct.pack(">I", len(body)) + kind + body
                + struct.pack(">I", zlib.crc32(kind + body)))

    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(data))
            + chunk(b"IEND", b""))
