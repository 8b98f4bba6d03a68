"""``sqp``: SciPy's SLSQP on the epigraph form of the min-max problem, guarded against jumps.

Minimise alpha over (x, alpha) s.t. ``f_i(x) <= alpha``, ``ineq(x) <= 0``, ``eq(x) = 0`` and the
bounds, with finite-difference Jacobians computed here: ONE call of ``objectives`` per perturbed point
feeds every constraint row, the points of one Jacobian go out as one batch, and every evaluation is
cached by x (SLSQP asks for the same point several times).

Why plain SLSQP did not converge on the flutter set-up (4 gains, 30 objectives, 300 calls),
measured on ``setups/flutter_damping.yaml`` step 1: the finite differences were fine (forward and
central differences agree to 4 digits for steps 1e-4 to 1e-10) and no SLSQP run ended on the
iteration limit. Every SLSQP run "converged" at alpha = 23: on a plateau of DAMP, whose damping
ratio is exactly -1 for a real unstable pole however unstable, so c^ = (0.15 + 1) / 0.05 = 23 with a
zero gradient, a Karush-Kuhn-Tucker point of the epigraph problem. SLSQP got there by long steps:
its L1 merit function weights each constraint ``f_i <= alpha`` by that constraint's multiplier
estimate, so an objective inactive at the iterate (multiplier 0) can jump from below alpha to 23
without the merit function noticing; and the criteria have cliffs (OMEGA counts only poles with
damping below 0.5: a pole crossing that line moved c^ from 0.0 to 2.21 within 1e-6 in z). The
restarts from the best point set off on the same kind of step. The best point seen was returned,
but after 300 calls it depended on where the wandering happened to pass, hence on the order of the
tunables (0.32 to 0.69 over 6 orders).

The guard here: each accepted SLSQP iterate is compared with the start of the current SLSQP run; if
its min-max value is worse by more than ``jump`` max(1, |start|) (without gaining feasibility), the
run is stopped and SLSQP restarts from the best evaluated point inside a box (a trust region) of half
the offending step around it, intersected with the bounds; a run that converges on the edge of its
box restarts from its end point with the box doubled. The box never grows past the bounds; below
``1e3 fd_step`` it ends the solve (status ``stopped``: a discontinuity next to the point). On smooth
problems no jump occurs and the guard costs nothing. A discontinuous criterion still limits what any
gradient method can do: multi-start (option ``starts``) is the remedy for the basins it separates.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.optimize import minimize

from mops.solvers.base import (Capabilities, Option, Outcome, Status, non_negative_int, number, one_of, positive,
                               positive_int)
from mops.solvers.points import BudgetExhausted, Point, PointEvaluator, Vector

__all__ = ["SQP", "SOLVER"]


class _Jump(Exception):
    """An accepted SLSQP iterate much worse than the start of its run."""

    def __init__(self, point: Point):
        self.point = point


class _Jacobians:
    """Finite-difference Jacobians of (f, g, h) w.r.t. x, one batch of perturbed points per x."""

    def __init__(self, ev: PointEvaluator, fd_step: float, scheme: str):
        self.ev, self.fd_step, self.central = ev, fd_step, scheme == "central"
        self.cache: dict[bytes, tuple[Vector, Vector, Vector]] = {}
        self.lower, self.upper = ev.lower, ev.upper  # the current box (a trust region within the bounds)

    def __call__(self, x: Vector) -> tuple[Vector, Vector, Vector]:
        x = self.ev.clip(x)
        key = x.tobytes()
        if key not in self.cache:
            self.cache[key] = self._compute(x)
        return self.cache[key]

    def _steps(self, x: Vector) -> Vector:
        """Signed steps h_j = fd_step max(1, |x_j|): forward, backward where the upper bound is too
        close, else the wider side shortened to fit (0 for a variable fixed by its bounds)."""
        h = self.fd_step * np.maximum(1.0, np.abs(x))
        up, down = self.ev.upper - x, x - self.ev.lower
        squeezed = np.where(up >= down, up, -down)
        return np.where(h <= up, h, np.where(h <= down, -h, squeezed))

    def _compute(self, x: Vector) -> tuple[Vector, Vector, Vector]:
        base = self.ev.one(x)
        n = x.size
        steps = self._steps(x)
        eye = np.eye(n)
        plus = self.ev.many([x + steps[j] * eye[j] for j in range(n)])
        minus = self.ev.many([x - steps[j] * eye[j] for j in range(n)]) if self.central else [base] * n
        columns = []
        for j in range(n):
            a = plus[j] if not plus[j].failed or base.failed else base
            b = minus[j] if not minus[j].failed else base
            if a is base and b is base:  # the forward point failed: try the other side, once
                b = self.ev.one(x - steps[j] * eye[j])
                b = base if b.failed else b
            columns.append(_difference(a, b, j))
        jac = np.column_stack(columns)
        m, p, _ = self.ev.sizes
        return jac[:m], jac[m:m + p], jac[m + p:]


def _difference(a: Point, b: Point, j: int) -> Vector:
    """d(f, g, h)/dx_j from two points that differ in x_j (zero if they do not)."""
    dx = a.x[j] - b.x[j]
    if dx == 0:
        return np.zeros(a.f.size + a.g.size + a.h.size)
    return (np.concatenate((a.f, a.g, a.h)) - np.concatenate((b.f, b.g, b.h))) / dx


class SQP:
    """The ``sqp`` back-end (module docstring)."""

    name = "sqp"
    capabilities = Capabilities(needs_finite_bounds=False, handles_equalities=True, deterministic=True)
    options: Mapping[str, Option] = {
        "ftol": Option(1e-8, "SLSQP tolerance on alpha, relative to max(1, |max f|) at the run's start", positive),
        "maxiter": Option(200, "SLSQP iterations per run", positive_int),
        "restarts": Option(3, "SLSQP restarts from the best point after an abnormal stop or a plateau",
                           non_negative_int),
        "fd_step": Option(math.sqrt(np.finfo(float).eps),
                          "relative finite-difference step, h_j = fd_step max(1, |x_j|)", positive),
        "fd_scheme": Option("forward", "'forward' (n calls per Jacobian) or 'central' (2 n)",
                            one_of("forward", "central")),
        "jump": Option(5.0, "an iterate worse than its run's start by jump max(1, |start|) restarts "
                            "SLSQP in a box of half that step", lambda v: positive(number(v))),
    }

    @staticmethod
    def default_max_evals(n: int) -> int:
        """200 (n + 1) calls, restarts included: two SLSQP runs of SciPy's default 100 iterations with
        forward differences (the SPIRAL problem of ``mops bench minmax`` takes 342 calls at n = 2)."""
        return 200 * (n + 1)

    def solve(self, ev: PointEvaluator, x0: Vector, opts: Mapping[str, Any]) -> Outcome:
        """SLSQP runs from x0, restarted from the best point (module docstring)."""
        n = x0.size
        m, p, q = ev.sizes
        jacobians = _Jacobians(ev, float(opts["fd_step"]), str(opts["fd_scheme"]))
        feas_tol, jump = float(opts["feas_tol"]), float(opts["jump"])
        min_radius = 1e3 * float(opts["fd_step"])
        unit_alpha = np.eye(n + 1)[-1]

        def ineq_fun(z: Vector) -> Vector:  # SLSQP convention: >= 0 is feasible
            pt = ev.one(z[:n])
            return np.concatenate((z[-1] - pt.f, -pt.g))

        def ineq_jac(z: Vector) -> Vector:
            jf, jg, _ = jacobians(z[:n])
            return np.block([[-jf, np.ones((m, 1))], [-jg, np.zeros((p, 1))]])

        constraints = [{"type": "ineq", "fun": ineq_fun, "jac": ineq_jac}]
        if q:
            constraints.append({"type": "eq", "fun": lambda z: ev.one(z[:n]).h,
                                "jac": lambda z: np.hstack((jacobians(z[:n])[2], np.zeros((q, 1))))})
        nit, status, message = 0, Status.STOPPED, ""
        start, radius, restarts = ev.one(x0), math.inf, int(opts["restarts"])
        while True:
            lower = np.maximum(ev.lower, start.x - radius * np.maximum(1.0, np.abs(start.x)))
            upper = np.minimum(ev.upper, start.x + radius * np.maximum(1.0, np.abs(start.x)))
            bounds = [(lo if np.isfinite(lo) else None, hi if np.isfinite(hi) else None)
                      for lo, hi in zip(lower, upper)] + [(None, None)]
            acc = float(opts["ftol"]) * max(1.0, abs(start.fun))
            limit = start.fun + jump * max(1.0, abs(start.fun))

            def guard(z: Vector, start: Point = start, limit: float = limit) -> None:
                nonlocal nit
                nit += 1
                pt = ev.one(z[:n])
                if (pt.failed and not start.failed) or (pt.fun > limit and pt.maxcv >= start.maxcv - feas_tol):
                    raise _Jump(pt)

            try:
                res = minimize(lambda z: z[-1], np.append(start.x, start.fun), jac=lambda z: unit_alpha,
                               method="SLSQP", bounds=bounds, constraints=constraints, callback=guard,
                               options={"ftol": acc, "maxiter": int(opts["maxiter"]), "disp": bool(opts["display"])})
            except BudgetExhausted:
                return Outcome(nit, Status.MAX_EVALS, f"max_evals = {opts['max_evals']} calls of objectives reached")
            except _Jump as jumped:
                radius = 0.5 * _distance(jumped.point.x, start.x)
                best = ev.best(feas_tol, since_start=True)
                if radius < min_radius:
                    return Outcome(nit, Status.STOPPED, f"SLSQP: stopped at a jump of max f next to the best point "
                                                        f"(box {radius:.2g}): a discontinuous objective?")
                start = best
                continue
            converged = bool(res.success)
            status, message = (Status.CONVERGED if converged else Status.STOPPED), f"SLSQP: {res.message}"
            end, best = ev.one(res.x[:n]), ev.best(feas_tol, since_start=True)
            on_edge = np.isfinite(radius) and bool(np.any((np.isclose(end.x, lower) & (lower > ev.lower))
                                                          | (np.isclose(end.x, upper) & (upper < ev.upper))))
            if converged and on_edge and (end.x != start.x).any():  # stopped by the box, not by the problem
                start, radius = best, 2 * radius  # best: the end, or a difference point beyond the box's edge
                continue
            if (best.x == start.x).all():  # no progress since the last start
                break
            # a converged end point stands unless an evaluated point is clearly better (plateau, failed start...)
            beaten = end.failed or end.maxcv > feas_tol or best.fun < end.fun - 1e3 * acc
            if converged and not (beaten and not best.failed and best.maxcv <= feas_tol):
                break
            if restarts == 0:
                break
            restarts -= 1
            start = best
        return Outcome(nit, status, message)


def _distance(a: Vector, b: Vector) -> float:
    """Largest coordinate distance, relative to max(1, |b_j|)."""
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))))


SOLVER = SQP()
