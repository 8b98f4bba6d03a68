"""A landing's randomness as one vector of independent standard normals (the rare-event path, docs/rare-events.md).

The Monte Carlo landings of :mod:`models.montecarlo` are named by (seed, index): every parameter and
disturbance stream has its own seeded generator, and that path stays as it is. Rare-event methods
(:mod:`criteria.rare`) need the landing as a function of a point in the standard-normal space
instead; :class:`LandingInputs` lays that point out:

* one normal per drawn parameter (names sorted, as :func:`models.montecarlo.draw` sorts them),
  mapped through its distribution's inverse CDF at Phi(z) (:func:`parameter_values`): Uniform
  low + (high - low) Phi(z); truncated Normal by the inverse CDF of the truncated law at Phi(z);
  IntegerUniform the integer low + floor((high - low + 1) Phi(z)) (capped at high);
* 5 normals of the turbulence filters' stationary start (:func:`models.environment.turbulence.stationary_state`);
* ``n_frames`` x ``n_noise`` unit white normals: per frame the 5 turbulence inputs and the sensor
  noise inputs, as :meth:`models.scenarios.landing.LandingModel.disturbances` orders them.

A 90 s landing at 50 Hz with the autoland's 16 parameters has 16 + 5 + 4500 x 11 = 49 521 normals.
:func:`prepare` turns vectors into simulator inputs (a :class:`~models.scenarios.landing.LandingBatch`);
:func:`land` flies them. The same vector gives the same landing bit for bit, whatever the batch it
flies in.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.stats import norm

from models.environment.turbulence import N_STATES as N_TURB
from models.environment.turbulence import stationary_state
from models.montecarlo import Distribution, IntegerUniform, Normal, Uniform
from models.scenarios.landing import LandingBatch, LandingModel, LandingResult

__all__ = ["LandingInputs", "parameter_values", "prepare", "land"]


@dataclass(frozen=True)
class LandingInputs:
    """Layout of the standard-normal vector behind one landing (module doc): the drawn ``parameters``
    (names, sorted), ``n_frames`` frames of ``n_noise`` white inputs."""

    parameters: tuple[str, ...]
    n_frames: int
    n_noise: int

    @classmethod
    def of(cls, model: LandingModel, distributions: Mapping[str, Distribution], duration: float) -> LandingInputs:
        """The layout for ``model`` landing ``duration`` [s] with ``distributions`` drawn."""
        return cls(tuple(sorted(distributions)), int(round(duration / model.dt)), int(model.n_noise))

    @property
    def dimension(self) -> int:
        """Normals per landing."""
        return len(self.parameters) + N_TURB + self.n_frames * self.n_noise

    def split(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(parameter normals (M, P), turbulence-start normals (M, 5), disturbances (M, n_frames, n_noise))
        of vectors ``z`` (M, dimension)."""
        z = np.atleast_2d(np.asarray(z, dtype=float))
        if z.shape[1] != self.dimension:
            raise ValueError(f"a landing takes {self.dimension} normals, got {z.shape[1]}")
        k = len(self.parameters)
        return z[:, :k], z[:, k:k + N_TURB], z[:, k + N_TURB:].reshape(len(z), self.n_frames, self.n_noise)


def _inverse_cdf(dist: Distribution, u: np.ndarray) -> np.ndarray:
    """Values of ``dist`` [its unit] at probabilities ``u`` in [0, 1]; a continuous one clipped to its range
    (where Phi(z) rounds to 1, z > 8.3, the inverse CDF at 1 may round past its upper bound by an ulp)."""
    if isinstance(dist, Uniform):
        return np.clip(dist.low + (dist.high - dist.low) * u, dist.low, dist.high)
    if isinstance(dist, Normal):
        if dist.sd == 0:
            return np.full_like(u, np.clip(dist.mean, dist.low, dist.high))
        a, b = norm.cdf([(dist.low - dist.mean) / dist.sd, (dist.high - dist.mean) / dist.sd])
        return np.clip(dist.mean + dist.sd * norm.ppf(a + (b - a) * u), dist.low, dist.high)
    if isinstance(dist, IntegerUniform):
        return np.minimum(dist.low + np.floor((dist.high - dist.low + 1) * u), dist.high)
    raise TypeError(f"no inverse CDF for {dist!r}")


def parameter_values(distributions: Mapping[str, Distribution], z: np.ndarray) -> list[dict[str, float]]:
    """Parameter values by name of each landing from its parameter normals ``z`` (M, P), columns in
    sorted name order (module doc)."""
    names = sorted(distributions)
    z = np.atleast_2d(np.asarray(z, dtype=float))
    u = norm.cdf(z)
    columns = {n: _inverse_cdf(distributions[n], u[:, i]) for i, n in enumerate(names)}
    return [{n: float(columns[n][j]) for n in names} for j in range(len(z))]


class _Given:
    """Hands :func:`stationary_state` the given normals where it asks a generator for them."""

    def __init__(self, e: np.ndarray):
        self.e = e

    def standard_normal(self, size: int) -> np.ndarray:
        if size != len(self.e):
            raise ValueError(f"asked for {size} normals, {len(self.e)} given")
        return self.e


def prepare(model: LandingModel, inputs: LandingInputs, distributions: Mapping[str, Distribution], z: np.ndarray, *,
            fixed: Mapping[str, float] | None = None, x_start: float = -3500.0) -> LandingBatch:
    """Simulator inputs of the landings of vectors ``z`` (M, dimension) from runway x ``x_start`` [m];
    ``fixed`` parameter values (a case's, a design's) over the drawn ones."""
    zp, zt, dist = inputs.split(z)
    samples = [{**s, **(fixed or {})} for s in parameter_values(distributions, zp)]
    params = model.parameter_matrix(samples)
    turb = np.column_stack([stationary_state(_Given(e)) for e in zt])
    x0, trim_failed = model.initial_state(params, x_start, turbulence=turb)
    return LandingBatch(params, x0, trim_failed, np.ascontiguousarray(dist), np.arange(len(zp)))


def land(model: LandingModel, inputs: LandingInputs, distributions: Mapping[str, Distribution], z: np.ndarray, *,
         fixed: Mapping[str, float] | None = None, x_start: float = -3500.0, log: Sequence[str] = (),
         n_threads: int | None = None) -> tuple[LandingResult, LandingBatch]:
    """Fly the landings of vectors ``z`` (M, dimension); returns their result and simulator inputs."""
    batch = prepare(model, inputs, distributions, z, fixed=fixed, x_start=x_start)
    raw = model.simulator(tuple(log), inputs.n_frames).run(batch.x0, batch.params, batch.disturbances, batch.sample,
                                                             n_threads=n_threads)
    return model.result(raw, batch.trim_failed), batch
