"""Set-up ``landing_standin``: Monte Carlo landings of the RCAM with the stand-in autopilot.

The landing model (:mod:`models.scenarios.landing`) with :mod:`models.rcam.autopilot_standin`, whose gains
are the tunables (run-file tunables are named after its parameters, ``ap_K_theta`` ...; the analysis
declares the stand-in's parameter table as the tunables it takes). One analysis, :func:`landings`, flies
``n`` landings of the autoland Monte Carlo set (:data:`models.scenarios.landing.AUTOLAND_MONTE_CARLO`,
thesis Ch. 6) per (design, case) with common random numbers: landing i has the same parameters, wind,
turbulence and sensor noise at every design and every perturbed point, since they depend on (seed, i)
only. It is batched (:mod:`mops.core.batching`): all designs of a batch fly in one compiled simulation
that holds the disturbances of the n samples once, and what does not depend on the design (draws,
disturbances, trimmed starts) is prepared once per process. It returns the touchdown quantities only
(:class:`criteria.types.SampleSet`), which the criteria of :mod:`criteria.montecarlo` read. It stays
the fixture of the batch benchmark (:mod:`setups.bench_batch`) and of the tests.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import lru_cache

from criteria.types import SampleSet
from models.scenarios.landing import AUTOLAND_MONTE_CARLO, landing_model
from models.montecarlo import draw
from models.parameters import ParameterError
from models.rcam.autopilot_standin import PARAMETERS as STANDIN_LAW
from mops.api import Case, analysis, analysis_threads

__all__ = ["landings", "drawn_samples", "QUANTITIES"]

QUANTITIES = ("x_td", "y_td", "vz_td", "t_td", "phi_td", "vgnd_td", "htp60")
"""Touchdown quantities a landing result holds (:class:`models.scenarios.landing.LandingResult`; SI units)."""


@lru_cache(maxsize=8)
def drawn_samples(n: int, seed: int, fixed: tuple[tuple[str, float], ...]) -> tuple[dict[str, float], ...]:
    """Samples 0 .. n - 1 of the autoland Monte Carlo set, with a case's ``fixed`` parameters over them."""
    drawn = draw(AUTOLAND_MONTE_CARLO, n, seed, parameters=landing_model().parameters)
    return tuple({**s, **dict(fixed)} for s in drawn)


@analysis(batched=True, cost="expensive", tunables=STANDIN_LAW)
def landings(points: Sequence[Mapping[str, float]], cases: Sequence[Case], *, n: int = 400, seed: int = 1,
             duration: float = 80.0, x_start: float = -3500.0) -> list[SampleSet | Exception]:
    """Analysis: ``n`` Monte Carlo landings for each (design, case) pair, flown for ``duration`` [s] from
    runway x ``x_start`` [m], Monte Carlo ``seed``.

    A design's tunables and a case's params are landing-model parameters by name (the case's hold for
    every sample, over the drawn value). Returns per pair the touchdown quantities :data:`QUANTITIES`
    (n,) with the failed landings flagged; a pair whose values are unknown or out of range gets its
    :class:`~models.parameters.ParameterError`.
    """
    model = landing_model()
    out: list[SampleSet | Exception | None] = [None] * len(points)
    by_case: dict[str, list[int]] = {}
    for k, case in enumerate(cases):
        by_case.setdefault(case.name, []).append(k)
    for pairs in by_case.values():
        case = cases[pairs[0]]
        samples = drawn_samples(int(n), int(seed), tuple(sorted(case.params.items())))
        flown = []
        for k in pairs:
            try:
                model.parameters.vector({**case.params, **points[k]})
                flown.append(k)
            except ParameterError as exc:
                out[k] = exc
        batch = model.prepare_designs(samples, [points[k] for k in flown], duration, seed=seed, x_start=x_start)
        raw = model.simulator((), batch.n_frames).run(batch.x0, batch.params, batch.disturbances, batch.sample,
                                                      n_threads=analysis_threads())
        res = model.result(raw, batch.trim_failed)
        for j, k in enumerate(flown):
            rows = slice(j * n, (j + 1) * n)
            out[k] = SampleSet({q: res.touchdown[q][rows].copy() for q in QUANTITIES}, res.failed[rows].copy())
    return out
