"""Evaluation of a step's criteria for batches of tunable vectors.

Each needed (analysis, case) is computed once per tunable vector, whoever needs it; an evaluation is
kept by its tunable values, its analysis results are handed on and not kept (no analysis result was
ever asked for twice within a step: each evaluation is computed once). Cheap one-pair analyses run
in-process, one call per pair. Each analysis receives the tunables it takes, the step's held values
beneath the point's (:meth:`mops.engine.problem.AnalysisSpec.inputs`); the evaluation stays keyed by the
point. The pairs of a whole batch (an SQP gradient or a NOMAD block) of a ``batched`` analysis go to it
in one call (:mod:`mops.core.batching`); those of an expensive analysis (``cost: expensive``), batched or
not, are split into one contiguous chunk per job and sent as one joblib call (loky, or a Dask cluster through
joblib's dask backend) when more than one job is asked for: the workers keep what they built (compiled
simulators) between calls and run single-threaded. An analysis or criterion that raises or gives a
non-finite number is a *failure*: the criterion gets its failure value at the scaled level (default
10), the error text is recorded, the run goes on.
"""

from __future__ import annotations

import contextlib
import importlib
import math
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, TextIO

import numpy as np

from mops.core.batching import worker_threads
from mops.core.blas import single_threaded_blas
from mops.core.cases import Case
from mops.core.functions import resolve_function
from mops.engine.interrupts import BatchAbandoned, abandon_on_signal, ignore_in_worker, signals_held
from mops.engine.parallel import dask_client
from mops.engine.problem import AnalysisSpec, StepProblem
from mops.core.scaling import ScalingVector

__all__ = ["Evaluation", "Evaluator", "AnalysisFailure", "tunables_key", "parallel_note"]


class AnalysisFailure:
    """Stands for the result of an analysis that raised; carries the error text."""

    def __init__(self, error: str):
        self.error = error


def tunables_key(values: Mapping[str, float]) -> tuple[tuple[str, float], ...]:
    """A hashable, order-independent key of physical tunable values (exact floats).

    Parameters
    ----------
    values : mapping of str to float
        Physical tunable values by name.

    Returns
    -------
    tuple
        Sorted (name, value) pairs.
    """
    return tuple(sorted((k, float(v)) for k, v in values.items()))


@dataclass
class Evaluation:
    """All criteria of a step at one tunable vector.

    ``values`` are raw (NaN where failed), ``scaled`` the c^ values (failure value where failed),
    ``errors`` the failure texts (None where fine), aligned with ``StepProblem.criteria``.
    """

    tunables: dict[str, float]
    values: np.ndarray
    scaled: np.ndarray
    errors: list[str | None]
    minmax: float
    maxcv: float
    seconds: float = 0.0


def _failure(exc: BaseException) -> AnalysisFailure:
    tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__, limit=3))
    return AnalysisFailure(f"{type(exc).__name__}: {exc}\n{tb}")


def _run_analysis(fn: Callable[..., Any], tunables: Mapping[str, float], case: Case, args: Mapping[str, Any]) -> Any:
    """Run one analysis; an exception becomes an :class:`AnalysisFailure` with its text."""
    try:
        return fn(dict(tunables), case, **args)
    except Exception as exc:  # noqa: BLE001 - any analysis error becomes a recorded failure
        return _failure(exc)


def _run_batched(fn: Callable[..., Any], points: Sequence[Mapping[str, float]], cases: Sequence[Case],
                 args: Mapping[str, Any]) -> list[Any]:
    """Run a batched analysis on aligned pairs; exceptions returned in the list fail their pair,
    a raised one (or a list of the wrong length) fails every pair."""
    try:
        out = list(fn([dict(p) for p in points], list(cases), **args))
    except Exception as exc:  # noqa: BLE001 - a raising batch fails all of its pairs
        return [_failure(exc)] * len(points)
    if len(out) != len(points):
        return [AnalysisFailure(f"batched analysis returned {len(out)} results for {len(points)} pairs")] * len(points)
    return [_failure(r) if isinstance(r, BaseException) else r for r in out]


def _run_chunk(spec: AnalysisSpec, points: Sequence[Mapping[str, float]], cases: Sequence[Case]) -> list[Any]:
    """One analysis on aligned pairs, in its own form (one batched call, or one call per pair)."""
    if spec.batched:
        return _run_batched(spec.call, points, cases, spec.args)
    return [_run_analysis(spec.call, p, c, spec.args) for p, c in zip(points, cases, strict=True)]


def _remote_chunk(spec: AnalysisSpec, modules: Sequence[str], points: Sequence[Mapping[str, float]],
                  cases: Sequence[Case]) -> tuple[list[Any], float]:
    """A chunk in a worker process: import the run's modules, resolve the function, run single-threaded
    (:func:`mops.core.batching.analysis_threads` is 1 there). Returns the results and the seconds taken."""
    t0 = time.perf_counter()
    ignore_in_worker()
    for m in modules:
        importlib.import_module(m)
    worker_threads(1)
    local = replace(spec, call=resolve_function(spec.function))
    with single_threaded_blas():
        return _run_chunk(local, points, cases), time.perf_counter() - t0


def parallel_note(analyses: Iterable[Any], jobs: int) -> str | None:
    """The line that says ``--jobs`` cannot help a run whose analyses (objects with ``cost``) are all
    cheap (they run in-process); None when it can, or with one job."""
    if jobs == 1 or any(a.cost == "expensive" for a in analyses):
        return None
    return (f"--jobs {jobs} cannot help: every analysis of this run is cheap and runs in-process "
            "(parallel batches are for analyses marked cost: expensive)")


class Evaluator:
    """Evaluates a :class:`StepProblem`; counts analysis calls in ``calls`` by analysis name (one per
    (design, case) pair, batched or not).

    ``seconds`` sums the wall time of each analysis's calls [s] (a batch counted once),
    ``criteria_seconds`` that of the criterion functions.
    ``on_evaluation`` is called with each newly computed evaluation (the recorder commits it);
    ``stream`` gets a progress line per finished parallel chunk.
    """

    def __init__(self, problem: StepProblem, *, jobs: int = 1, backend: str = "loky",
                 scheduler: str | None = None,
                 on_evaluation: Callable[[Evaluation], None] | None = None, stream: TextIO | None = None):
        self.problem = problem
        self.jobs = jobs
        self.backend = backend
        self.scheduler = scheduler
        self.stream = stream
        self._evaluations: dict[tuple, Evaluation] = {}
        self._client: Any = None
        self._abandoned = False  # a batch was given up after a SIGINT: no more go out
        self.on_evaluation = on_evaluation
        self.calls: dict[str, int] = {a: 0 for a in problem.analyses}
        self.seconds: dict[str, float] = {a: 0.0 for a in problem.analyses}  # wall time of each analysis's calls [s]
        self.criteria_seconds = 0.0  # wall time of the criterion functions and scalings [s]
        self.nfev = 0  # newly computed evaluations (recorded ones taken on resume not counted)
        self._objective = problem.role_index("objective")
        self._inequality = problem.role_index("inequality")
        self._equality = problem.role_index("equality")
        self._demands = np.array([problem.criteria[i].demand for i in self._inequality])
        self._targets = np.array([problem.criteria[i].target for i in self._equality], dtype=float)
        self._scale = ScalingVector([c.scaling for c in problem.criteria])
        self._failure_values = np.array([c.failure_value for c in problem.criteria], dtype=float)

    # -- solver-facing functions on the normalised vector z ------------------------------------
    def objectives(self, z: Sequence[float]) -> np.ndarray:
        """Scaled objective values at z (what the min-max minimises)."""
        return self.at(z).scaled[self._objective]

    def ineq(self, z: Sequence[float]) -> np.ndarray:
        """c^ - demand for the inequality criteria at z (feasible where <= 0)."""
        return self.at(z).scaled[self._inequality] - self._demands

    def eq(self, z: Sequence[float]) -> np.ndarray:
        """Raw value - target for the equality criteria at z (failures give the failure value)."""
        return self._eq_residual(self.at(z).values)

    def _eq_residual(self, values: np.ndarray) -> np.ndarray:
        raw = values[self._equality] - self._targets
        return np.where(np.isfinite(raw), raw, self._failure_values[self._equality])

    def batch_objectives(self, zs: Sequence[Sequence[float]]) -> list[np.ndarray]:
        """Objective vectors of a batch of points, with all their analyses as one batch."""
        return [e.scaled[self._objective] for e in self.evaluate_many([self.problem.space.values(z) for z in zs])]

    def preload(self, rows: Iterable[tuple[dict[str, float], np.ndarray, np.ndarray, list[str | None]]]) -> int:
        """Take recorded evaluations (tunables, raw, scaled, errors) of this step: a resumed run
        returns them without recomputing. Returns how many were taken."""
        n = 0
        for p, values, scaled, errors in rows:
            self._evaluations[tunables_key(p)] = self._summary(p, values, scaled, errors, 0.0)
            n += 1
        return n

    def at(self, z: Sequence[float]) -> Evaluation:
        """The evaluation at normalised vector z."""
        return self.evaluate_many([self.problem.space.values(z)])[0]

    # -- evaluation --------------------------------------------------------------------------------
    def evaluate_many(self, points: Sequence[Mapping[str, float]]) -> list[Evaluation]:
        """Evaluate tunable dictionaries (physical values); analyses shared, batched; an evaluation already
        made is returned as it was."""
        keys = [tunables_key(p) for p in points]
        todo = [(k, dict(p)) for k, p in dict(zip(keys, points, strict=True)).items() if k not in self._evaluations]
        if todo:
            self._compute(todo)
        return [self._evaluations[k] for k in keys]

    def evaluate_with_results(self, point: Mapping[str, float]) -> tuple[Evaluation, dict[tuple[str, str], Any]]:
        """Evaluate one tunable dictionary (physical values) afresh and return its analysis results too.

        Returns
        -------
        Evaluation
            The criteria at ``point`` (also recorded through ``on_evaluation``).
        dict
            (analysis, case) -> the analysis result (an :class:`AnalysisFailure` where it raised), as
            the analysis returned it; the evaluator does not keep it.
        """
        return self._compute([(tunables_key(point), dict(point))])[0]

    def _compute(self, todo: list[tuple[tuple, dict[str, float]]]
                 ) -> list[tuple[Evaluation, dict[tuple[str, str], Any]]]:
        """Analyses and criteria of each (tunables key, point) of ``todo``; each evaluation is kept and
        passed to ``on_evaluation``, returned with its analysis results."""
        start = time.perf_counter()
        with single_threaded_blas():
            results = self._analyses_for(todo)
            per_point = (time.perf_counter() - start) / len(todo)
            evaluations = [self._criteria(p, res, per_point) for (_, p), res in zip(todo, results, strict=True)]
        done = []
        for (k, _), ev, res in zip(todo, evaluations, results, strict=True):
            self._evaluations[k] = ev
            self.nfev += 1
            if self.on_evaluation is not None:
                self.on_evaluation(ev)
            done.append((ev, res))
        return done

    def _analyses_for(self, todo: list[tuple[tuple, dict[str, float]]]) -> list[dict[tuple[str, str], Any]]:
        """Results of every needed (analysis, case) for each (tunables key, point) of ``todo``.

        One-pair cheap analyses run at once, in order; the pairs of batched and of parallel (expensive,
        more than one job) analyses are collected and run per analysis as one batch. An analysis gets the
        tunables it takes at each point (:meth:`~mops.engine.problem.AnalysisSpec.inputs`)."""
        prob = self.problem
        out: list[dict[tuple[str, str], Any]] = [{} for _ in todo]
        pending: dict[str, list[tuple[int, str]]] = {}  # analysis -> (point index, case) of the batch
        inputs = [{a: spec.inputs(p, prob.held.values) for a, spec in prob.analyses.items()} for _, p in todo]
        for i in range(len(todo)):
            for analysis, case in prob.needed:
                spec = prob.analyses[analysis]
                if spec.batched or self._parallel_for(spec):
                    pending.setdefault(analysis, []).append((i, case))
                else:
                    self.calls[analysis] += 1
                    t0 = time.perf_counter()
                    out[i][(analysis, case)] = _run_analysis(spec.call, inputs[i][analysis], prob.cases[case],
                                                             spec.args)
                    self.seconds[analysis] += time.perf_counter() - t0
        for analysis, pairs in pending.items():
            spec = prob.analyses[analysis]
            points = [inputs[i][analysis] for i, _ in pairs]
            cases = [prob.cases[c] for _, c in pairs]
            t0 = time.perf_counter()
            parallel = self._parallel_for(spec)
            results = self._parallel(spec, points, cases) if parallel else _run_chunk(spec, points, cases)
            self.seconds[analysis] += time.perf_counter() - t0
            for (i, case), res in zip(pairs, results, strict=True):
                self.calls[analysis] += 1
                out[i][(analysis, case)] = res
        return out

    def _parallel_for(self, spec: AnalysisSpec) -> bool:
        return spec.cost == "expensive" and self.jobs != 1

    @signals_held()  # the evaluations of a batch during which SIGINT came are not recorded
    def _parallel(self, spec: AnalysisSpec, points: list[dict[str, float]], cases: list[Case]) -> list[Any]:
        """The pairs of one analysis in ``jobs`` contiguous chunks, one worker call each; a progress line
        per finished chunk. A lost worker or an unpicklable result fails the batch (recorded); a batch given
        up after a SIGINT (:func:`mops.engine.interrupts.abandon_on_signal`), and every later one, fails unrecorded."""
        from joblib import Parallel, delayed, effective_n_jobs, parallel_config

        if self._abandoned:
            return [AnalysisFailure("not computed: the run was interrupted")] * len(points)

        n_chunks = max(1, min(len(points), effective_n_jobs(self.jobs)))
        bounds = np.linspace(0, len(points), n_chunks + 1).round().astype(int)
        portable = replace(spec, call=None)  # workers resolve the function by name
        calls = (delayed(_remote_chunk)(portable, self.problem.modules, points[a:b], cases[a:b])
                 for a, b in zip(bounds[:-1], bounds[1:]))
        if self.backend == "dask" and self._client is None:
            self._client = dask_client(self.scheduler)
        results: list[Any] = []
        t0 = time.perf_counter()
        dask = self.backend == "dask"
        try:
            with abandon_on_signal(), parallel_config(backend="dask") if dask else contextlib.nullcontext():
                chunks = Parallel(n_jobs=self.jobs, backend=None if dask else self.backend,
                                  return_as="list" if dask else "generator")(calls)
                for k, (chunk, seconds) in enumerate(chunks):
                    results.extend(chunk)
                    self._chunk_done(spec.name, k, n_chunks, len(chunk), seconds, time.perf_counter() - t0)
        except BatchAbandoned:
            self._abandoned = True
            return [AnalysisFailure("not computed: the run was interrupted")] * len(points)
        except Exception as exc:  # noqa: BLE001 - a lost worker or unpicklable result fails the batch, recorded
            failure = AnalysisFailure(f"parallel batch failed ({self.backend}): {type(exc).__name__}: {exc}")
            return [failure] * len(points)
        return results

    def _chunk_done(self, analysis: str, k: int, n: int, pairs: int, seconds: float, elapsed: float) -> None:
        if self.stream is not None:
            self.stream.write(f"[{self.problem.config.name}] {analysis}: chunk {k + 1}/{n} done, {pairs} pairs in "
                              f"{seconds:.2f} s (batch {elapsed:.2f} s)\n")
            self.stream.flush()

    def close(self) -> None:
        """Release a Dask client this evaluator started or connected (a no-op otherwise)."""
        if self._client is not None:
            self._client.close()
            self._client = None

    def _criteria(self, p: dict[str, float], results: Mapping[tuple[str, str], Any], seconds: float) -> Evaluation:
        t0 = time.perf_counter()
        try:
            return self._criteria_values(p, results, seconds)
        finally:
            self.criteria_seconds += time.perf_counter() - t0

    def _criteria_values(self, p: dict[str, float], results: Mapping[tuple[str, str], Any],
                         seconds: float) -> Evaluation:
        crit = self.problem.criteria
        values = np.full(len(crit), np.nan)
        errors: list[str | None] = [None] * len(crit)
        for k, c in enumerate(crit):
            res = results[(c.analysis, c.case)]
            if type(res) is AnalysisFailure:
                errors[k] = f"analysis {c.analysis!r} failed on {c.case}: {res.error}"
                continue
            try:
                values[k] = c.function(res, **c.args)
            except Exception as exc:  # noqa: BLE001 - criterion failure is recorded, not raised
                errors[k] = f"criterion {c.key} failed on {c.case}: {type(exc).__name__}: {exc}"
        with np.errstate(over="ignore"):
            scaled = self._scale(values)
        bad = ~np.isfinite(values) | ~np.isfinite(scaled)
        for k in np.flatnonzero(bad):
            if errors[k] is None:
                what = (f"criterion value is {values[k]}" if not np.isfinite(values[k])
                        else f"scaled value of {values[k]} overflows")
                errors[k] = f"criterion {crit[k].key} failed on {crit[k].case}: {what}"
        values[~np.isfinite(values)] = np.nan
        scaled = np.where(bad, self._failure_values, scaled)
        return self._summary(p, values, scaled, errors, seconds)

    def _summary(self, p: dict[str, float], values: np.ndarray, scaled: np.ndarray, errors: list[str | None],
                 seconds: float) -> Evaluation:
        """The evaluation with its min-max value and largest constraint violation."""
        obj = scaled[self._objective]
        minmax = float(obj.max()) if obj.size else math.nan
        viol = np.concatenate([scaled[self._inequality] - self._demands, np.abs(self._eq_residual(values))])
        maxcv = float(max(0.0, viol.max())) if viol.size else 0.0
        return Evaluation(p, values, scaled, errors, minmax, maxcv, seconds)
