"""The minimax problems of mops.solvers.testproblems (the data file) against published numbers and against an
independent reference: CasADi re-implementations written from the Fortran forms (TAFU06, TFFU19,
TAFU22 of TR 798) solved by IPOPT with exact derivatives, for the TEST19 and TEST22 problems; every
problem's published optimum reached by SciPy's SLSQP from the standard start."""

from __future__ import annotations

import json
import pickle

import casadi as ca
import numpy as np
import pytest

from scipy.optimize import minimize

from mops.solvers.testproblems import PROBLEMS, SOURCES, compare_solvers, load_problems, relative_error

# f(x0) printed in TR 798 for the TEST19 problems (standard start points)
PUBLISHED_START_VALUES = {"CB2": 5.41, "CB3": 20.0, "DEM": 6.0, "QL": 56.0, "LQ": 1.0, "Mifflin1": -0.8,
                          "Rosen-Suzuki": 0.0}


def reference_components(name: str, x: ca.SX) -> list:
    """The component functions as CasADi expressions, transcribed in the Fortran's own grouping."""
    x1, x2 = x[0], x[1]
    if name == "CB2":
        return [x1 * x1 + (x2 * x2) ** 2, 8 - 4 * (x1 + x2) + x1 * x1 + x2 * x2, 2 * ca.exp(x2 - x1)]
    if name == "CB3":
        return [(x1 * x1) ** 2 + x2 * x2, 8 - 4 * (x1 + x2) + x1 * x1 + x2 * x2, 2 * ca.exp(x2 - x1)]
    if name == "DEM":
        return [5 * x1 + x2, -5 * x1 + x2, x1 * x1 + x2 * x2 + 4 * x2]
    if name == "QL":
        return [x1 * x1 + x2 * x2, x1 * x1 + x2 * x2 - 40 * x1 - 10 * x2 + 40,
                x1 * x1 + x2 * x2 - 10 * x1 - 20 * x2 + 60]
    if name == "LQ":
        return [-x1 - x2, x1 * x1 + x2 * x2 - x1 - x2 - 1]
    if name == "Mifflin1":
        return [-x1, 20 * x1 * x1 + 20 * x2 * x2 - x1 - 20]
    if name == "Rosen-Suzuki":
        x3, x4 = x[2], x[3]
        sq = [x1 * x1, x2 * x2, x3 * x3, x4 * x4]
        f = sq[0] + sq[1] + 2 * sq[2] + sq[3] - 5 * (x1 + x2) - 21 * x3 + 7 * x4
        return [f, f + 10 * (sum(sq) + x1 - x2 + x3 - x4 - 8),
                f + 10 * (sq[0] + 2 * sq[1] + sq[2] + 2 * sq[3] - x1 - x4 - 10),
                f + 10 * (sq[0] + sq[1] + sq[2] + 2 * x1 - x2 - x4 - 5)]
    if name == "Wong1":
        x3, x4, x5, x6, x7 = (x[i] for i in range(2, 7))
        f = ((x1 - 10) ** 2 + 5 * (x2 - 12) ** 2 + x3**4 + 3 * (x4 - 11) ** 2 + 10 * x5**6 + 7 * x6**2
             + x7**4 - 4 * x6 * x7 - 10 * x6 - 8 * x7)
        return [f, f + 10 * (2 * x1**2 + 3 * x2**4 + x3 + 4 * x4**2 + 5 * x5 - 127),
                f + 10 * (7 * x1 + 3 * x2 + 10 * x3**2 + x4 - x5 - 282),
                f + 10 * (23 * x1 + x2**2 + 6 * x6**2 - 8 * x7 - 196),
                f + 10 * (4 * x1**2 + x2**2 - 3 * x1 * x2 + 2 * x3**2 + 5 * x6 - 11 * x7)]
    if name == "MAD1":
        return [x1**2 + x2**2 + x1 * x2 - 1, ca.sin(x1), -ca.cos(x2)]
    if name == "MAD4":
        return [-ca.exp(x1 - x2), ca.sinh(x1 - 1) - 1, -ca.log(x2) - 1]
    raise KeyError(name)


REFERENCED = ["CB2", "CB3", "DEM", "QL", "LQ", "Mifflin1", "Rosen-Suzuki", "Wong1", "MAD1", "MAD4"]

# TILD22's linear constraints as (row a, lower bound on a.x)
REFERENCE_LINEAR = {"MAD1": ([1.0, 1.0], 0.5), "MAD4": ([0.05, -1.0], -0.5)}


def reference_solution(name: str) -> tuple[np.ndarray, float]:
    """IPOPT on the epigraph form with exact derivatives, from the standard start point."""
    p = PROBLEMS[name]
    x, alpha = ca.SX.sym("x", p.n), ca.SX.sym("alpha")
    g = [fi - alpha for fi in reference_components(name, x)]
    lbg, ubg = [-ca.inf] * len(g), [0.0] * len(g)
    if name in REFERENCE_LINEAR:
        a, lo = REFERENCE_LINEAR[name]
        g.append(a[0] * x[0] + a[1] * x[1])
        lbg.append(lo)
        ubg.append(ca.inf)
    lbx, ubx = [-ca.inf] * (p.n + 1), [ca.inf] * (p.n + 1)
    if name == "MAD4":
        lbx[1] = 0.01  # TILD22: x2 >= 0.01
    solver = ca.nlpsol("ref", "ipopt", {"x": ca.vertcat(x, alpha), "f": alpha, "g": ca.vertcat(*g)},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-12,
                        "ipopt.sb": "yes"})
    sol = solver(x0=[*p.x0, p.value(p.x0)], lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    assert solver.stats()["success"]
    z = np.array(sol["x"]).ravel()
    return z[:-1], float(z[-1])


@pytest.mark.parametrize("name", list(PUBLISHED_START_VALUES))
def test_start_values_match_the_report(name):
    p = PROBLEMS[name]
    assert p.value(p.x0) == pytest.approx(PUBLISHED_START_VALUES[name], abs=1e-12)


@pytest.mark.parametrize("name", [n for n, p in PROBLEMS.items() if p.xstar is not None])
def test_published_minimiser_gives_fstar(name):
    p = PROBLEMS[name]  # xstar is printed to about 7 digits: its value agrees to that rounding
    assert relative_error(p, p.value(p.xstar)) <= 1e-6


@pytest.mark.parametrize("name", REFERENCED)
def test_components_agree_with_the_reference_transcription(name):
    p = PROBLEMS[name]
    x = ca.SX.sym("x", p.n)
    reference = ca.Function("f", [x], [ca.vertcat(*reference_components(name, x))])
    rng = np.random.default_rng(0)
    for _ in range(20):
        point = p.x0 + rng.uniform(-1.0, 1.0, p.n)
        if name == "MAD4":
            point[1] = abs(point[1]) + 0.01
        assert p.fun(point) == pytest.approx(np.array(reference(point)).ravel(), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("name", REFERENCED)
def test_fstar_is_the_reference_optimum_and_the_box_holds_it(name):
    p = PROBLEMS[name]
    x_ref, f_ref = reference_solution(name)
    assert relative_error(p, f_ref) <= 1e-6
    assert p.value(x_ref) == pytest.approx(f_ref, abs=1e-7)
    if p.ineq is not None:
        assert np.max(p.ineq(x_ref)) <= 1e-8
    lower, upper = np.array(p.box).T
    assert np.all((lower <= p.x0) & (p.x0 <= upper))
    assert np.all((lower <= x_ref) & (x_ref <= upper))
    if p.bounds is not None:
        bl, bu = np.array(p.bounds).T
        assert np.all((bl <= lower) & (upper <= bu))  # the box lies inside the problem's bounds


@pytest.mark.parametrize("name", list(PROBLEMS))
def test_published_optimum_is_reached_from_the_standard_start(name):
    # a transcription error in a component would move the optimum off the published value
    p = PROBLEMS[name]
    cons = [{"type": "ineq", "fun": lambda z: z[-1] - p.fun(z[:-1])}]
    if p.ineq is not None:
        cons.append({"type": "ineq", "fun": lambda z: -p.ineq(z[:-1])})
    bounds = None if p.bounds is None else [*p.bounds, (None, None)]
    res = minimize(lambda z: z[-1], np.append(p.x0, p.value(p.x0)), method="SLSQP", bounds=bounds,
                   constraints=cons, options={"ftol": 1e-14, "maxiter": 2000})
    assert relative_error(p, p.value(res.x[:-1])) <= 2e-7, (p.value(res.x[:-1]), p.fstar)
    lower, upper = np.array(p.box).T
    assert np.all((lower <= p.x0) & (p.x0 <= upper)) and np.all((lower <= res.x[:-1]) & (res.x[:-1] <= upper))
    assert p.source.split()[0] in SOURCES


def test_absolute_value_problems_take_both_signs(tmp_path):
    spec = {"sources": {"S": "a source"}, "problems": [
        {"name": "line", "source": "S", "x0": [1.0], "fstar": 0.0, "abs": True, "data": {"t": [0.0, 2.0]},
         "f": ["x1 - t"]},
        {"name": "plain", "source": "S", "x0": [1.0], "fstar": 0.0, "data": {"t": [0.0, 2.0]}, "f": ["x1 - t"]}]}
    path = tmp_path / "p.json"
    path.write_text(json.dumps(spec))
    problems, sources = load_problems(path)
    assert sources == {"S": "a source"}
    assert problems["line"].fun(np.array([0.5])).tolist() == [0.5, -1.5, -0.5, 1.5]
    assert problems["line"].value(np.array([0.5])) == 1.5 and problems["plain"].value(np.array([0.5])) == 0.5


def test_problems_pickle_for_worker_processes():
    for p in PROBLEMS.values():
        again = pickle.loads(pickle.dumps(p.fun))
        assert np.array_equal(again(p.x0 + 0.1), p.fun(p.x0 + 0.1))


def test_compare_solvers_rows_and_totals():
    subset = {k: PROBLEMS[k] for k in ("CB2", "MAD1")}
    out = compare_solvers(subset)
    assert out["problems"] == 2 and [r["problem"] for r in out["rows"]] == ["CB2", "MAD1"]
    for k in ("sqp", "pattern", "baseline"):
        assert out["methods"][k]["problems"] == 2
        assert out["methods"][k]["evaluations"] == sum(r[f"{k}_calls"] for r in out["rows"])
        assert out["methods"][k]["solved"] == sum(r[f"{k}_solved"] for r in out["rows"])
    assert all(r["sqp_solved"] and r["sqp_error"] <= 1e-4 for r in out["rows"])
    assert all(r["baseline_calls"] > 0 for r in out["rows"])
