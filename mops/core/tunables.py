"""Tunables: free control-law parameters with bounds, start value, scale and unit.

The solver works on a normalised vector z in [0, 1]^n; users and analyses see physical values.
Linear scale: x = lower + z (upper - lower). Log scale (lower > 0): ln x = ln lower + z ln(upper/lower),
for parameters spanning decades (gains, time constants).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = ["Tunable", "TunableSpace", "check_tunable"]


def check_tunable(start: float, lower: float, upper: float, scale: str) -> None:
    """Raise ValueError unless the bounds are finite and ordered, start lies within them and a log
    scale has a positive lower bound.

    Parameters
    ----------
    start, lower, upper : float
        Start value and bounds, in the tunable's unit.
    scale : {"linear", "log"}
        The solver's scale for the tunable.
    """
    if not (math.isfinite(lower) and math.isfinite(upper)):
        raise ValueError(f"bounds must be finite, got [{lower}, {upper}]")
    if not lower < upper:
        raise ValueError(f"lower ({lower}) must be below upper ({upper})")
    if not lower <= start <= upper:
        raise ValueError(f"start {start} is outside [{lower}, {upper}]")
    if scale == "log" and lower <= 0:
        raise ValueError(f"log scale needs lower > 0, got {lower}")


@dataclass(frozen=True)
class Tunable:
    """One tunable T: ``start`` within [``lower``, ``upper``] (finite), in ``unit``."""

    name: str
    start: float
    lower: float
    upper: float
    unit: str = "-"
    scale: Literal["linear", "log"] = "linear"
    description: str = ""

    def __post_init__(self) -> None:
        try:
            check_tunable(self.start, self.lower, self.upper, self.scale)
        except ValueError as exc:
            raise ValueError(f"tunable {self.name!r}: {exc}") from None

    def normalise(self, x: float) -> float:
        """Physical value to the solver's coordinate in [0, 1]."""
        if self.scale == "log":
            return math.log(x / self.lower) / math.log(self.upper / self.lower)
        return (x - self.lower) / (self.upper - self.lower)

    def physical(self, z: float) -> float:
        """Solver coordinate in [0, 1] (clipped) to the physical value."""
        z = min(max(float(z), 0.0), 1.0)
        if self.scale == "log":
            return self.lower * (self.upper / self.lower) ** z
        return self.lower + z * (self.upper - self.lower)


class TunableSpace:
    """The free tunables of one step, mapping the solver's vector to the full set of physical values."""

    def __init__(self, free: Sequence[Tunable], fixed: Mapping[str, float]):
        self.free = list(free)
        self.fixed = dict(fixed)

    @property
    def names(self) -> list[str]:
        """Names of the free tunables, in solver order."""
        return [t.name for t in self.free]

    def z0(self, values: Mapping[str, float]) -> np.ndarray:
        """Normalised start vector from the current physical values."""
        return np.array([t.normalise(values[t.name]) for t in self.free])

    def values(self, z: Sequence[float]) -> dict[str, float]:
        """All tunables' physical values (fixed ones at their current values) for a solver vector."""
        out = dict(self.fixed)
        out.update({t.name: t.physical(zi) for t, zi in zip(self.free, z, strict=True)})
        return out
