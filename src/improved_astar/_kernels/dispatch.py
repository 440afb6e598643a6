"""Calling one compiled kernel many times with arguments of the same types.

numba's dispatcher types every argument of every call to pick the compiled overload; with the
lattice kernel's three named tuples of arrays that is about 6 µs a call, and a lazy lattice
search calls its kernel once per round trip to the validity checker (hundreds per solve).
:func:`resolved` finds the overload once and returns its entry point, which skips that step.
Only for callers whose arguments keep their types (the same dtypes, dimensions and layouts):
the entry point does not check them.
"""

from __future__ import annotations

from numba import typeof


def resolved(kernel, args: tuple):
    """The compiled entry point of ``kernel`` (a ``numba`` dispatcher, compiled already) for
    arguments of the types of ``args``; ``kernel`` itself when there is none."""
    overload = getattr(kernel, "overloads", {}).get(tuple(typeof(a) for a in args))
    return getattr(overload, "entry_point", kernel)
