"""Landing criteria (thesis Table 6.4 and 6.5): extremes over Monte Carlo landings and nominal-landing scalars.

The statistics of :mod:`criteria.montecarlo` (mean, standard deviation, 1e-6 limits, GPD tail, failed
fraction) serve the touchdown quantities and the per-landing window statistics alike; this module adds
what they lack: :func:`maximum`, the largest value over the landings (e.g. maxGLDdev, the largest
per-landing glide-path deviation of the batch), and :func:`nominal_value`, a scalar of a nominal
landing (``TimeResponse.meta``: XTDnom, VZTDnom, THgrad, dHgrad, DEdot), and :func:`activity`, the
mean absolute rate of a signal (throttle activity dTHR, command activity THRturb, THCturb).
"""

from __future__ import annotations

import numpy as np

from .montecarlo import valid_values
from .types import SampleSet, TimeResponse

__all__ = ["maximum", "nominal_value", "activity"]


def maximum(samples: SampleSet, name: str) -> float:
    """Largest value of ``name`` over the landings that did not fail (unit of ``name``).

    Parameters
    ----------
    samples : SampleSet
        Per-landing scalars (failed landings flagged; they carry no value and are left out, so a
        set-up constrains them with ``criteria.montecarlo.failed_fraction``).
    name : str
        The quantity, e.g. ``"maxGLDdev"``.
    """
    return float(np.max(valid_values(samples, name, minimum=1)))


def nominal_value(response: TimeResponse, name: str) -> float:
    """The scalar ``name`` of a nominal landing (``response.meta``, SI units); ``ValueError`` if the landing
    failed (no touchdown, divergence), so the evaluation records a failure value."""
    if response.meta.get("failed", 0.0):
        raise ValueError("the nominal landing failed (no touchdown or divergence)")
    return float(response.meta[name])


def activity(response: TimeResponse, signal: str, *, after: float = 0.0) -> float:
    """Mean absolute rate of ``signal`` after time ``after`` [s]: its total variation per second
    (unit of the signal per second, e.g. rad/s for the throttle)."""
    keep = response.t >= after
    y, t = np.asarray(response[signal], dtype=float)[keep], response.t[keep]
    if y.size < 2 or not np.all(np.isfinite(y)):
        raise ValueError(f"signal {signal!r} has fewer than 2 finite samples after {after} s")
    return float(np.sum(np.abs(np.diff(y))) / (t[-1] - t[0]))
