"""A tiny third-party solver back-end for the plug-in tests: uniform random search within the bounds."""

from __future__ import annotations

import numpy as np

from mops.solvers.base import Capabilities, Option, Outcome, Status, positive_int
from mops.solvers.points import BudgetExhausted


class RandomSearch:
    """Evaluates ``samples`` uniform points within the bounds (seeded) in blocks of ``block``."""

    name = "random"
    capabilities = Capabilities(needs_finite_bounds=True, handles_equalities=False, deterministic=True)
    options = {"block": Option(8, "points per batch", positive_int)}

    @staticmethod
    def default_max_evals(n: int) -> int:
        return 50 * n

    def solve(self, ev, x0, opts):
        rng = np.random.default_rng(opts["seed"])
        blocks = 0
        try:
            while True:
                ev.many(rng.uniform(ev.lower, ev.upper, size=(opts["block"], x0.size)))
                blocks += 1
        except BudgetExhausted:
            return Outcome(blocks, Status.MAX_EVALS, f"random search: {blocks} blocks")


SOLVER = RandomSearch()
