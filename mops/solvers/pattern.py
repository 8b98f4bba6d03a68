"""``pattern``: NOMAD's mesh adaptive direct search (PyNomadBBO) on the min-max problem.

Objective ``max_i f_i``; ``ineq - feas_tol`` and ``|eq| - feas_tol`` as progressive-barrier (PB)
constraints; blocks of trial points evaluated as one batch. Variables need no bounds: where both are
finite the initial frame is NOMAD's (a tenth of the range) and the smallest frame ``xtol`` times
the range; otherwise both are relative to max(1, |x0_j|) (a tenth, and ``xtol`` times).

NOMAD 4.6 crashed with its default poll directions (N+1 QUAD) after failed points and with a fixed
variable (lower = upper): ORTHO N+1 NEG is used, and fixed variables are kept out of NOMAD's sight.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from mops.solvers.base import Capabilities, Option, Outcome, Status, positive, positive_int
from mops.solvers.points import Point, PointEvaluator, Vector

__all__ = ["Pattern", "SOLVER", "NOMAD_OWN"]

# NOMAD parameters set from options (or internally): nomad_params may not repeat them
NOMAD_OWN = {"MAX_BB_EVAL": "max_evals", "BB_MAX_BLOCK_SIZE": "block_size", "SEED": "seed",
             "DISPLAY_DEGREE": "display", "MIN_FRAME_SIZE": "xtol", "INITIAL_FRAME_SIZE": "x0 and the bounds",
             "BB_OUTPUT_TYPE": "ineq/eq"}


def _nomad_params(value: Any) -> tuple[str, ...]:
    if isinstance(value, str) or not all(isinstance(v, str) for v in value):
        raise ValueError(f"must be a list of NOMAD parameter lines, got {value!r}")
    for line in value:
        key = line.split(maxsplit=1)[0].upper() if line.strip() else ""
        if key in NOMAD_OWN:
            raise ValueError(f"may not set {key}: use the option {NOMAD_OWN[key]!r}")
    return tuple(value)


class Pattern:
    """The ``pattern`` back-end (module docstring)."""

    name = "pattern"
    capabilities = Capabilities(needs_finite_bounds=False, handles_equalities=True, deterministic=True)
    options: Mapping[str, Option] = {
        "block_size": Option(None, "NOMAD block size (1 when serial, else n + 1: one poll)",
                             lambda v: None if v is None else positive_int(v)),
        "xtol": Option(1e-7, "smallest frame, relative to the range (or to max(1, |x0_j|) without bounds)", positive),
        "nomad_params": Option((), "extra NOMAD parameter lines, appended last", _nomad_params),
    }

    @staticmethod
    def default_max_evals(n: int) -> int:
        """2000 n calls."""
        return 2000 * n

    @staticmethod
    def step_options(n_free: int, expensive: bool) -> dict[str, Any]:
        """Blocks of n + 1 points only where analyses are batched or can go out in parallel."""
        return {"block_size": n_free + 1 if expensive else 1}

    def solve(self, ev: PointEvaluator, x0: Vector, opts: Mapping[str, Any]) -> Outcome:
        """NOMAD MADS from x0 (module docstring)."""
        import PyNomad  # noqa: PLC0415 - imported when pattern search is used

        ev.max_evals = None  # NOMAD keeps MAX_BB_EVAL itself; no exception may cross its C++ callback
        free = ev.lower < ev.upper
        n = int(free.sum())
        _, p, q = ev.sizes
        feas_tol = float(opts["feas_tol"])
        serial = opts["batch"] is None and int(opts["jobs"]) == 1
        block_size = int(opts["block_size"] or (1 if serial else n + 1))

        def full(coords: list[float]) -> Vector:
            x = x0.copy()
            x[free] = coords
            return x

        def blackbox_outputs(point: Point) -> bytes:
            values = [point.fun, *(point.g - feas_tol), *(np.abs(point.h) - feas_tol)]
            return " ".join(repr(float(v)) for v in values).encode()

        blocks = 0

        def blackbox(arg: Any) -> Any:
            nonlocal blocks
            blocks += 1
            single = not hasattr(arg, "get_x")  # NOMAD passes one point, or a block of them
            trial = [arg] if single else [arg.get_x(k) for k in range(arg.size())]
            points = ev.many([full([t.get_coord(i) for i in range(n)]) for t in trial])
            for t, point in zip(trial, points):
                t.setBBO(blackbox_outputs(point))
            return 1 if single else [True] * len(trial)

        lower, upper, start = ev.lower[free], ev.upper[free], x0[free]
        bounded = np.isfinite(lower) & np.isfinite(upper)
        scale = np.where(bounded, upper - lower, np.maximum(1.0, np.abs(start)))
        frame = np.where(bounded, 0.1 * (upper - lower), 0.1 * scale)
        params = [
            "BB_OUTPUT_TYPE OBJ" + " PB" * (p + q),
            f"MAX_BB_EVAL {int(opts['max_evals'])}",
            f"BB_MAX_BLOCK_SIZE {block_size}",
            f"SEED {int(opts['seed'])}",
            f"DISPLAY_DEGREE {2 if opts['display'] else 0}",
            "INITIAL_FRAME_SIZE ( " + " ".join(repr(float(v)) for v in frame) + " )",
            "MIN_FRAME_SIZE ( " + " ".join(repr(float(v)) for v in float(opts["xtol"]) * scale) + " )",
            "QUAD_MODEL_SEARCH no",  # fits noise in Monte Carlo criteria; costs 10-30 ms per evaluation
            "DIRECTION_TYPE ORTHO N+1 NEG",  # the default N+1 QUAD crashed NOMAD 4.6 after failed points
            *opts["nomad_params"],
        ]
        out = PyNomad.optimize(blackbox, list(start), list(lower), list(upper), params)
        # NOMAD counts its own evaluations; stopping below the budget means it stopped on its mesh
        converged = int(out["nb_evals"]) < int(opts["max_evals"])
        return Outcome(blocks, Status.CONVERGED if converged else Status.MAX_EVALS, f"NOMAD: {out['stop_reason']}")


SOLVER = Pattern()
