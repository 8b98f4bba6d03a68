"""Scaling of criteria by good and bad values (thesis Sec. 6.4; docs/architecture.md "Scaling").

A raw criterion value x becomes a scaled value c^ with c^ <= 1 meaning "satisfied":

* low side (``good_low``/``bad_low``, larger is better, e.g. a gain margin):
  z = (good_low - x) / (good_low - bad_low);
* high side (``good_high``/``bad_high``, smaller is better, e.g. an overshoot):
  z = (x - good_high) / (bad_high - good_high);
* c^ = sum over the given sides of eps ln(1 + exp(z / eps)), eps = 0.05 by default: a softplus that is
  near 0 on the good side, near z beyond it, and smooth at the corner so that SQP sees a continuous
  derivative. Example: good_low 6 dB, bad_low 4 dB, x = 3 dB gives 1.5.

With no side given the criterion is not scaled (c^ = x).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Scaling", "ScalingVector", "DEFAULT_EPS"]

DEFAULT_EPS = 0.05


@dataclass(frozen=True)
class Scaling:
    """Good/bad values of one criterion (in its unit) and the corner-rounding ``eps`` (dimensionless)."""

    good_low: float | None = None
    bad_low: float | None = None
    good_high: float | None = None
    bad_high: float | None = None
    eps: float = DEFAULT_EPS
    _vector: ScalingVector = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for side in ("low", "high"):
            good, bad = getattr(self, f"good_{side}"), getattr(self, f"bad_{side}")
            if (good is None) != (bad is None):
                raise ValueError(f"good_{side} and bad_{side} must be given together")
        if self.good_low is not None and not self.bad_low < self.good_low:
            raise ValueError(f"bad_low ({self.bad_low}) must be below good_low ({self.good_low})")
        if self.good_high is not None and not self.good_high < self.bad_high:
            raise ValueError(f"good_high ({self.good_high}) must be below bad_high ({self.bad_high})")
        if not self.eps > 0:
            raise ValueError(f"eps must be positive, got {self.eps}")
        object.__setattr__(self, "_vector", ScalingVector([self]))

    @property
    def is_identity(self) -> bool:
        """True when no side is given and the raw value is used as it is."""
        return self.good_low is None and self.good_high is None

    def __call__(self, x: float | np.ndarray) -> float | np.ndarray:
        """The scaled value c^ of a raw value ``x`` (a float, or elementwise for an array)."""
        c = self._vector(np.asarray(x, dtype=float)[..., None])[..., 0]
        return float(c) if np.ndim(x) == 0 else c


class ScalingVector:
    """Many :class:`Scaling` objects applied at once to a vector of raw values (the evaluator's hot path)."""

    def __init__(self, scalings: list[Scaling]):
        def col(attr: str) -> np.ndarray:
            return np.array([np.nan if getattr(s, attr) is None else getattr(s, attr) for s in scalings], dtype=float)

        self._gl, self._bl, self._gh, self._bh = col("good_low"), col("bad_low"), col("good_high"), col("bad_high")
        self._eps = np.array([s.eps for s in scalings], dtype=float)
        self._low = np.isfinite(self._gl)
        self._high = np.isfinite(self._gh)
        self._identity = ~(self._low | self._high)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Scaled values c^ of raw values ``x`` (same length as the scalings; NaN stays NaN)."""
        x = np.asarray(x, dtype=float)
        with np.errstate(invalid="ignore"):
            zl = np.where(self._low, (self._gl - x) / np.where(self._low, self._gl - self._bl, 1.0), -np.inf)
            zh = np.where(self._high, (x - self._gh) / np.where(self._high, self._bh - self._gh, 1.0), -np.inf)
            c = self._eps * (np.logaddexp(0.0, zl / self._eps) + np.logaddexp(0.0, zh / self._eps))
        return np.where(self._identity, x, c)
