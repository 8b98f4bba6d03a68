"""Unit declaration for criterion functions (docs/architecture.md contract: the engine reads ``fn.unit``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable[..., float])


def unit(u: str) -> Callable[[F], F]:
    """Declare the unit a criterion returns, e.g. ``@unit("dB")``; sets ``fn.unit = u``.

    Dimensionless criteria (damping ratio, probability, disk margin) declare ``"-"``, the spelling
    the project's run files use.

    Criteria whose unit follows the signal they read (peak of any signal) are not decorated and
    have no ``unit`` attribute; the engine then takes the run file's unit as given.
    """

    def deco(fn: F) -> F:
        fn.unit = u  # type: ignore[attr-defined]
        return fn

    return deco
