"""Writing the typed result: a finished step's :class:`~mops.record.results.StepResult` from its problem
and final evaluation, and ``result.json`` written whole or not at all.

The runner writes through here; :mod:`mops.record.reader` only reads.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from mops.core.scaling import Scaling
from mops.engine.evaluation import Evaluation
from mops.engine.problem import StepProblem
from mops.record.results import Criterion, RunResult, StepResult, feas_tol

__all__ = ["step_result", "write_result"]


def step_result(problem: StepProblem, ev: Evaluation, *, solver: str, nfev: int, success: bool,
                message: str, status: str, starts: list[dict[str, Any]], start: dict[str, Any] | None = None,
                timings: dict[str, Any] | None = None, added_cases: dict[str, dict[str, float]] | None = None,
                worst_case: Any = None, **extra: Any) -> StepResult:
    """The result of a finished step: ``ev`` its final evaluation, the keywords what the solver and the
    runner report (``start``: min-max value and violation at the start point; ``timings`` in s;
    ``added_cases`` and ``worst_case`` from a worst-case loop; ``extra``: more keys)."""
    tol = feas_tol(problem)
    failed = [f"{c.key} on {c.case}" for c, e in zip(problem.criteria, ev.errors, strict=True) if e is not None]
    criteria = [Criterion(c.setup, c.name, c.case, c.role, c.unit, None if not np.isfinite(v) else float(v), float(s),
                          c.demand, c.target, _scaling_fields(c.scaling), e.splitlines()[0] if e else None)
                for c, v, s, e in zip(problem.criteria, ev.values, ev.scaled, ev.errors, strict=True)]
    return StepResult(
        name=problem.config.name, solver=solver, minmax=None if not np.isfinite(ev.minmax) else ev.minmax,
        max_violation=ev.maxcv if np.isfinite(ev.maxcv) else None, feasible=bool(ev.maxcv <= tol) and not failed,
        tunables={k: ev.tunables[k] for k in sorted(ev.tunables)}, criteria=criteria, failed_criteria=failed,
        feas_tol=tol, nfev=nfev, success=bool(success), status=status, message=message, starts=starts,
        must_meet=problem.config.must_meet, setups=list(problem.config.setups), cases=list(problem.cases),
        free=problem.space.names, start=start, timings=timings, added_cases=added_cases, worst_case=worst_case,
        held=problem.held, extra=extra)


def _scaling_fields(s: Scaling) -> dict[str, float] | None:
    if s.is_identity:
        return None
    fields = {"good_low": s.good_low, "bad_low": s.bad_low, "good_high": s.good_high, "bad_high": s.bad_high}
    return {k: v for k, v in fields.items() if v is not None} | {"eps": s.eps}


def write_result(path: str | Path, result: RunResult) -> dict[str, Any]:
    """Write ``result`` to ``path`` (``result.json``) whole or not at all (a temporary file renamed into
    place); returns the content written."""
    path = Path(path)
    data = result.to_dict()
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n")
    os.replace(tmp, path)
    return data
