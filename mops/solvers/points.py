"""The shared evaluator of every solver back-end: objectives through the batch hook, constraints
in-process, a cache by x, the budget of ``max_evals`` calls and the failure value.

A back-end asks for points (:meth:`PointEvaluator.many`) and never calls the user's functions itself,
so caching, batching and failure handling are the same for all of them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Point", "PointEvaluator", "BudgetExhausted", "safe_call", "Vector", "VectorFunction", "Batch"]

Vector = np.ndarray
VectorFunction = Callable[[Vector], Sequence[float]]
Batch = Callable[[list[Vector]], list[Sequence[float]]]


class BudgetExhausted(Exception):
    """Raised inside a back-end's callbacks when the start's ``max_evals`` calls of ``objectives`` are spent."""


@dataclass(frozen=True)
class Point:
    """Everything known at one x: objective, inequality and equality vectors, failure flag."""

    x: Vector
    f: Vector
    g: Vector
    h: Vector
    failed: bool

    @property
    def fun(self) -> float:
        """The min-max value max_i f_i(x)."""
        return float(np.max(self.f))

    @property
    def maxcv(self) -> float:
        """The constraint violation max(0, ineq, |eq|)."""
        return float(max(0.0, np.max(self.g, initial=0.0), np.max(np.abs(self.h), initial=0.0)))


def safe_call(fun: VectorFunction, x: Vector, errors: list[str] | None = None) -> Vector | None:
    """fun(x) as a float vector, or None if it raised (module level: picklable for loky workers);
    the error text is appended to ``errors`` when given."""
    try:
        return np.asarray(fun(x), dtype=float).ravel()
    except Exception as exc:  # noqa: BLE001 - any failure of a user function is a failed evaluation
        if errors is not None:
            errors.append(f"{type(exc).__name__}: {exc}")
        return None


def rank(point: Point, feas_tol: float) -> tuple[bool, bool, float]:
    """Sort key of points: sound before failed, feasible (maxcv <= feas_tol) by lowest fun before
    infeasible by lowest maxcv."""
    infeasible = point.maxcv > feas_tol
    return point.failed, infeasible, point.maxcv if infeasible else point.fun


class PointEvaluator:
    """Calls the objectives through the batch hook, then ineq and eq; caches by x, counts the calls
    of the objectives and applies the failure value.

    ``nfev`` counts every call; ``max_evals`` bounds the calls since the last :meth:`new_start`.
    """

    def __init__(self, batch: Batch, ineq: VectorFunction | None, eq: VectorFunction | None,
                 lower: Vector, upper: Vector, failure_value: float, max_evals: int | None, errors: list[str]):
        self.batch, self.ineq, self.eq = batch, ineq, eq
        self.lower, self.upper = lower, upper
        self.failure_value, self.max_evals = failure_value, max_evals
        self.sizes: tuple[int, int, int] | None = None  # (objectives, ineq, eq) lengths, from x0
        self.cache: dict[bytes, Point] = {}
        self.history: list[Point] = []
        self.nfev = 0
        self.start_nfev = 0  # calls since the current start began
        self.start_index = 0  # index in history where the current start began
        self.nfail = 0
        self.errors = errors  # texts of raised failures, in order (the message shows the first)

    def new_start(self) -> None:
        """Begin another start: a fresh budget; cached points stay known (and free)."""
        self.start_nfev, self.start_index = 0, len(self.history)

    def clip(self, x: Sequence[float]) -> Vector:
        """x clipped into the bounds."""
        return np.clip(np.asarray(x, dtype=float), self.lower, self.upper)

    def many(self, xs: Sequence[Sequence[float]]) -> list[Point]:
        """The points at xs (clipped into the bounds); uncached ones evaluated as one batch."""
        xs = [self.clip(x) for x in xs]
        new: dict[bytes, Vector] = {}
        for x in xs:
            key = x.tobytes()
            if key not in self.cache and key not in new:
                new[key] = x
        if new:
            todo = list(new.values())
            if self.max_evals is not None and self.start_nfev + len(todo) > self.max_evals:
                raise BudgetExhausted
            self.nfev += len(todo)
            self.start_nfev += len(todo)
            try:
                fs = list(self.batch(todo))
            except Exception as exc:  # noqa: BLE001 - a failing batch fails all of its points
                self.errors.append(f"batch of {len(todo)} points failed: {type(exc).__name__}: {exc}")
                fs = []
            if len(fs) != len(todo):  # raised, or returned the wrong number of results
                if len(fs):
                    self.errors.append(f"batch returned {len(fs)} results for {len(todo)} points")
                fs = [None] * len(todo)
            for x, f in zip(todo, fs, strict=True):
                point = self._complete(x, f)
                self.cache[x.tobytes()] = point
                self.history.append(point)
        return [self.cache[x.tobytes()] for x in xs]

    def one(self, x: Sequence[float]) -> Point:
        """The point at x (clipped into the bounds)."""
        return self.many([x])[0]

    def _complete(self, x: Vector, f: Sequence[float] | None) -> Point:
        """Add ineq and eq (in-process, after the objectives) and replace failures."""
        f = None if f is None else np.asarray(f, dtype=float).ravel()
        g = safe_call(self.ineq, x, self.errors) if self.ineq is not None else np.empty(0)
        h = safe_call(self.eq, x, self.errors) if self.eq is not None else np.empty(0)
        if self.sizes is None:  # the start point fixes the sizes
            if f is None or g is None or h is None or f.size == 0:
                raise ValueError("objectives, ineq and eq must evaluate at x0 (objectives non-empty)")
            self.sizes = (f.size, g.size, h.size)
        failed = False
        parts = []
        for v, size in zip((f, g, h), self.sizes):
            if v is None or v.size != size:
                v, failed = np.full(size, self.failure_value), True
            elif not np.all(np.isfinite(v)):
                v, failed = np.where(np.isfinite(v), v, self.failure_value), True
            parts.append(v)
        self.nfail += failed
        return Point(x, *parts, failed=failed)

    def best(self, feas_tol: float, since_start: bool = False) -> Point:
        """The best evaluated point (of the current start with ``since_start``; see :func:`rank`),
        the first found on ties."""
        points = self.history[self.start_index:] if since_start else self.history
        return min(points, key=lambda p: rank(p, feas_tol))
