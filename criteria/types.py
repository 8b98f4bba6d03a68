"""The shared analysis-result types of the engine contract (docs/architecture.md, "The contract between the parts").

Analyses return these; criterion functions ``g(result, **args) -> float`` read them. They are plain,
picklable containers: numpy arrays and python-control state-space objects with named signals.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import control
import numpy as np

from . import loops

__all__ = ["TimeResponse", "LinearLoop", "SampleSet"]


@dataclass(frozen=True)
class TimeResponse:
    """A time response: sample times ``t`` [s] and named signals sampled at them (SI units, rad).

    ``meta`` holds scalars that describe the scenario, e.g. ``t_cmd`` (time of the command step, s)
    and the command amplitude per commanded signal; criteria take them as defaults where documented.
    """

    t: np.ndarray
    signals: Mapping[str, np.ndarray]
    meta: Mapping[str, float] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"time response has no signal {name!r}; it has {sorted(self.signals)}") from None


@dataclass(frozen=True)
class LinearLoop:
    """A linear feedback loop: a plant and a controller, both ``control.StateSpace`` with named signals.

    Convention: the plant's inputs are the actuator commands and its outputs the sensed signals; the
    controller's outputs are actuator commands (named like plant inputs) and its inputs are sensed
    signals (named like plant outputs) plus, optionally, external references. Signals connect by name
    with a *positive* interconnection: the controller carries its own sign (u = K y for a static
    state feedback). A criterion may break the loop at any actuator input or sensor output by name,
    with all other loops closed, or take the closed loop.
    """

    plant: control.StateSpace
    controller: control.StateSpace

    def closed_loop(self) -> control.StateSpace:
        """The closed loop with named signals (see :func:`criteria.loops.closed_loop`)."""
        return loops.closed_loop(self)

    def loop_gain(self, break_at: str) -> control.StateSpace:
        """SISO loop gain L broken at ``break_at``, negative-feedback convention (:func:`criteria.loops.loop_gain`)."""
        return loops.loop_gain(self, break_at)


@dataclass(frozen=True)
class SampleSet:
    """Monte Carlo samples: named arrays of equal length (one entry per sample, SI units).

    ``failed`` flags samples whose simulation diverged or was otherwise invalid (True = failed);
    statistics criteria document how they treat them.
    """

    samples: Mapping[str, np.ndarray]
    failed: np.ndarray | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.samples[name]
        except KeyError:
            raise KeyError(f"sample set has no quantity {name!r}; it has {sorted(self.samples)}") from None

    def __len__(self) -> int:
        return len(next(iter(self.samples.values()))) if self.samples else 0
