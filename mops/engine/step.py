"""A run-file step through a solver back-end: options from the step, start points by tunable name,
and the step's part of ``result.json`` (status, starts)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from mops.engine.evaluation import Evaluation, Evaluator
from mops.solvers.minmax import solve_minmax
from mops.engine.problem import StepProblem
from mops.solvers import Status, solver

__all__ = ["solve_step"]


def solve_step(problem: StepProblem, evaluator: Evaluator,
               start: Mapping[str, float]) -> tuple[Evaluation, dict[str, Any]]:
    """Solve the step from the physical tunable values ``start``; returns the evaluation at the
    result and ``nfev``, ``success``, ``status``, ``message`` and ``starts`` (one entry per start:
    ``tunables`` by name in physical values, ``minmax``, ``feasible``, ``nfev``)."""
    config = problem.config.solver
    backend = solver(config.method)
    options: dict[str, Any] = dict(config.options)
    if config.max_evals is not None:
        options["max_evals"] = config.max_evals
    options["batch"] = evaluator.batch_objectives
    names = problem.space.names
    options["start_order"] = sorted(range(len(names)), key=lambda i: names[i])
    step_defaults = getattr(backend, "step_options", None)
    if step_defaults is not None:
        # batched or parallel analyses take blocks of points (chosen from the run file alone, never --jobs)
        expensive = any(a.cost == "expensive" or a.batched for a in problem.analyses.values())
        options = {**step_defaults(len(names), expensive), **options}
    z0 = problem.space.z0(start)
    if not names:
        ev = evaluator.at(z0)
        return ev, {"nfev": 1, "success": True, "status": Status.NO_FREE.value,
                    "message": "no free tunables: evaluated only", "starts": []}
    n_ineq, n_eq = len(problem.role_index("inequality")), len(problem.role_index("equality"))
    res = solve_minmax(
        evaluator.objectives, z0, bounds=[(0.0, 1.0)] * len(z0),
        ineq=evaluator.ineq if n_ineq else None, eq=evaluator.eq if n_eq else None,
        method=config.method, options=options,
    )
    starts = []
    for s in res.starts:
        tunables = problem.space.values(s.x)
        starts.append({"tunables": {k: tunables[k] for k in sorted(tunables)}, "minmax": s.fun,
                       "feasible": bool(s.feasible), "nfev": s.nfev})
    return evaluator.at(res.x), {"nfev": int(res.nfev), "success": bool(res.success), "status": res.status,
                                 "message": str(res.message), "starts": starts}
