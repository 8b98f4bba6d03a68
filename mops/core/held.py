"""Held tunables: values fixed at another run's result, with the files they came from.

A run file's ``hold: [{from: PATH, step: NAME}]`` names recorded results (``result.json``) whose tunables
a set-up or a step takes as fixed values. The loader reads the files when the run file loads; the engine
passes the values to the analyses beneath the free tunables; the record keeps the sources with the
SHA-256 of each file's bytes, so that a changed held result is part of the step definition.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

__all__ = ["HeldSource", "Held", "NOTHING_HELD"]


@dataclass(frozen=True)
class HeldSource:
    """One held result file.

    Attributes
    ----------
    path : str
        The file as resolved (absolute).
    step : str
        The name of the recorded step whose tunables are held.
    sha256 : str
        SHA-256 (hex) of the file's bytes when the run file loaded.
    tunables : tuple of str
        The names this source holds (in the file's order).
    """

    path: str
    step: str
    sha256: str
    tunables: tuple[str, ...]


@dataclass(frozen=True)
class Held:
    """The held tunables of one step: physical ``values`` by name and the ``sources`` they came from
    (a later source wins over an earlier one for a name both hold)."""

    values: Mapping[str, float] = field(default_factory=dict)
    sources: tuple[HeldSource, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", {k: float(v) for k, v in self.values.items()})

    def __bool__(self) -> bool:
        return bool(self.sources)


NOTHING_HELD = Held()
"""A step that holds nothing."""
