"""A step's problem re-evaluated at a design, without optimising: ``mops regress``, replays, assessments
and the worst-case search start from :func:`evaluate_design`."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mops.engine.evaluation import Evaluator
from mops.engine.problem import build_step
from mops.record.results import Criterion, feas_tol
from mops.runfile import LoadedRun, load_run

__all__ = ["Reevaluation", "evaluate_design", "step_index"]


@dataclass
class Reevaluation:
    """A step's problem evaluated at one design (:func:`evaluate_design`).

    ``results`` maps (analysis, case) to the analysis result (an
    :class:`mops.engine.evaluation.AnalysisFailure` where the analysis raised), ready for a figure or replay;
    ``criteria`` hold raw and scaled values in the step's order; ``minmax`` is the largest scaled
    objective (NaN without objectives), ``max_violation`` the largest constraint violation.
    """

    step: str
    step_index: int
    tunables: dict[str, float]
    results: dict[tuple[str, str], Any]
    criteria: list[Criterion]
    minmax: float
    max_violation: float
    feas_tol: float

    @property
    def failed(self) -> list[Criterion]:
        """The criteria that failed."""
        return [c for c in self.criteria if c.failed]


def step_index(run: LoadedRun, step: int | str | None) -> int:
    """The index of ``step`` (index, name, or None: the last) among the run file's steps."""
    steps = run.config.steps
    if step is None:
        return len(steps) - 1
    if isinstance(step, int):
        if not -len(steps) <= step < len(steps):
            raise IndexError(f"run {run.config.run!r} has {len(steps)} steps, no step {step}")
        return step % len(steps)
    names = [s.name for s in steps]
    if step not in names:
        raise KeyError(f"run {run.config.run!r} has no step {step!r} (steps: {', '.join(names)})")
    return names.index(step)


def evaluate_design(run: LoadedRun | str | Path, tunables: Mapping[str, float], step: int | str | None = None,
                    cases: Sequence[str] | None = None,
                    extra_cases: Mapping[str, Mapping[str, float]] | None = None,
                    evaluator_options: Mapping[str, Any] | None = None) -> Reevaluation:
    """Evaluate the problem of one step of a run file at a design, without optimising.

    Parameters
    ----------
    run
        The run file (a path, or a run loaded by :func:`mops.runfile.load_run`); its ``modules`` are
        imported, its functions resolved.
    tunables
        Physical tunable values by name (each in its declared unit); tunables not given keep their
        start values from the run file.
    step
        The step (index or name) whose set-ups, roles, demands and scalings apply; default the last.
    cases
        Case or family names to evaluate on, in place of the step's active cases; default the step's.
    extra_cases
        Cases not in the run file (name -> case parameters), e.g. corners of the uncertain box.
    evaluator_options
        Keyword arguments of the :class:`~mops.engine.evaluation.Evaluator` (``jobs``, ``backend``, ...): with
        ``jobs`` above 1 the cases of expensive analyses go to parallel workers.

    Returns
    -------
    Reevaluation
        Analysis results per (analysis, case), and raw (in each criterion's unit) and scaled
        (dimensionless) criteria.
    """
    loaded = run if isinstance(run, LoadedRun) else load_run(run)
    if extra_cases:
        loaded = loaded.with_cases(extra_cases)
    index = step_index(loaded, step)
    unknown = sorted(set(tunables) - set(loaded.config.tunables))
    if unknown:
        raise KeyError(f"run {loaded.config.run!r} has no tunables {', '.join(unknown)}")
    if cases is not None:
        missing = [c for c in cases if not loaded.case_names([c])]
        if missing:
            raise KeyError(f"run {loaded.config.run!r} has no cases {', '.join(missing)}")
        steps = list(loaded.config.steps)
        steps[index] = steps[index].model_copy(update={"cases": list(cases)})
        loaded = dataclasses.replace(loaded, config=loaded.config.model_copy(update={"steps": steps}))
    point = {n: t.start for n, t in loaded.config.tunables.items()} | {k: float(v) for k, v in tunables.items()}
    problem = build_step(loaded, index, point)
    evaluator = Evaluator(problem, **(evaluator_options or {}))
    try:
        ev, results = evaluator.evaluate_with_results(point)
    finally:
        evaluator.close()
    criteria = [Criterion(c.setup, c.name, c.case, c.role, c.unit, None if not np.isfinite(v) else float(v), float(s),
                          c.demand, c.target, None, e)
                for c, v, s, e in zip(problem.criteria, ev.values, ev.scaled, ev.errors, strict=True)]
    return Reevaluation(problem.config.name, index, point, results, criteria, ev.minmax, ev.maxcv, feas_tol(problem))
