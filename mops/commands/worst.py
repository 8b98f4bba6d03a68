"""Worst-case search and automatic case selection (thesis Sec. 5.5: grid the corners of the uncertain
parameters at a tuned design, take the worst as a new model case, tune again).

* :func:`uncertain_box`: the box of uncertain case parameters, from the run file's ``uncertain`` and
  from a registered model's parameter table (``uncertain_from``; the model plug-in's ``parameters``,
  entries with ``name``, ``kind``, ``lower``, ``upper``: those of kind ``uncertain`` with finite bounds);
* :func:`corners`: all corners of the chosen parameters up to :data:`ALL_CORNERS_UP_TO` of them, above
  that a seeded random subset;
* :func:`find_worst`: the step's criteria at a design over the corners, all corners in one evaluation
  call (so that batched analyses see them as one batch), then optionally NOMAD inside the box from the
  worst corner;
* :func:`worst_case_loop`: the step option ``worst_case``: tune, find the worst, add it, re-tune, until
  no worst case violates a demand or the rounds are spent; then a check on points not used in the loop.

A criterion's *violation* is its scaled value minus its demand (objectives: 1; inequalities: their
demand); the overall worst case is the one with the largest violation. Equality and passive criteria
are not judged.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import itertools
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, TextIO

import numpy as np

from mops import registry
from mops.errors import MopsError
from mops.runfile import LoadedRun, RunConfig
from mops.engine.evaluation import Evaluation
from mops.solvers.minmax import solve_minmax
from mops.engine.problem import StepProblem
from mops.record.reader import Criterion, Reevaluation, evaluate_design
from mops.record.results import feas_tol

__all__ = ["WorstCaseError", "ALL_CORNERS_UP_TO", "uncertain_box", "select", "corners", "box_samples", "violation",
           "WorstCase", "find_worst", "case_entry", "worst_case_loop", "rounds_table"]

ALL_CORNERS_UP_TO = 10  # parameters; above, a seeded random subset of the 2^n corners
CHECK_SEED = 1  # the final check draws its points with another seed than the loop (seed 0)
Box = dict[str, tuple[float, float]]
Evaluate = Callable[[Mapping[str, Mapping[str, float]]], Reevaluation]


class WorstCaseError(MopsError, ValueError):
    """The worst-case search cannot run: no uncertain parameter matches, no parameter table, no criterion to
    judge, an unknown method, or a step without a ``worst_case`` option."""


def uncertain_box(config: RunConfig) -> Box:
    """The uncertain case parameters and their [low, high] ranges, in their case-parameter units.

    The model named by ``uncertain_from`` (a registered model plug-in with a ``parameters`` table)
    gives its parameters of kind ``uncertain`` with finite bounds; the run file's ``uncertain`` adds
    to them and overrides them.
    """
    box: Box = {}
    if config.uncertain_from:
        table = getattr(registry.get("models", config.uncertain_from), "parameters", None)
        if table is None:
            raise WorstCaseError(f"model {config.uncertain_from!r} has no parameter table (attribute 'parameters')")
        box = {p.name: (float(p.lower), float(p.upper)) for p in table
               if p.kind == "uncertain" and np.isfinite(p.lower) and np.isfinite(p.upper) and p.lower < p.upper}
    return box | {n: (float(lo), float(hi)) for n, (lo, hi) in config.uncertain.items()}


def select(box: Box, patterns: Sequence[str]) -> Box:
    """The parameters of ``box`` matching any of ``patterns`` (names or shell patterns), in box order."""
    unmatched = [p for p in patterns if not any(fnmatch.fnmatchcase(n, p) for n in box)]
    if unmatched:
        raise WorstCaseError(f"no uncertain parameter matches {', '.join(map(repr, unmatched))} "
                             f"(uncertain: {', '.join(box) or 'none'})")
    return {n: r for n, r in box.items() if any(fnmatch.fnmatchcase(n, p) for p in patterns)}


def corners(box: Box, max_corners: int = 64, seed: int = 0) -> list[dict[str, float]]:
    """The corners of ``box``: all 2^n up to :data:`ALL_CORNERS_UP_TO` parameters, else ``max_corners``
    distinct ones drawn with ``seed`` (in the order drawn)."""
    names, n = list(box), len(box)
    if n <= ALL_CORNERS_UP_TO:
        bits = list(itertools.product((0, 1), repeat=n))
    else:
        rng = np.random.default_rng(seed)
        chosen: dict[tuple[int, ...], None] = {}
        while len(chosen) < min(max_corners, 2 ** n):
            chosen.setdefault(tuple(int(b) for b in rng.integers(0, 2, n)), None)
        bits = list(chosen)
    return [{k: box[k][b] for k, b in zip(names, bs, strict=True)} for bs in bits]


def box_samples(box: Box, count: int, seed: int) -> list[dict[str, float]]:
    """``count`` points drawn uniformly inside ``box`` with ``seed``."""
    rng = np.random.default_rng(seed)
    return [{k: float(lo + u * (hi - lo)) for (k, (lo, hi)), u in zip(box.items(), row, strict=True)}
            for row in rng.uniform(0.0, 1.0, (count, len(box)))]


def violation(c: Criterion) -> float:
    """Scaled value minus demand (objectives: 1); -inf for equality and passive criteria."""
    if c.role == "objective":
        return c.scaled - 1.0
    if c.role == "inequality":
        return c.scaled - (1.0 if c.demand is None else c.demand)
    return -np.inf


def _label(values: Mapping[str, float]) -> str:
    return ",".join(f"{k}={v:.6g}" for k, v in values.items())


@dataclass
class WorstCase:
    """The outcome of :func:`find_worst`.

    ``params`` are the full case parameters of the overall worst case (the base case's, with the
    uncertain ones at their worst values), ``varied`` the uncertain ones alone; ``criterion`` the
    ``setup.criterion`` it is worst for, with raw ``value`` (its unit), ``scaled`` value, ``demand``
    and ``violation``; ``per_criterion`` the same per criterion (its worst case over the points);
    ``evaluated`` the number of cases evaluated.
    """

    step: str
    evaluated: int
    params: dict[str, float]
    varied: dict[str, float]
    criterion: str
    value: float | None
    scaled: float
    demand: float
    violation: float
    per_criterion: dict[str, dict[str, Any]] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The ``mops worst --json`` line: step, evaluated, worst (case params), worst_scaled, per_criterion."""
        return {"step": self.step, "evaluated": self.evaluated, "worst": self.params, "worst_scaled": self.scaled,
                "worst_criterion": self.criterion, "worst_violation": self.violation,
                "per_criterion": self.per_criterion}


def _evaluate_points(evaluate: Evaluate, base: Mapping[str, float], points: Sequence[Mapping[str, float]],
                     prefix: str) -> tuple[dict[str, dict[str, float]], list[Criterion]]:
    """All ``points`` as cases ``prefix[p=v,...]`` in ONE evaluation call; their criteria."""
    cases = {f"{prefix}[{_label(p)}]": {**base, **p} for p in points}
    return cases, evaluate(cases).criteria


def _worst_of(step: str, cases: Mapping[str, Mapping[str, float]], criteria: Sequence[Criterion],
              varied: Sequence[str]) -> WorstCase:
    judged = [c for c in criteria if c.case in cases and np.isfinite(violation(c))]
    if not judged:
        raise WorstCaseError(f"step {step!r} has no objective or inequality criterion on the evaluated cases")
    per: dict[str, dict[str, Any]] = {}
    for c in judged:
        if c.key not in per or c.scaled > per[c.key]["scaled"]:
            per[c.key] = {"case": {k: cases[c.case][k] for k in varied}, "value": c.value, "scaled": c.scaled,
                          "demand": 1.0 if c.role == "objective" else c.demand, "violation": violation(c)}
    worst = max(judged, key=violation)  # first of equals: the order of the points, then of the criteria
    params = dict(cases[worst.case])
    return WorstCase(step, len(cases), params, {k: params[k] for k in varied}, worst.key, worst.value, worst.scaled,
                     per[worst.key]["demand"], violation(worst), per)


def find_worst(evaluate: Evaluate, step: str, base: Mapping[str, float], box: Box, *, method: str = "corners",
               budget: int = 50, max_corners: int = 64, seed: int = 0) -> WorstCase:
    """The worst case of a step at one design over the corners of ``box`` (then NOMAD, for ``search``).

    Parameters
    ----------
    evaluate
        ``evaluate(cases) -> Reevaluation``: the step's criteria at the design on the cases given
        (name -> case parameters); called once for all corners, once per NOMAD block.
    step
        The step's name (for messages and the summary).
    base
        Case parameters of the base case; the uncertain ones are replaced by the points' values.
    box
        The uncertain parameters and their [low, high] ranges.
    method
        ``corners``, or ``search``: refine the worst corner by NOMAD inside the box with ``budget``
        evaluations (the largest violation maximised).
    max_corners, seed
        The random subset of corners above :data:`ALL_CORNERS_UP_TO` parameters.

    Returns
    -------
    WorstCase
        The overall worst case and the worst per criterion.
    """
    cases, criteria = _evaluate_points(evaluate, base, corners(box, max_corners, seed), "corner")
    worst = _worst_of(step, cases, criteria, list(box))
    if method == "corners":
        return worst
    if method != "search":
        raise WorstCaseError(f"unknown worst-case method {method!r} (corners or search)")
    names = list(box)
    lo, hi = np.array([box[n][0] for n in names]), np.array([box[n][1] for n in names])

    def block(zs: list[np.ndarray]) -> list[list[float]]:
        points = [dict(zip(names, map(float, lo + np.asarray(z) * (hi - lo)), strict=True)) for z in zs]
        found, crit = _evaluate_points(evaluate, base, points, "search")
        cases.update(found)
        criteria.extend(crit)
        by_case: dict[str, float] = {}
        for c in crit:
            by_case[c.case] = max(by_case.get(c.case, -np.inf), violation(c))
        return [[-by_case[f"search[{_label(p)}]"]] for p in points]

    z0 = (np.array([worst.varied[n] for n in names]) - lo) / (hi - lo)
    solve_minmax(lambda z: block([z])[0], z0, bounds=[(0.0, 1.0)] * len(names), method="pattern",
                 options={"max_evals": budget, "batch": block, "block_size": 2 * len(names), "seed": seed})
    return _worst_of(step, cases, criteria, names)


def case_entry(name: str, params: Mapping[str, float]) -> str:
    """A case entry to paste under ``cases:`` of a run file."""
    return f"{name}: {{params: {{{', '.join(f'{k}: {v!r}' for k, v in params.items())}}}}}"


Tuned = tuple[Evaluation, dict[str, Any], StepProblem]  # the result's evaluation, solver info, the problem
Tune = Callable[[LoadedRun, Mapping[str, float]], Tuned]


def worst_case_loop(loaded: LoadedRun, index: int, start: Mapping[str, float], tune: Tune,
                    stream: TextIO | None = None, evaluator_options: Mapping[str, Any] | None = None
                    ) -> tuple[Evaluation, dict[str, Any], StepProblem, dict[str, dict[str, float]], dict[str, Any]]:
    """Tune step ``index``, then add worst cases and re-tune (the step's ``worst_case`` option).

    Parameters
    ----------
    loaded
        The run (with the cases earlier steps added).
    index
        The step's position; its ``worst_case`` option configures the loop.
    start
        Physical tunable values the step starts from.
    tune
        ``tune(run, start) -> (evaluation, solver info, problem)``: the step's optimisation on the
        run's cases (the runner's, recording every evaluation).
    stream
        Where the rounds are reported (None: nowhere).
    evaluator_options
        Keyword arguments of the searches' and the check's :class:`~mops.engine.evaluation.Evaluator` (the
        runner's ``jobs``, ``backend``, ...): the corners of expensive analyses go to its parallel workers.

    Returns
    -------
    tuple
        The last tuning's (evaluation, info, problem), the cases added (name -> parameters), and the
        ``worst_case`` report of ``result.json``: per round the worst violation before and after
        re-tuning, and the final check on points not used in the loop.
    """
    step = loaded.config.steps[index]
    opt = step.worst_case
    if opt is None:
        raise WorstCaseError(f"step {step.name!r} has no worst_case option")
    box = select(uncertain_box(loaded.config), opt.parameters)
    own = loaded.case_names(step.cases)
    base = dict(loaded.cases[own[0]].params)
    added: dict[str, dict[str, float]] = {}

    def run_with_added() -> LoadedRun:
        steps = list(loaded.config.steps)
        steps[index] = step.model_copy(update={"cases": [*own, *added]})
        return dataclasses.replace(loaded.with_cases(added), config=loaded.config.model_copy(update={"steps": steps}))

    def at(design: Mapping[str, float]) -> Evaluate:
        return lambda cases: evaluate_design(loaded, design, index, list(cases), cases, evaluator_options)

    ev, info, problem = tune(loaded, start)
    rounds: list[dict[str, Any]] = []
    for r in range(1, opt.rounds + 1):
        t0 = time.perf_counter()
        worst = find_worst(at(ev.tunables), step.name, base, box, method=opt.method, budget=opt.budget,
                           max_corners=opt.max_corners)
        searched = f"{worst.evaluated} points in {time.perf_counter() - t0:.1f} s"
        row: dict[str, Any] = {"round": r, "tunables": dict(ev.tunables), "criterion": worst.criterion,
                               "case": worst.varied, "before": worst.scaled, "violation_before": worst.violation,
                               "evaluated": worst.evaluated}
        tol = feas_tol(problem)
        if worst.violation <= tol or worst.params in added.values():
            row["added"] = None
            rounds.append(row)
            why = "no demand violated" if worst.violation <= tol else "case already added"
            _say(stream, step.name, f"round {r} ({searched}): worst {worst.criterion} {worst.scaled:.4g} at "
                                    f"{_label(worst.varied)}: {why}")
            break
        name = f"{step.name}_worst{r}"
        added[name] = worst.params
        ev, info, problem = tune(run_with_added(), ev.tunables)
        after = max(s for c, s in zip(problem.criteria, ev.scaled, strict=True)
                    if c.case == name and c.key == worst.criterion)
        row |= {"added": name, "after": float(after)}
        rounds.append(row)
        _say(stream, step.name, f"round {r} ({searched}): worst {worst.criterion} {worst.scaled:.4g} at "
                                f"{_label(worst.varied)} -> added {name}, re-tuned: {after:.4g}")
    t0 = time.perf_counter()
    check_corners = corners(box, opt.max_corners, CHECK_SEED)
    check_points = check_corners + box_samples(box, opt.max_corners, CHECK_SEED)
    cases, criteria = _evaluate_points(at(ev.tunables), base, check_points, "check")
    check = _worst_of(step.name, cases, criteria, list(box))
    violated = check.violation > feas_tol(problem)
    _say(stream, step.name, f"check on {check.evaluated} points (seed {CHECK_SEED}, "
                            f"{time.perf_counter() - t0:.1f} s): worst {check.criterion} "
                            f"{check.scaled:.4g} at {_label(check.varied)}: {'VIOLATED' if violated else 'ok'}")
    report = {"parameters": list(box), "method": opt.method, "rounds": rounds,
              "check": {"seed": CHECK_SEED, "evaluated": check.evaluated, "corners": len(check_corners),
                        "criterion": check.criterion,
                        "case": check.varied, "scaled": check.scaled, "violation": check.violation,
                        "violated": bool(violated)}}
    return ev, info, problem, added, report


def _say(stream: TextIO | None, step: str, text: str) -> None:
    if stream is not None:
        stream.write(f"[{step}] worst case: {text}\n")
        stream.flush()


def rounds_table(step: str, report: Mapping[str, Any]) -> str:
    """Markdown of a step's ``worst_case`` report: per round the worst scaled value before and after
    re-tuning, then the final check on points the loop did not use."""

    def num(v: float | None) -> str:
        return "-" if v is None else f"{v:.4g}"

    lines = [f"## Step {step}: worst cases over {', '.join(report['parameters'])} ({report['method']})", "",
             "| round | criterion | worst case | points | scaled before | added | scaled after re-tuning |",
             "|---|---|---|---|---|---|---|"]
    lines += [f"| {r['round']} | {r['criterion']} | {_label(r['case'])} | {r['evaluated']} | {num(r['before'])} "
              f"| {r['added'] or '- (no new violation)'} | {num(r.get('after'))} |" for r in report["rounds"]]
    c = report["check"]
    lines += ["", f"Final check (seed {c['seed']}) on {c['corners']} corners and {c['evaluated'] - c['corners']} "
                  f"random points inside the box, not used in the loop: worst "
                  f"{c['criterion']} scaled {num(c['scaled'])} at {_label(c['case'])}, violation "
                  f"{c['violation']:+.3g}: "
                  f"{'a demand is VIOLATED' if c['violated'] else 'no demand violated'}.", ""]
    return "\n".join(lines)
