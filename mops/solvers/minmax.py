"""The generic min-max solver: ``solve_minmax(objectives, x0, ...)`` (thesis eq. 6.9, MOPS).

Minimise ``max_i f_i(x)`` subject to ``ineq(x) <= 0``, ``eq(x) = 0`` and bounds with a solver
back-end (:mod:`mops.solvers`: ``sqp``, ``pattern`` or a registered plug-in), from one start point or
several (option ``starts``). This module holds what every back-end shares: input checks, the batch
hook, the evaluator (cache, failure value, budget) and the choice of the best point.

The engine (``mops.commands.runner``) and users call the same function; nothing here is aircraft-specific.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mops.solvers import Status, options_of, solver
from mops.solvers.points import Batch, PointEvaluator, Vector, VectorFunction, rank, safe_call

__all__ = ["MinmaxResult", "StartResult", "solve_minmax", "start_points"]


@dataclass(frozen=True)
class StartResult:
    """One start of a multi-start solve: its start point ``x0``, best point ``x``, ``fun``, ``maxcv``,
    ``feasible``, ``nfev`` (calls of ``objectives`` it made) and ``status``."""

    x0: Vector
    x: Vector
    fun: float
    maxcv: float
    feasible: bool
    nfev: int
    status: str


@dataclass
class MinmaxResult:
    """Result of :func:`solve_minmax`.

    ``x`` the best point found (feasible points first, then lowest ``fun``); ``fun`` = max_i f_i(x);
    ``f`` the objective vector at x; ``maxcv`` the constraint violation max(0, ineq, |eq|) at x;
    ``nfev`` the number of calls of ``objectives``; ``nfail`` how many points failed; ``nit`` the
    back-end's iterations (SLSQP iterations, NOMAD blocks); ``status`` a :class:`mops.solvers.Status`
    value of the start that gave x; ``starts`` one :class:`StartResult` per start; ``history`` one
    ``(x, fun, maxcv)`` per evaluated point, in order.
    """

    x: Vector
    fun: float
    f: Vector
    maxcv: float
    nfev: int
    nfail: int
    nit: int
    success: bool
    message: str
    method: str
    status: str = Status.CONVERGED.value
    starts: list[StartResult] = field(default_factory=list)
    history: list[tuple[Vector, float, float]] = field(default_factory=list, repr=False)


def _check_bounds(bounds: Sequence[tuple[float | None, float | None]] | None,
                  n: int) -> tuple[Vector, Vector]:
    if bounds is None:
        return np.full(n, -np.inf), np.full(n, np.inf)
    if len(bounds) != n:
        raise ValueError(f"bounds has {len(bounds)} entries for {n} variables")
    lower = np.array([-np.inf if b[0] is None else b[0] for b in bounds], dtype=float)
    upper = np.array([np.inf if b[1] is None else b[1] for b in bounds], dtype=float)
    bad = np.flatnonzero(~(lower <= upper))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"bounds of x[{i}]: lower {lower[i]} > upper {upper[i]}")
    return lower, upper


@contextlib.contextmanager
def _batch_function(objectives: VectorFunction, opts: dict[str, Any], errors: list[str]) -> Iterator[Batch]:
    """The batch hook: the user's ``batch``, else joblib loky with ``jobs`` > 1, else a serial map
    (which appends the texts of raised errors to ``errors``)."""
    if opts["batch"] is not None:
        yield opts["batch"]
    elif int(opts["jobs"]) > 1:
        from joblib import Parallel, delayed

        with Parallel(n_jobs=int(opts["jobs"]), backend="loky") as parallel:
            yield lambda xs: parallel(delayed(_safe_call)(objectives, x) for x in xs)
    else:
        yield lambda xs: [safe_call(objectives, x, errors) for x in xs]


_safe_call = safe_call  # the name loky workers unpickle


def start_points(x0: Vector, lower: Vector, upper: Vector, starts: int, seed: int,
                 order: Sequence[int] | None = None) -> list[Vector]:
    """x0 and ``starts - 1`` points of a scrambled Sobol sequence (``seed``) within the bounds.

    Sobol dimension k is variable ``order[k]`` (default: index order), so a caller can make the
    points independent of how it orders the variables. A variable without two finite bounds is drawn
    within x0_j +- max(1, |x0_j|); a fixed one (lower = upper) stays at x0_j.
    """
    n = x0.size
    order = np.arange(n) if order is None else np.asarray(order, dtype=int)
    if starts <= 1:
        return [x0]
    from scipy.stats import qmc  # here, not at the top: scipy.stats takes 0.4 s to import, a one-start run none

    with warnings.catch_warnings():  # a count that is no power of two only loses balance properties
        warnings.simplefilter("ignore", UserWarning)
        u = qmc.Sobol(n, scramble=True, seed=np.random.default_rng(seed)).random(starts - 1)
    span = np.maximum(1.0, np.abs(x0))
    bounded = np.isfinite(lower) & np.isfinite(upper)
    lo, hi = np.where(bounded, lower, x0 - span), np.where(bounded, upper, x0 + span)
    points = [x0]
    for row in u:
        x = np.empty(n)
        x[order] = row
        points.append(lo + x * (hi - lo))
    return points


# -- the public entry point -------------------------------------------------------------------------
def solve_minmax(objectives: VectorFunction, x0: Sequence[float], *,
                 bounds: Sequence[tuple[float | None, float | None]] | None = None,
                 ineq: VectorFunction | None = None, eq: VectorFunction | None = None,
                 method: str = "sqp", options: dict[str, Any] | None = None) -> MinmaxResult:
    """Minimise ``max(objectives(x))`` s.t. ``ineq(x) <= 0``, ``eq(x) = 0``, ``bounds``.

    Parameters
    ----------
    objectives : x -> array of the values to min-max (any unit; one call per point).
    x0 : start point, length n; must lie within ``bounds`` (ValueError otherwise).
    bounds : n pairs (lower, upper), None or +-inf for no bound; lower == upper fixes a variable.
        Every evaluated point lies within them exactly (points are clipped).
    ineq, eq : x -> array of constraint values, feasible where ``ineq <= 0`` and ``eq == 0``. They are
        called in-process at the same points right after ``objectives`` (also with a ``batch`` hook),
        so a caller may serve all three from one cached analysis.
    method : a registered back-end: "sqp" (SLSQP on the epigraph form, own finite differences,
        :mod:`mops.solvers.sqp`), "pattern" (NOMAD MADS, :mod:`mops.solvers.pattern`) or a plug-in.
    options : dict, checked against the back-end's schema (ValueError for an unknown key, also for
        an option of another back-end, or a bad value). Common to every back-end:

        max_evals : budget of ``objectives`` calls per start (sqp: 100 (n + 1), restarts included;
            pattern: 2000 n).
        starts : number of starts (1): x0, then ``starts - 1`` scrambled Sobol points (``seed``)
            within the bounds (x0_j +- max(1, |x0_j|) for a variable without two finite bounds); the
            best feasible result is kept, each start is listed in ``MinmaxResult.starts``.
        seed : seed of the Sobol points and NOMAD's SEED (0): the same call gives the same result.
        feas_tol : violation still counted feasible, for ``ineq`` and ``|eq|`` (1e-6); pattern search
            passes ``ineq - feas_tol`` and ``|eq| - feas_tol`` (<= 0) to NOMAD as progressive-barrier
            (PB) constraints.
        failure_value : value that replaces a failed evaluation (1e10): an exception, NaN/inf entries
            (only those are replaced), or a vector of the wrong length. Never raises.
        jobs : evaluate each batch with joblib loky on this many processes (1 = serial, in-process;
            ``objectives`` must then pickle with cloudpickle). Ignored when ``batch`` is given.
        batch : callable(list of x) -> list of objective arrays, called once per Jacobian (sqp) or
            NOMAD block (pattern); raising fails the whole batch. Lets the engine run them in parallel.
        display : solver progress from SLSQP / NOMAD, printed on stdout by them (False).

        sqp: ``ftol`` (1e-8, on alpha relative to max(1, |max f|)), ``maxiter`` (200 per SLSQP run),
        ``restarts`` (3), ``fd_step`` (sqrt(eps), h_j = fd_step max(1, |x_j|)), ``fd_scheme``
        ("forward" or "central"), ``jump`` (5: the guard against long steps, see
        :mod:`mops.solvers.sqp`). pattern: ``block_size`` (1 serial, else n + 1), ``xtol`` (1e-7 of
        the range, or of max(1, |x0_j|) without bounds), ``nomad_params`` (extra NOMAD lines;
        those set from options raise ValueError).
        ``start_order`` (the Sobol dimension of each variable, see :func:`start_points`) is for
        callers that order variables arbitrarily (the engine: tunables sorted by name).

    Returns
    -------
    MinmaxResult with ``x``, ``fun`` (= max(objectives(x))), ``nfev`` (calls of ``objectives``),
    ``success`` (the back-end converged and ``maxcv <= feas_tol`` at x), ``status``, ``message``,
    ``maxcv``, ``nit``, ``starts``, ... The returned x is the best evaluated point (feasible
    first, then lowest fun) of the best start.
    """
    x0 = np.asarray(x0, dtype=float).ravel()
    n = x0.size
    if n == 0 or not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be a non-empty finite vector, got {x0!r}")
    given = dict(options or {})
    order = given.pop("start_order", None)
    backend = solver(method)
    opts = options_of(method, given)
    lower, upper = _check_bounds(bounds, n)
    if opts["max_evals"] is None:
        opts["max_evals"] = int(getattr(backend, "default_max_evals", lambda n: 100 * (n + 1))(n))
    outside = np.flatnonzero((x0 < lower) | (x0 > upper))
    if outside.size:
        i = int(outside[0])
        raise ValueError(f"x0[{i}] = {x0[i]} lies outside its bounds [{lower[i]}, {upper[i]}]")
    if backend.capabilities.needs_finite_bounds and not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise ValueError(f"method={method!r} needs finite bounds (lower, upper) for every variable")
    if eq is not None and not backend.capabilities.handles_equalities:
        raise ValueError(f"method={method!r} does not handle equality constraints")
    errors: list[str] = []
    feas_tol = float(opts["feas_tol"])
    with _batch_function(objectives, opts, errors) as batch:
        ev = PointEvaluator(batch, ineq, eq, lower, upper, float(opts["failure_value"]),
                            int(opts["max_evals"]), errors)
        records: list[StartResult] = []
        outcomes = []
        for start in start_points(x0, lower, upper, int(opts["starts"]), int(opts["seed"]), order):
            ev.new_start()
            ev.max_evals = int(opts["max_evals"])
            try:
                first = ev.one(start)
            except ValueError as err:  # only x0, the first point, fixes the sizes
                return _result(ev, feas_tol, method, 0, Status.NO_START, f"no start: {err}", x0, [], 0)
            if not (lower < upper).any():
                outcome = (0, Status.NO_FREE, "no free variables: x0 evaluated")
            else:
                o = backend.solve(ev, first.x, opts)
                outcome = (o.nit, Status(o.status), o.message)
            best = ev.best(feas_tol, since_start=True)
            records.append(StartResult(start, best.x.copy(), best.fun, best.maxcv, best.maxcv <= feas_tol,
                                       ev.start_nfev, outcome[1].value))
            outcomes.append((best, outcome))
        chosen = min(range(len(outcomes)), key=lambda k: rank(outcomes[k][0], feas_tol))
        nit = sum(o[1][0] for o in outcomes)
        _, status, message = outcomes[chosen][1]
        if len(records) > 1:
            message = f"{message} (start {chosen + 1} of {len(records)})"
        return _result(ev, feas_tol, method, nit, status, message, x0, records, chosen)


def _result(ev: PointEvaluator, feas_tol: float, method: str, nit: int, status: Status, message: str,
            x0: Vector, starts: list[StartResult], chosen: int) -> MinmaxResult:
    history = [(p.x, p.fun, p.maxcv) for p in ev.history]
    if ev.nfail:
        first = f"; first error: {ev.errors[0]}" if ev.errors else ""
        message = f"{message} ({ev.nfail} failed evaluations{first})"
    if not starts:
        nan = float("nan")
        return MinmaxResult(x0, nan, np.empty(0), nan, ev.nfev, ev.nfail, nit, False, message, method,
                            status.value, starts, history)
    best = ev.cache[starts[chosen].x.tobytes()]
    converged = status in (Status.CONVERGED, Status.NO_FREE)
    success = converged and not best.failed and best.maxcv <= feas_tol
    return MinmaxResult(best.x.copy(), best.fun, best.f.copy(), best.maxcv, ev.nfev, ev.nfail, nit, success,
                        message, method, status.value, starts, history)
