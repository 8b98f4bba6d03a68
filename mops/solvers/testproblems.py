"""Minimax test problems of the published collections, for checking :func:`mops.solve_minmax`.

The problems are data (``mops/minimax_problems.json``): per problem its source (Luksan and Vlcek,
TR 798, sections 2, 3 and 5; Hock and Schittkowski for the two Wong problems), the standard start
point ``x0``, the published optimal value ``fstar`` and, where printed, the minimiser ``xstar``; each
component function as a numpy expression in ``x1 .. xn``. A problem is ``min_x max_i f_i(x)``, or
``min_x max_i |f_i(x)|`` where the source says so (``abs``: the components and their negatives);
``fun(x)`` returns the vector of the components. ``box`` is NOT from the sources: a finite search box
for derivative-free methods, ``[-half_width, half_width]^n`` (default 5, an assumption) within the
problem's own bounds.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import minimize

from mops.solvers.minmax import solve_minmax

__all__ = ["MinimaxProblem", "PROBLEMS", "SOURCES", "load_problems", "compare_solvers", "baseline_slsqp",
           "relative_error"]

Bounds = tuple[tuple[float, float], ...]
INF = np.inf
DATA_FILE = Path(__file__).with_name("minimax_problems.json")
# the names an expression of the data file may use besides x1..xn, its data and its let names
_NUMPY = {name: getattr(np, name) for name in ("exp", "log", "sin", "cos", "sinh", "cosh", "tan", "arctan",
                                               "sqrt", "abs", "minimum", "maximum", "arange", "pi")}


@dataclass(frozen=True)
class MinimaxProblem:
    """One minimax test problem: ``min max(fun(x))`` s.t. ``ineq(x) <= 0`` and ``bounds``."""

    name: str
    n: int
    fun: Callable[[np.ndarray], np.ndarray]
    x0: np.ndarray
    fstar: float
    bounds: Bounds | None = None
    ineq: Callable[[np.ndarray], np.ndarray] | None = None
    xstar: np.ndarray | None = None
    box: Bounds = field(default=())
    source: str = ""

    def value(self, x: np.ndarray) -> float:
        """The minimax value max_i f_i(x)."""
        return float(np.max(self.fun(np.asarray(x, dtype=float))))


class _Components:
    """The vector of a problem's component expressions at x (a picklable callable)."""

    def __init__(self, n: int, exprs: list[str], let: dict[str, str], data: dict[str, Any], absolute: bool):
        self.args = (n, exprs, let, data, absolute)
        self.n, self.absolute = n, absolute
        self.exprs = [compile(e, "<minimax>", "eval") for e in exprs]
        self.let = [(k, compile(e, "<minimax>", "eval")) for k, e in let.items()]
        self.scope = dict(_NUMPY)
        for k, v in data.items():  # constants, in order (a later entry may use an earlier one)
            self.scope[k] = eval(v, {"__builtins__": {}}, self.scope) if isinstance(v, str) else np.asarray(v, float)

    def __reduce__(self) -> tuple:
        return _Components, self.args  # pickled as its text, compiled again where it is loaded

    def __call__(self, x: np.ndarray) -> np.ndarray:
        scope = self.scope | {f"x{j + 1}": x[j] for j in range(self.n)}
        with np.errstate(divide="ignore", invalid="ignore"):  # a pole of a rational component: inf or nan
            for k, code in self.let:
                scope[k] = eval(code, {"__builtins__": {}}, scope)
            f = np.concatenate([np.atleast_1d(eval(code, {"__builtins__": {}}, scope)) for code in self.exprs])
        return np.concatenate((f, -f)) if self.absolute else f


def _box(n: int, half_width: float, bounds: Bounds | None = None) -> Bounds:
    """[-half_width, half_width]^n intersected with ``bounds``."""
    bounds = bounds or ((-INF, INF),) * n
    return tuple((max(-half_width, lo), min(half_width, hi)) for lo, hi in bounds)


def _problem(spec: dict[str, Any]) -> MinimaxProblem:
    x0 = np.asarray(spec["x0"], dtype=float)
    n = x0.size
    bounds = None if "bounds" not in spec else tuple(
        (-INF if lo is None else float(lo), INF if hi is None else float(hi)) for lo, hi in spec["bounds"])
    let, data = spec.get("let", {}), spec.get("data", {})
    ineq = _Components(n, spec["ineq"], let, data, False) if "ineq" in spec else None
    return MinimaxProblem(
        name=spec["name"], n=n, fun=_Components(n, spec["f"], let, data, bool(spec.get("abs", False))), x0=x0,
        fstar=float(spec["fstar"]), bounds=bounds, ineq=ineq,
        xstar=None if "xstar" not in spec else np.asarray(spec["xstar"], dtype=float),
        box=_box(n, float(spec.get("half_width", 5.0)), bounds), source=spec["source"],
    )


def load_problems(path: Path = DATA_FILE) -> tuple[dict[str, MinimaxProblem], dict[str, str]]:
    """The problems of a data file in the format of ``minimax_problems.json``, and its sources."""
    spec = json.loads(Path(path).read_text())
    return {p["name"]: _problem(p) for p in spec["problems"]}, spec["sources"]


PROBLEMS, SOURCES = load_problems()


# -- solver comparison (the `mops bench minmax` figures) --------------------------------------------
SQP_TOL = 1e-4  # solved: |f - f*| <= tol max(1, |f*|)
PATTERN_TOL = 1e-2


def relative_error(problem: MinimaxProblem, fun: float) -> float:
    """|fun - f*| / max(1, |f*|), the issue's success measure."""
    return abs(fun - problem.fstar) / max(1.0, abs(problem.fstar))


class _Counted:
    """Wraps a problem's ``fun`` and counts its calls (the benchmark does not trust reported nfev)."""

    def __init__(self, fun: Callable[[np.ndarray], np.ndarray]):
        self.fun, self.calls = fun, 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.calls += 1
        return self.fun(np.asarray(x, dtype=float))


def baseline_slsqp(problem: MinimaxProblem) -> tuple[np.ndarray, int]:
    """Plain SciPy SLSQP on the epigraph form, as a user would write it: default options, SciPy's own
    finite differences, one constraint dict per function, no cache. Returns (end point x, calls)."""
    fun = _Counted(problem.fun)
    n = problem.n
    z0 = np.append(problem.x0, np.max(fun(problem.x0)))
    constraints = [{"type": "ineq", "fun": lambda z: z[-1] - fun(z[:-1])}]
    if problem.ineq is not None:
        constraints.append({"type": "ineq", "fun": lambda z: -problem.ineq(z[:-1])})
    bounds = None if problem.bounds is None else [*problem.bounds, (None, None)]
    res = minimize(lambda z: z[-1], z0, method="SLSQP", bounds=bounds, constraints=constraints)
    return res.x[:n], fun.calls


METHODS = ("sqp", "pattern", "baseline")  # baseline: plain SciPy SLSQP on the epigraph form


def compare_solvers(problems: dict[str, MinimaxProblem] | None = None) -> dict:
    """Run mops sqp, mops pattern (on ``box``) and the plain-SLSQP baseline over the problems.

    Returns per-problem ``rows`` (relative error to f*, calls of the objectives counted by a wrapper,
    solved or not) and per method in ``methods`` its ``solved``, ``problems`` and ``evaluations``
    (calls in total); "solved" means relative error <= 1e-4 for sqp and the baseline, <= 1e-2 for
    pattern search (all feasible to 1e-6).
    """
    problems = PROBLEMS if problems is None else problems
    rows = []
    for p in problems.values():
        row: dict = {"problem": p.name, "n": p.n, "fstar": p.fstar, "source": p.source}
        for method, tol, bounds in (("sqp", SQP_TOL, p.bounds), ("pattern", PATTERN_TOL, p.box)):
            fun = _Counted(p.fun)
            res = solve_minmax(fun, p.x0, bounds=bounds, ineq=p.ineq, method=method)
            row[f"{method}_error"] = relative_error(p, res.fun)
            row[f"{method}_calls"] = fun.calls
            row[f"{method}_solved"] = bool(row[f"{method}_error"] <= tol and res.maxcv <= 1e-6)
        x_end, calls = baseline_slsqp(p)
        feasible = p.ineq is None or float(np.max(p.ineq(x_end))) <= 1e-6
        row.update(baseline_error=relative_error(p, p.value(x_end)), baseline_calls=calls)
        row["baseline_solved"] = bool(row["baseline_error"] <= SQP_TOL and feasible)
        rows.append(row)
    methods = {m: {"solved": sum(r[f"{m}_solved"] for r in rows), "problems": len(rows),
                   "evaluations": sum(r[f"{m}_calls"] for r in rows)} for m in METHODS}
    return {"methods": methods, "problems": len(rows), "rows": rows}
