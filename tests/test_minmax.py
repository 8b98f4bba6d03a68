"""mops.solve_minmax: the Luksan-Vlcek problems with default options, constraints, bounds, failures,
call counting, batching and determinism."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from mops.solvers.minmax import solve_minmax
from mops.solvers.testproblems import PATTERN_TOL, PROBLEMS, SQP_TOL, relative_error


class Recorder:
    """Counts the calls of a vector function and keeps every point it was called at."""

    def __init__(self, fun):
        self.fun, self.points = fun, []

    def __call__(self, x):
        self.points.append(np.array(x, dtype=float))
        return self.fun(x)

    @property
    def calls(self) -> int:
        return len(self.points)


TWO_VARIABLE = [name for name, p in PROBLEMS.items() if p.n == 2]


@pytest.mark.parametrize("name", list(PROBLEMS))
def test_sqp_defaults_reach_fstar(name):
    p = PROBLEMS[name]
    fun = Recorder(p.fun)
    res = solve_minmax(fun, p.x0, bounds=p.bounds, ineq=p.ineq)
    assert relative_error(p, res.fun) <= SQP_TOL, (res.fun, p.fstar, res.message)
    assert res.success, res.message
    assert res.maxcv <= 1e-6
    assert res.nfev == fun.calls
    assert res.fun == pytest.approx(p.value(res.x), abs=0)  # fun is max(objectives(x)) at the returned x


@pytest.mark.parametrize("name", TWO_VARIABLE)
def test_pattern_defaults_reach_fstar_within_2000n(name):
    p = PROBLEMS[name]
    fun = Recorder(p.fun)
    res = solve_minmax(fun, p.x0, bounds=p.box, ineq=p.ineq, method="pattern")
    assert fun.calls <= 2000 * p.n
    assert relative_error(p, res.fun) <= PATTERN_TOL, (res.fun, p.fstar, res.message)
    assert res.maxcv <= 1e-6
    assert res.nfev == fun.calls


def _two_wells(x):
    """max((x1 - 1)^2 + x2^2, (x1 + 1)^2 + x2^2) = (|x1| + 1)^2 + x2^2: min 1 at the origin."""
    return np.array([(x[0] - 1) ** 2 + x[1] ** 2, (x[0] + 1) ** 2 + x[1] ** 2])


@pytest.mark.parametrize("method", ["sqp", "pattern"])
def test_inequality_and_equality_constraints_are_respected(method):
    # x1 <= -0.2 and x2 = 0.5 both bind: x* = (-0.2, 0.5), f* = 1.2^2 + 0.5^2 = 1.69
    res = solve_minmax(_two_wells, [-1.5, 1.5], bounds=[(-3, 3), (-3, 3)], method=method,
                       ineq=lambda x: np.array([x[0] + 0.2]), eq=lambda x: np.array([x[1] - 0.5]))
    tol = 1e-6 if method == "sqp" else 1e-2
    assert res.fun == pytest.approx(1.69, abs=tol)
    assert res.x == pytest.approx([-0.2, 0.5], abs=tol)
    assert res.maxcv <= 1e-6
    assert res.x[0] + 0.2 <= 1e-6 and abs(res.x[1] - 0.5) <= 1e-6


@pytest.mark.parametrize("method", ["sqp", "pattern"])
def test_bounds_are_respected_exactly_at_every_evaluation(method):
    p = PROBLEMS["CB2"]  # optimum x1 = 1.139, cut off by the bound x1 <= 1
    bounds = [(-2.0, 1.0), (-2.0, 3.0)]
    fun = Recorder(p.fun)
    res = solve_minmax(fun, p.x0, bounds=bounds, method=method)
    pts = np.array(fun.points)
    lower, upper = np.array(bounds).T
    assert np.all(pts >= lower) and np.all(pts <= upper)
    assert res.x[0] == pytest.approx(1.0, abs=1e-6 if method == "sqp" else 1e-3)
    # CB2 is convex, so the optimum lies on the bound x1 = 1: a 1-D reference along it
    along = minimize_scalar(lambda v: p.value([1.0, v]), bounds=(-2.0, 3.0), method="bounded",
                            options={"xatol": 1e-10})
    assert res.fun == pytest.approx(along.fun, abs=1e-6 if method == "sqp" else 1e-3)


def test_x0_on_a_bound_steps_inwards():
    fun = Recorder(_two_wells)
    res = solve_minmax(fun, [0.5, 0.0], bounds=[(-1.0, 0.5), (0.0, 1.0)])
    assert res.fun == pytest.approx(1.0, abs=1e-8)
    pts = np.array(fun.points)
    assert pts[:, 0].max() <= 0.5 and pts[:, 1].min() >= 0.0


@pytest.mark.parametrize("method", ["sqp", "pattern"])
def test_a_variable_fixed_by_its_bounds_stays_fixed(method):
    fun = Recorder(_two_wells)
    res = solve_minmax(fun, [0.5, 0.3], bounds=[(0.5, 0.5), (-1.0, 1.0)], method=method)
    assert all(x[0] == 0.5 for x in fun.points)
    assert res.fun == pytest.approx(1.5**2, abs=1e-6 if method == "sqp" else 1e-4)  # x2 -> 0
    assert res.success


def _fragile_two_wells(x):
    """_two_wells, but raising for x1 > 0.5 and NaN for x2 > 0.5."""
    if x[0] > 0.5:
        raise RuntimeError("simulation diverged")
    f = _two_wells(x)
    return f if x[1] <= 0.5 else np.array([np.nan, f[1]])


@pytest.mark.parametrize("method", ["sqp", "pattern"])
def test_failed_evaluations_get_the_failure_value_and_the_solve_goes_on(method):
    # at x0 the forward-difference points fail: the sqp Jacobian must take the other side
    res = solve_minmax(_fragile_two_wells, [0.5, 0.5], bounds=[(-2, 2), (-2, 2)], method=method)
    assert res.nfail >= 1
    assert res.fun == pytest.approx(1.0, abs=1e-6 if method == "sqp" else 1e-2)
    assert res.x == pytest.approx([0.0, 0.0], abs=1e-3 if method == "sqp" else 1e-1)
    assert res.success


def _nan_at_start(x):
    """max((x1 - 1)^2 + x2^2, x2): min 0 at (1, 0); a NaN entry at the start point x1 = 0.5."""
    f = np.array([(x[0] - 1) ** 2 + x[1] ** 2, x[1]])
    return np.array([np.nan, f[1]]) if x[0] == 0.5 else f


@pytest.mark.parametrize("method", ["sqp", "pattern"])
def test_a_failed_start_point_does_not_stop_the_search(method):
    res = solve_minmax(_nan_at_start, [0.5, 0.3], bounds=[(0.0, 2.0), (-1.0, 1.0)], method=method)
    assert res.nfail >= 1 and res.success
    assert res.fun == pytest.approx(0.0, abs=1e-6 if method == "sqp" else 1e-2)


def test_failure_value_replaces_only_the_non_finite_entries():
    seen = []

    def batch(xs):
        seen.extend(xs)
        return [np.array([np.nan, 1.0])] if len(seen) == 1 else [np.array([1.0, 1.0]) for _ in xs]

    options = {"batch": batch, "failure_value": 123.0, "max_evals": 1}
    res = solve_minmax(lambda x: None, [0.0], options=options)
    assert res.f == pytest.approx([123.0, 1.0])
    assert res.nfail == 1 and res.fun == 123.0


def test_failing_start_returns_a_result_not_an_exception():
    def broken(x):
        raise ValueError("no trim")

    res = solve_minmax(broken, [1.0, 2.0])
    assert not res.success and res.nfev == 1 and "no start" in res.message


def test_nfev_counts_calls_and_the_budget_holds():
    p = PROBLEMS["Wong1"]
    fun = Recorder(p.fun)
    res = solve_minmax(fun, p.x0, options={"max_evals": 30})
    assert res.nfev == fun.calls <= 30
    assert not res.success and "max_evals" in res.message
    assert res.fun <= p.value(p.x0)  # the best point found so far comes back
    # points are cached: no x is passed to the objectives twice
    assert len({x.tobytes() for x in fun.points}) == fun.calls


@pytest.mark.parametrize(("scheme", "per_jacobian"), [("forward", 1), ("central", 2)])
def test_one_objectives_call_per_perturbed_point_and_one_batch_per_jacobian(scheme, per_jacobian):
    p = PROBLEMS["Rosen-Suzuki"]
    sizes = []

    def batch(xs):
        sizes.append(len(xs))
        return [p.fun(x) for x in xs]

    res = solve_minmax(p.fun, p.x0, options={"batch": batch, "fd_scheme": scheme})
    assert res.success and relative_error(p, res.fun) <= SQP_TOL
    assert max(sizes) == p.n  # the n perturbed points of one side of a Jacobian go together
    assert sum(sizes) == res.nfev
    # each Jacobian (n or 2 n points) plus at most a few line-search points per iteration
    assert res.nfev <= (per_jacobian * p.n + 3) * (res.nit + 1)


def test_parallel_jobs_give_the_serial_result():
    p = PROBLEMS["CB2"]
    serial = solve_minmax(p.fun, p.x0)
    parallel = solve_minmax(p.fun, p.x0, options={"jobs": 2})
    assert np.array_equal(serial.x, parallel.x) and serial.nfev == parallel.nfev


@pytest.mark.parametrize("method", ["sqp", "pattern"])
def test_two_calls_give_identical_results(method):
    p = PROBLEMS["MAD1"]
    a = solve_minmax(p.fun, p.x0, bounds=p.box, ineq=p.ineq, method=method)
    b = solve_minmax(p.fun, p.x0, bounds=p.box, ineq=p.ineq, method=method)
    assert np.array_equal(a.x, b.x) and a.nfev == b.nfev


def test_pattern_nomad_params_reach_nomad():
    p = PROBLEMS["CB2"]
    calls = []
    for params in (["MAX_ITERATIONS 3"], ["MAX_ITERATIONS 6"], []):
        fun = Recorder(p.fun)
        res = solve_minmax(fun, p.x0, bounds=p.box, method="pattern", options={"nomad_params": params})
        assert ("Maximum number of iterations reached" in res.message) == bool(params), res.message
        assert res.nfev == fun.calls
        calls.append(fun.calls)
    assert calls[0] < calls[1] < calls[2]  # the iteration budget, not the convergence test, stopped the first two


def test_pattern_seed_changes_the_search():
    p = PROBLEMS["CB2"]
    a = solve_minmax(p.fun, p.x0, bounds=p.box, method="pattern", options={"seed": 0})
    b = solve_minmax(p.fun, p.x0, bounds=p.box, method="pattern", options={"seed": 7})
    assert not (np.array_equal(a.x, b.x) and a.nfev == b.nfev)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"options": {"max_eval": 10}}, "'max_eval'"),
        ({"method": "simplex"}, "unknown method 'simplex'"),
        ({"bounds": [(2.0, 3.0), (-1.0, 1.0)]}, r"x0\[0\] = 1.0 lies outside"),
        ({"bounds": [(0.0, 3.0)]}, "1 entries for 2 variables"),
        ({"bounds": [(0.0, 3.0), (1.0, -1.0)]}, r"bounds of x\[1\]"),
        ({"options": {"fd_scheme": "backward"}}, "fd_scheme"),
        ({"method": "pattern", "bounds": [(0.0, 3.0), (-1.0, 1.0)], "options": {"nomad_params": ["MAX_BB_EVAL 40"]}},
         "use the option 'max_evals'"),
        ({"options": {"nomad_params": ["DIRECTION_TYPE GPS"]}}, "option of 'pattern'"),
        ({"method": "pattern", "options": {"restarts": 2}}, "option of 'sqp'"),
        ({"options": {"maxiter": 2.5}}, "maxiter must be an integer"),
    ],
)
def test_bad_inputs_give_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        solve_minmax(_two_wells, [1.0, 0.0], **kwargs)


def test_failed_evaluations_are_reported_in_the_message():
    def f(x):
        if x[0] > 0.5:
            raise RuntimeError("boom")
        return [(x[0] - 1.0) ** 2, x[1] ** 2]

    res = solve_minmax(f, [0.0, 0.3], bounds=[(-1.0, 1.0), (-1.0, 1.0)], options={"max_evals": 60})
    assert res.nfail > 0
    assert f"({res.nfail} failed evaluations; first error: RuntimeError: boom)" in res.message
    assert res.x[0] <= 0.5  # it stayed out of the failing region
