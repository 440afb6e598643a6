"""The base of every string option of the package (an enum whose members are their strings)
and the one check that turns a user's value into a member."""

from __future__ import annotations

from enum import Enum
from typing import TypeVar

from .errors import ParameterError

__all__ = ["Option", "choice"]

_O = TypeVar("_O", bound="Option")


class Option(str, Enum):
    """An option value that is also its string (``Method.ASTAR == "astar"``)."""

    def __str__(self) -> str:
        return self.value

    @classmethod
    def values(cls) -> tuple[str, ...]:
        """The accepted strings, in declaration order (what a CLI offers as choices)."""
        return tuple(m.value for m in cls)


def choice(kind: type[_O], value: object, name: str) -> _O:
    """``value`` (a member or its string) as a member of option ``kind``;
    :class:`~improved_astar.errors.ParameterError` naming ``name`` and the accepted values
    otherwise."""
    try:
        return kind(value)
    except (ValueError, TypeError):
        raise ParameterError(f"{name} must be one of {', '.join(map(repr, kind.values()))}; "
                             f"got {value!r}") from None
