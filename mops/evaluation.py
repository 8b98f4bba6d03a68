"""Evaluation of a step's criteria for batches of tunable vectors.

Each needed (analysis, case) is computed once per tunable vector, whoever needs it, and kept in an
analysis cache keyed by (analysis, case, tunable values). Cheap analyses run in-process; expensive
ones (``cost: expensive``) of a whole batch (an SQP gradient or a NOMAD block) go out as one joblib
call (loky, or a Dask cluster through joblib's dask backend) when more than one job is asked for.
An analysis or criterion that raises or gives a non-finite number is a *failure*: the criterion gets
its failure value at the scaled level (default 10), the error text is recorded, the run goes on.
"""

from __future__ import annotations

import importlib
import math
import time
import traceback
from collections import OrderedDict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mops.cases import Case
from mops.config import resolve_function
from mops.interrupts import ignore_in_worker, signals_held
from mops.problem import StepProblem
from mops.scaling import ScalingVector

__all__ = ["Evaluation", "Evaluator", "AnalysisFailure", "tunables_key"]


class AnalysisFailure:
    """Stands in the cache for an analysis that raised; carries the error text."""

    def __init__(self, error: str):
        self.error = error


def tunables_key(values: Mapping[str, float]) -> tuple[tuple[str, float], ...]:
    """A hashable, order-independent key of physical tunable values (exact floats)."""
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


def _run_analysis(fn: Callable[..., Any], tunables: Mapping[str, float], case: Case, args: Mapping[str, Any]) -> Any:
    """Run one analysis; an exception becomes an :class:`AnalysisFailure` with its text."""
    try:
        return fn(dict(tunables), case, **args)
    except Exception as exc:  # noqa: BLE001 - any analysis error becomes a recorded failure
        return AnalysisFailure(f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=3)}")


def _remote_analysis(function: str, modules: Sequence[str], tunables: Mapping[str, float], case: Case,
                     args: Mapping[str, Any]) -> Any:
    """Run one analysis in a worker process: import the run's modules, resolve, run."""
    ignore_in_worker()
    for m in modules:
        importlib.import_module(m)
    return _run_analysis(resolve_function(function), tunables, case, args)


class Evaluator:
    """Evaluates a :class:`StepProblem`; counts analysis calls in ``calls`` by analysis name.

    ``on_evaluation`` is called with each newly computed evaluation (the recorder commits it).
    """

    def __init__(self, problem: StepProblem, *, jobs: int = 1, backend: str = "loky",
                 scheduler: str | None = None, cache_size: int = 4096,
                 on_evaluation: Callable[[Evaluation], None] | None = None):
        self.problem = problem
        self.jobs = jobs
        self.backend = backend
        self.scheduler = scheduler
        self.cache_size = cache_size
        self._cache: OrderedDict[tuple, Any] = OrderedDict()
        self._evaluations: dict[tuple, Evaluation] = {}
        self._client: Any = None
        self.on_evaluation = on_evaluation
        self.calls: dict[str, int] = {a: 0 for a in problem.analyses}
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
        """Objective vectors of a batch of points, with all their analyses as one parallel batch."""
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
        """Evaluate tunable dictionaries (physical values); analyses shared, cached, batched."""
        keys = [tunables_key(p) for p in points]
        todo = [(k, dict(p)) for k, p in dict(zip(keys, points, strict=True)).items() if k not in self._evaluations]
        if todo:
            start = time.perf_counter()
            results = self._analyses_for(todo)
            per_point = (time.perf_counter() - start) / len(todo)
            for (k, p), res in zip(todo, results, strict=True):
                ev = self._criteria(p, res, per_point)
                self._evaluations[k] = ev
                self.nfev += 1
                if self.on_evaluation is not None:
                    self.on_evaluation(ev)
        return [self._evaluations[k] for k in keys]

    def _analyses_for(self, todo: list[tuple[tuple, dict[str, float]]]) -> list[dict[tuple[str, str], Any]]:
        """Results of every needed (analysis, case) for each (tunables key, point) of ``todo``."""
        prob = self.problem
        out: list[dict[tuple[str, str], Any]] = [{} for _ in todo]
        remote: list[tuple[int, str, str]] = []
        for i, (tk, p) in enumerate(todo):
            for analysis, case in prob.needed:
                key = (analysis, case, tk)
                if key in self._cache:
                    self._cache.move_to_end(key)
                    out[i][(analysis, case)] = self._cache[key]
                elif prob.analyses[analysis].cost == "expensive" and self.jobs != 1:
                    remote.append((i, analysis, case))
                else:
                    spec = prob.analyses[analysis]
                    self.calls[analysis] += 1
                    out[i][(analysis, case)] = res = _run_analysis(spec.call, p, prob.cases[case], spec.args)
                    self._store(key, res)
        if remote:
            for (i, analysis, case), res in zip(remote, self._parallel([p for _, p in todo], remote), strict=True):
                self.calls[analysis] += 1
                out[i][(analysis, case)] = res
                self._store((analysis, case, todo[i][0]), res)
        return out

    def _store(self, key: tuple, value: Any) -> None:
        self._cache[key] = value
        if len(self._cache) > self.cache_size:
            self._cache.popitem(last=False)

    @signals_held()  # the evaluations of a batch during which SIGINT came are not recorded
    def _parallel(self, points: list[dict[str, float]], tasks: list[tuple[int, str, str]]) -> list[Any]:
        from joblib import Parallel, delayed, parallel_config

        prob = self.problem
        calls = (delayed(_remote_analysis)(prob.analyses[a].function, prob.modules, points[i], prob.cases[c],
                                           prob.analyses[a].args) for i, a, c in tasks)
        if self.backend == "dask" and self._client is None:
            try:
                from distributed import Client
            except ImportError as exc:
                raise ImportError("the dask backend needs the dask extra: pip install -e '.[dask]'") from exc
            self._client = Client(self.scheduler) if self.scheduler else Client(processes=True, dashboard_address=None)
        try:
            if self.backend == "dask":
                with parallel_config(backend="dask"):
                    return Parallel(n_jobs=self.jobs)(calls)
            return Parallel(n_jobs=self.jobs, backend=self.backend)(calls)
        except Exception as exc:  # noqa: BLE001 - a lost worker or unpicklable result fails the batch, recorded
            failure = AnalysisFailure(f"parallel batch failed ({self.backend}): {type(exc).__name__}: {exc}")
            return [failure] * len(tasks)

    def close(self) -> None:
        """Release a Dask client this evaluator started or connected (a no-op otherwise)."""
        if self._client is not None:
            self._client.close()
            self._client = None

    def _criteria(self, p: dict[str, float], results: Mapping[tuple[str, str], Any], seconds: float) -> Evaluation:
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
                what = f"criterion value is {values[k]}" if not np.isfinite(values[k]) else f"scaled value of {values[k]} overflows"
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
