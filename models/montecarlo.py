"""Monte Carlo sampling of model parameters with common random numbers (thesis Ch. 6, docs/models/autoland.md sec. 5).

Every random stream of sample i has its own generator: each parameter one seeded by
(seed, i, PARAMETER_STREAM, crc32 of its name), each disturbance stream (turbulence, sensor noise)
one seeded by (seed, i, stream) with stream >= 1. So landing i sees the same parameters and noise
whether 400 or 2000 landings are drawn, and adding or removing a distribution in a run file leaves
the draws of every other parameter unchanged (common random numbers across run-file edits).
Truncated normals are drawn by inverse CDF.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.stats import norm

from models.parameters import ParameterSet

__all__ = ["Uniform", "Normal", "IntegerUniform", "Distribution", "draw", "sample_generator",
           "parameter_generator", "PARAMETER_STREAM"]

PARAMETER_STREAM = 0
"""Stream id of a sample's parameter draws (one generator per parameter name); disturbance streams
use ids 1, 2, ..."""


@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high] (in the parameter's unit)."""

    low: float
    high: float

    def __post_init__(self) -> None:
        if not self.low <= self.high:
            raise ValueError(f"Uniform: low {self.low} above high {self.high}")

    def sample(self, rng: np.random.Generator) -> float:
        """One value [the parameter's unit] from one uniform draw of ``rng``."""
        return float(self.low + (self.high - self.low) * rng.random())


@dataclass(frozen=True)
class Normal:
    """Normal(mean, sd), truncated to [low, high] by inverse CDF when bounds are given."""

    mean: float
    sd: float
    low: float = -np.inf
    high: float = np.inf

    def __post_init__(self) -> None:
        if self.sd < 0 or not self.low < self.high:
            raise ValueError(f"Normal: needs sd >= 0 and low < high, got {self}")

    def sample(self, rng: np.random.Generator) -> float:
        """One value [the parameter's unit] by inverse CDF of one uniform draw of ``rng``."""
        if self.sd == 0:
            return float(np.clip(self.mean, self.low, self.high))
        a, b = norm.cdf([(self.low - self.mean) / self.sd, (self.high - self.mean) / self.sd])
        return float(self.mean + self.sd * norm.ppf(a + (b - a) * rng.random()))


@dataclass(frozen=True)
class IntegerUniform:
    """Uniform on the integers low, low + 1, ..., high (e.g. a delay in frames)."""

    low: int
    high: int

    def __post_init__(self) -> None:
        if not (float(self.low).is_integer() and float(self.high).is_integer() and self.low <= self.high):
            raise ValueError(f"IntegerUniform: needs integers low <= high, got {self}")

    def sample(self, rng: np.random.Generator) -> float:
        """One integer (as float, in the parameter's unit) from ``rng``, each of low..high equally likely."""
        return float(rng.integers(self.low, self.high, endpoint=True))


Distribution = Uniform | Normal | IntegerUniform


def sample_generator(seed: int, index: int, stream: int) -> np.random.Generator:
    """The generator of disturbance stream ``stream`` (>= 1) of sample ``index`` in a run seeded by ``seed``."""
    if int(stream) == PARAMETER_STREAM:
        raise ValueError(f"stream {PARAMETER_STREAM} is the parameters' (see parameter_generator)")
    return np.random.default_rng([int(seed), int(index), int(stream)])


def parameter_generator(seed: int, index: int, name: str) -> np.random.Generator:
    """The generator of parameter ``name`` of sample ``index`` in a run seeded by ``seed``.

    Seeded by (seed, index, PARAMETER_STREAM, crc32(name)), with a stable hash (not Python's salted
    ``hash``). The word count is no guard: numpy's SeedSequence pads a short entropy with zeros
    (``default_rng([1, 2, 3])`` equals ``default_rng([1, 2, 3, 0])``). It never equals a disturbance
    stream because its third word is PARAMETER_STREAM (0), which :func:`sample_generator` refuses
    (disturbance streams are >= 1).
    """
    return np.random.default_rng([int(seed), int(index), PARAMETER_STREAM, zlib.crc32(name.encode("utf-8"))])


def draw(distributions: Mapping[str, Distribution], n: int, seed: int, *, first: int = 0,
         parameters: ParameterSet | None = None) -> list[dict[str, float]]:
    """Samples ``first`` to ``first + n - 1``: one dict of parameter values per sample (keys sorted).

    Each value comes from its own :func:`parameter_generator`, so it depends on (seed, index, name)
    only: not on the mapping's order, nor on which other distributions are given. With
    ``parameters``, every name must be declared there and every value within its declared range
    (:class:`models.parameters.ParameterError` otherwise).
    """
    names = sorted(distributions)
    if parameters is not None:
        for name in names:
            parameters[name]  # raises ParameterError for an unknown name
    out = []
    for i in range(first, first + n):
        values = {name: distributions[name].sample(parameter_generator(seed, i, name)) for name in names}
        if parameters is not None:
            parameters.vector(values)  # range check with a message naming the parameter
        out.append(values)
    return out
