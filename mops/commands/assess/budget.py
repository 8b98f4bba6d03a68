"""The subset assessment's budget (docs/assess.md, "First estimates, then further ones"): the levels an
estimate takes, the N a target CoV asks for, the landings an estimate costs and the N a budget affords, and the
waves of further estimates, planned at the landings each is given so that the plan does not depend on the order
the estimates run in."""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Any

import numpy as np

__all__ = ["SUBSET_P0", "COV2_N_PER_LEVEL", "COV2_N_PER_LEVEL_MAX", "subset_n_per_level", "measured_cov2_n_per_level",
           "next_estimates", "landings_for_target"]

SUBSET_P0 = 0.1  # conditional probability of each subset level
COV2_N_PER_LEVEL = 35.0
"""CoV^2 N / levels of the subset estimate, measured on ``mops bench rare`` (100 seeds, N = 3000: 28 at
1e-4, 33 at 1e-6, 35 at 1e-7): :func:`subset_n_per_level` chooses N = 35 levels / target CoV^2."""
COV2_N_PER_LEVEL_MAX = 400.0
"""Most CoV^2 N / levels a first estimate may ask its second for (the landing's quantities measured 35 to
330; above, one root lineage carries the last level and the CoV is no error estimate: docs/rare-events.md)."""


def _levels(probability: float, p0: float, n: int = 0, first: int | None = None) -> int:
    """Levels (level 0 and the chains' levels, at least 1) an estimate of ``probability`` takes at conditional
    probability ``p0``; with a level 0 of ``first`` crude samples shared by every estimate, N = ``n``: level 0
    reaches p0 n / ``first``, the chains' levels the rest."""
    p_first = p0 if first is None else p0 * n / first
    return 1 + max(0, int(np.ceil(np.log(probability / p_first) / np.log(p0) - 1e-9)))


def subset_n_per_level(probability: float, target_cov: float, p0: float = SUBSET_P0,
                       cov2_n_per_level: float = COV2_N_PER_LEVEL, first: int | None = None) -> int:
    """Samples per level N for a coefficient of variation ``target_cov`` at ``probability`` with CoV^2 N /
    levels = ``cov2_n_per_level`` (default the benchmark's, :data:`COV2_N_PER_LEVEL`), rounded up to a
    multiple of 1 / p0; with a shared level 0 of ``first`` samples the levels depend on N (:func:`_levels`):
    the smallest N that meets the target, at most 1 / p0 times ``first`` (every sample of level 0 a seed)."""
    per = int(round(1.0 / p0))
    n = 0
    for _ in range(50):  # a fixed point: the levels fall (slowly) as N grows
        nxt = int(np.ceil(cov2_n_per_level * _levels(probability, p0, max(n, per), first) / target_cov**2 / per)) * per
        if nxt == n:
            break
        n = nxt
    return n if first is None else min(n, first * per)  # at most all of a shared level 0 as seeds


def measured_cov2_n_per_level(res: Any, p0: float = SUBSET_P0, first: int | None = None) -> float:
    """CoV^2 N / levels of a subset estimate ``res`` (a :class:`criteria.rare.SubsetResult`; ``first``: its
    shared level 0, :func:`_levels`), at least the benchmark's :data:`COV2_N_PER_LEVEL`, at most
    :data:`COV2_N_PER_LEVEL_MAX`: what its quantity's second estimate is sized with (the landing's chains mix
    worse than the benchmark's)."""
    return float(min(max(_cov2_n_per_level(res, p0, first), COV2_N_PER_LEVEL), COV2_N_PER_LEVEL_MAX))


def _cov2_n_per_level(res: Any, p0: float = SUBSET_P0, first: int | None = None) -> float:
    """CoV^2 N / levels of a subset estimate ``res``, as measured (:func:`measured_cov2_n_per_level` bounds it)."""
    return float(res.cov**2 * res.n_per_level / _levels(res.probability, p0, res.n_per_level, first))


def next_estimates(latest: Mapping[str, Any], target_cov: float, first: int | None = None,
                   undecided: Collection[str] = ()) -> list[tuple[str, int, int]]:
    """(quantity, N, landings) of the next estimates of the quantities' latest estimates ``latest`` (quantity
    -> :class:`criteria.rare.SubsetResult`, in the block's order): the quantities
    whose verdict is ``undecided`` first, each group the cheapest first; N from each estimate's own CoV
    (:func:`measured_cov2_n_per_level`), the landings by :func:`_subset_cost` (``first``: the shared level 0,
    not counted)."""
    plan = []
    for k, (name, res) in enumerate(latest.items()):
        c = measured_cov2_n_per_level(res, first=first)
        n = subset_n_per_level(res.probability, target_cov, cov2_n_per_level=c, first=first)
        plan.append((name not in undecided, _subset_cost(res.probability, n, first=first), k, name, n))
    return [(name, n, cost) for _, cost, _, name, n in sorted(plan)]


def landings_for_target(res: Any, target_cov: float, first: int | None = None) -> tuple[int, bool] | None:
    """The landings an estimate of ``res``'s quantity at CoV ``target_cov`` would take, planned as a second
    estimate from ``res`` (:func:`next_estimates`; level 0 counted, a shared one not), and whether that is
    only a lower figure (``res``'s CoV^2 N / levels above :data:`COV2_N_PER_LEVEL_MAX`, so capped); None where
    ``res`` is bounded or at the target already."""
    if res.bounded or res.cov is None or res.cov <= target_cov:
        return None
    (_, n, cost), = next_estimates({"q": res}, target_cov, first)
    return cost, _cov2_n_per_level(res, first=first) > COV2_N_PER_LEVEL_MAX


def _cost_per_n(probability: float, p0: float = SUBSET_P0, n: int = 0, first: int | None = None) -> float:
    """Landings per unit of N a subset estimate of ``probability`` takes, a fifth more for the scatter of the
    level count and at least one level more: max(1.2 (1 + (levels - 1) (1 - p0)), 1 + levels (1 - p0)) (a
    second estimate of 1.4e-3 at N = 1970 needed a fourth level, past its fifth more); with a shared level 0
    (``first``, N = ``n``: :func:`_levels`) its 1 (level 0's N landings) is not counted."""
    levels, level0 = _levels(probability, p0, n, first), (1 if first is None else 0)
    return max(1.2 * (level0 + (levels - 1) * (1 - p0)), level0 + levels * (1 - p0))


def _subset_cost(probability: float, n: int, p0: float = SUBSET_P0, first: int | None = None) -> int:
    """Landings a subset estimate of ``probability`` with N = ``n`` takes (:func:`_cost_per_n`)."""
    return int(n * _cost_per_n(probability, p0, n, first))


def _affordable_n(probability: float, landings: int, p0: float = SUBSET_P0, first: int | None = None) -> int:
    """The largest N (a multiple of 1 / p0) whose estimate of ``probability`` fits in ``landings``
    (:func:`_subset_cost`; with a shared level 0 the cost per N falls as N grows)."""
    per = int(round(1.0 / p0))
    n = int(landings / _cost_per_n(probability, p0, per, first)) // per * per
    if first is not None:
        n = min(n, first * per)  # at most all of a shared level 0 as seeds
    while n > 0 and _subset_cost(probability, n, p0, first) > landings:  # int() rounding of the cost
        n -= per
    while first is not None and n < first * per and _subset_cost(probability, n + per, p0, first) <= landings:
        n += per
    return max(n, 0)



def _spent(estimates: list[tuple[int, int]], first: int | None = None) -> int:
    """Landings flown by ``estimates`` (N, landings of the estimate): level 0 of each N counted once, or the
    shared level 0 of ``first`` landings once."""
    if first is not None:
        return sum(e - first for _, e in estimates) + (first if estimates else 0)
    return sum(e - n for n, e in estimates) + sum({n for n, _ in estimates})


def _next_wave(latest: Mapping[str, Any], target_cov: float, left: int, first: int | None = None,
               undecided: Collection[str] = ()) -> tuple[list[tuple[str, int, int]], list[str]]:
    """The next estimates (quantity, N, budget past level 0) of the quantities' latest estimates ``latest``
    that ``left`` landings pay for, and what is said of those left out: those whose
    verdict is ``undecided`` first, then the others, the cheapest first in each (:func:`next_estimates`),
    each planned at the landings it takes (:func:`_subset_cost`; ``first``: the shared level 0), not at what
    it will spend, so that the plan does not depend on the order the estimates run in (nor on ``--jobs``);
    one the budget left cannot pay for at its N gets the N it affords (:func:`_affordable_n`), if at least
    twice its estimate's (a started estimate stopped by the budget would end bounded, wasted)."""
    wave, out = [], []
    for name, n, cost in next_estimates(latest, target_cov, first, undecided):
        res = latest[name]
        if n <= res.n_per_level:  # the cap of CoV^2 N / levels: no larger N is asked
            out.append(f"{name}: no further estimate (N = {n} asked, {res.n_per_level} flown): its CoV^2 N / levels "
                       f"{_cov2_n_per_level(res, first=first):.0f} passes the cap of {COV2_N_PER_LEVEL_MAX:.0f}, "
                       "at which a larger N is not asked")
            continue
        if left < cost:
            asked, n = n, _affordable_n(res.probability, left, first=first)
            if n < 2 * res.n_per_level:
                out.append(f"{name}: no further estimate (N = {asked} asked, {n} affordable): {left} landings left")
                continue
            cost = _subset_cost(res.probability, n, first=first)
        wave.append((name, n, cost - (n if first is None else 0)))
        left -= cost
    return wave, out
