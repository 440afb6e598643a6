"""Calling one compiled kernel many times with arguments of the same types.

numba's dispatcher fingerprints every argument of every call to pick the compiled overload;
with the lattice kernel's three named tuples of arrays that is about 6 µs a call, and a
lattice search run in chunks (the OMPL planner polls its termination condition between them)
calls its kernel once per chunk. :func:`resolved` returns the compiled entry point, which
skips that step. Only for
callers whose arguments keep their types (the same dtypes, dimensions and layouts): the entry
point does not check them.
"""

from __future__ import annotations


def resolved(kernel):
    """The compiled entry point of ``kernel`` (a numba dispatcher), called just now: when it
    has one compiled overload, that is the one those arguments took; else ``kernel``."""
    signatures = getattr(kernel, "signatures", ())
    if len(signatures) != 1:
        return kernel
    return getattr(kernel.overloads[signatures[0]], "entry_point", kernel)
