"""The declaration of an analysis, beside its function: its form, its cost class and the tunables it takes.

An analysis function declares itself with :func:`analysis`::

    @analysis(batched=True, cost="expensive", tunables=models.laws.flare.PARAMETERS)
    def landings(points, cases, **args): ...

``batched``: the function takes the batched form ``f(points, cases, **args) -> list`` (one result, or one
exception, per aligned (point, case) pair; :mod:`mops.core.batching`), else the one-pair form
``f(tunables, case, **args)``. ``cost``: its cost class (``"cheap"`` runs in-process, ``"expensive"`` goes
out in parallel batches); None leaves it to the run file. ``tunables``: the names it takes, or the
parameter table of the law it drives (objects with ``name`` and optionally ``lower``, ``upper``, ``unit``,
read without importing the table's package); the engine passes it only those (and a run file's set-up
tunables are checked against the declared ranges and units when it loads). Undeclared (None): it takes
every tunable. A function without the decorator has the default declaration (one-pair, every tunable).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

__all__ = ["TunableDeclaration", "AnalysisDeclaration", "analysis", "declaration_of"]

F = TypeVar("F", bound=Callable[..., Any])
COST_CLASSES = ("cheap", "expensive")
_ATTRIBUTE = "mops_analysis"  # where the declaration sits on the function


@dataclass(frozen=True)
class TunableDeclaration:
    """One tunable an analysis takes, as its law's parameter table states it.

    ``lower``/``upper`` bound the values the law accepts (in ``unit``); None: not stated (an infinite
    bound of a table reads as None).
    """

    name: str
    lower: float | None = None
    upper: float | None = None
    unit: str | None = None


@dataclass(frozen=True)
class AnalysisDeclaration:
    """What an analysis function declares: its form, cost class and tunables (None: every tunable)."""

    batched: bool = False
    cost: str | None = None
    tunables: tuple[TunableDeclaration, ...] | None = None
    _names: frozenset[str] | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.cost is not None and self.cost not in COST_CLASSES:
            raise ValueError(f"analysis cost {self.cost!r}: one of {', '.join(COST_CLASSES)} (or None)")
        if self.tunables is not None:
            names = [t.name for t in self.tunables]
            twice = sorted({n for n in names if names.count(n) > 1})
            if twice:
                raise ValueError(f"analysis tunables declared twice: {', '.join(twice)}")
            object.__setattr__(self, "_names", frozenset(names))

    def takes(self, name: str) -> bool:
        """Whether the analysis takes the tunable ``name`` (every name when its tunables are undeclared)."""
        return self._names is None or name in self._names

    def select(self, values: Mapping[str, float]) -> dict[str, float]:
        """The entries of ``values`` (tunable name -> physical value) the analysis takes, in their order."""
        if self._names is None:
            return dict(values)
        return {k: v for k, v in values.items() if k in self._names}


def _bound(value: Any) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _tunable(entry: str | object) -> TunableDeclaration:
    """A declaration from a name or from a table row (``name`` and optional ``lower``/``upper``/``unit``)."""
    if isinstance(entry, str):
        return TunableDeclaration(entry)
    name = getattr(entry, "name", None)
    if not isinstance(name, str):
        raise TypeError(f"analysis tunables: {entry!r} is neither a name nor a parameter with a name")
    unit = getattr(entry, "unit", None)
    return TunableDeclaration(name, _bound(getattr(entry, "lower", None)), _bound(getattr(entry, "upper", None)),
                              None if unit is None else str(unit))


def analysis(*, batched: bool = False, cost: str | None = None,
             tunables: Iterable[str] | Iterable[object] | None = None) -> Callable[[F], F]:
    """Declare an analysis function (see the module text); returns the function unchanged but declared.

    Parameters
    ----------
    batched : bool
        The function takes the batched form ``f(points, cases, **args) -> list``.
    cost : {"cheap", "expensive"} or None
        Its cost class; None leaves it to the run file (whose default is ``"cheap"``).
    tunables : iterable of str, iterable of parameter objects, or None
        The tunables it takes: names, or a law's parameter table (rows with ``name`` and optional
        ``lower``, ``upper`` and ``unit``). None: every tunable.

    Returns
    -------
    callable
        The decorator.
    """
    declaration = AnalysisDeclaration(batched, cost, None if tunables is None else tuple(map(_tunable, tunables)))

    def declare(fn: F) -> F:
        setattr(fn, _ATTRIBUTE, declaration)
        return fn

    return declare


def declaration_of(fn: Callable[..., Any]) -> AnalysisDeclaration:
    """The declaration of ``fn`` (:func:`analysis`); a function without one: ``AnalysisDeclaration()``."""
    found = getattr(fn, _ATTRIBUTE, None)
    return found if isinstance(found, AnalysisDeclaration) else AnalysisDeclaration()
