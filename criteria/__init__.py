"""The criteria library: plain functions from analysis results to numbers in declared units.

Each criterion is ``g(result, **args) -> float`` (docs/architecture.md contract); ``g.unit`` declares its unit
where it is fixed: the decorator :func:`unit` (``@criteria.unit("dB")``) sets it. Modules:

* :mod:`criteria.time` -- step and window metrics on a :class:`~criteria.types.TimeResponse`.
* :mod:`criteria.linear` -- margins (loop broken by name), disk margins, damping, pole region, norms
  on a :class:`~criteria.types.LinearLoop` or ``control.StateSpace``; loop algebra in
  :mod:`criteria.loops`, frequency sweeps in :mod:`criteria._frequency`.
* :mod:`criteria.montecarlo` -- statistics, normal risk limits and GPD tail limits on a
  :class:`~criteria.types.SampleSet`.
* :mod:`criteria.bench` -- ``mops bench criteria``.
"""

from criteria._declare import unit

__all__ = ["unit"]
