"""Guaranteed pole-region criteria over a box of real parameters, from structured singular value bounds.

The uncertain closed loop is an LFT in the normalised parameters delta in [-1, 1]^n (:class:`UncertainLoop`):

    x' = A(delta) x,   A(delta) = a + b Delta (I - d Delta)^-1 c,   Delta = blockdiag(delta_k I_{sizes[k]}).

A pole of A(delta) lies at s exactly when det(I - M(s) Delta) = 0 with M(s) = d + c (s I - a)^-1 b, so
no parameter combination in the box puts a pole on a line of the s-plane (the sector line of a damping
bound, the vertical line of a real-part bound) when mu_Delta(M(s)) < 1 all along it (thesis Sec. 5.5,
eq. 5.36; Zhou, Doyle, Glover 1996, Ch. 11). With the nominal poles inside, the poles of every model in
the box then stay inside (they move continuously).

Upper bounds of mu at one point: :func:`mu_upper_ab13md` (SLICOT AB13MD, the D-G bound of Fan, Tits and
Doyle 1991 with 1x1 real blocks: a repeated parameter as independent copies, valid but more
conservative) and :func:`mu_upper_dg` (the same D-G scaling LMI with full scalings on each repeated
block, which keeps the repetition; cvxpy with CLARABEL). Between points, :func:`certify_line` leaves no
gap: each interval of the line is itself an LFT of a real scalar (s = s_m + h u delta_s with delta_s in
[-1, 1], or 1/(s - s0) over the tail up to infinity), appended as an n-fold real block to the structure,
so an interval bound below 1 certifies every point of the interval (the frequency-as-uncertainty idea of
Ferreres and Biannic, 1998); intervals whose bound fails are halved.

Lower end of the bracket (``found``): a search of the box for the worst criterion value on the LFT,
a value that model attains (:func:`worst_damping`).
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.optimize

__all__ = ["UncertainLoop", "BoundaryLine", "mu_upper_ab13md", "mu_upper_dg", "dg_certifies", "boundary_matrix",
           "certify_line", "LineCertificate", "damping_of", "worst_damping", "guaranteed_damping",
           "guaranteed_max_real_part", "max_real_part_of", "worst_max_real_part", "stability_margin", "RobustBound",
           "robust_damping", "sector_mu"]

MAX_SPLITS = 10  # halvings of a line interval before the certificate is refused
COUPLING_TOL = 1e-6  # relative size below which a coupling counts as none (trim residuals, rounding)
LEVEL_MARGIN = 1e-9  # certified: interval bound below 1 - LEVEL_MARGIN
REFINED = 5  # best starting points of the box search refined locally
LOCAL_SEARCH = (("L-BFGS-B", {"ftol": 1e-12, "gtol": 1e-10}), ("Powell", {"xtol": 1e-8}),
                ("L-BFGS-B", {"ftol": 1e-12, "gtol": 1e-10}))  # the local searches, in turn, from each


@dataclass(frozen=True)
class UncertainLoop:
    """A(delta) = a + b Delta (I - d Delta)^-1 c (module doc); channels grouped by parameter in ``names``
    order, parameter k on ``sizes[k]`` channels; ``states`` name the rows of ``a`` (SI, rad)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    sizes: tuple[int, ...]
    names: tuple[str, ...]
    states: tuple[str, ...] = ()

    @classmethod
    def of(cls, other: object) -> UncertainLoop:
        """The same loop from any object with these attributes."""
        return cls(**{f.name: getattr(other, f.name) for f in dataclasses.fields(cls)})

    def matrix(self, delta: Sequence[float]) -> np.ndarray:
        """A(delta) for delta by parameter (normalised, in [-1, 1])."""
        Delta = np.diag(np.repeat(np.asarray(delta, dtype=float), self.sizes))
        m = Delta.shape[0]
        return self.a + self.b @ Delta @ np.linalg.solve(np.eye(m) - self.d @ Delta, self.c)

    def scaled(self, k: float) -> UncertainLoop:
        """The loop over the box scaled by k (delta in [-k, k]^n)."""
        return dataclasses.replace(self, b=k * self.b, d=k * self.d)

    def subsystem(self, keep: Sequence[int]) -> UncertainLoop:
        """The loop restricted to the states ``keep`` (indices)."""
        keep = list(keep)
        return dataclasses.replace(self, a=self.a[np.ix_(keep, keep)], b=self.b[keep], c=self.c[:, keep],
                                   states=tuple(self.states[i] for i in keep) if self.states else ())

    def coupled_to(self, names: Sequence[str]) -> UncertainLoop:
        """The subsystem of the states that both reach and are reached from one of the named states in the
        loop's graph (the entries of |a| + |b| |c|, balanced by a diagonal similarity, above COUPLING_TOL of
        the largest): the others form blocks of a triangular form whose poles
        do not depend on delta and whose modes have no participation in the named states."""
        n = self.a.shape[0]
        coupling, _ = scipy.linalg.matrix_balance(np.abs(self.a) + np.abs(self.b) @ np.abs(self.c), permute=False)
        adj = coupling > COUPLING_TOL * coupling.max()
        seeds = [self.states.index(s) for s in names if s in self.states]
        if not seeds:
            raise ValueError(f"none of the states {list(names)} is in the loop")

        def closure(graph: np.ndarray) -> set[int]:
            seen, todo = set(seeds), list(seeds)
            while todo:
                i = todo.pop()
                for j in np.flatnonzero(graph[:, i]):
                    if j not in seen:
                        seen.add(int(j))
                        todo.append(int(j))
            return seen

        keep = sorted(closure(adj) & closure(adj.T))
        return self if len(keep) == n else self.subsystem(keep)


@dataclass(frozen=True)
class BoundaryLine:
    """The half-line s(t) = origin + direction t, t >= 0, of a pole region's boundary (its mirror image
    below the real axis is covered by symmetry: the matrices are real)."""

    origin: complex
    direction: complex

    @classmethod
    def damping(cls, zeta: float) -> BoundaryLine:
        """The sector line of damping ``zeta`` [-]: s = t (-zeta + j sqrt(1 - zeta^2))."""
        return cls(0j, complex(-zeta, np.sqrt(1.0 - zeta * zeta)))

    @classmethod
    def real_part(cls, sigma: float) -> BoundaryLine:
        """The vertical line Re s = ``sigma`` [rad/s]."""
        return cls(complex(sigma, 0.0), 1j)

    def point(self, t: float) -> complex:
        """s(t)."""
        return self.origin + self.direction * t

    def inside(self, poles: np.ndarray) -> bool:
        """Every pole strictly on the side of the line away from the right half-plane."""
        # rotate the line onto the imaginary axis: inside is Re < 0 after rotation
        upper = np.asarray(poles).real + 1j * np.abs(np.asarray(poles).imag)  # the mirror line covers the rest
        return bool(np.all(((upper - self.origin) / (self.direction / 1j)).real < 0.0))


def mu_upper_ab13md(M: np.ndarray, sizes: Sequence[int]) -> float:
    """Upper bound of mu [-] of the complex matrix M for real scalar blocks of ``sizes``, each repeated
    block as independent 1x1 real blocks (SLICOT AB13MD)."""
    from slycot import ab13md  # noqa: PLC0415 - optional binary dependency, loaded on use

    n = int(sum(sizes))
    if n == 1:
        z = complex(np.asarray(M).ravel()[0])
        return abs(z) if abs(z.imag) <= 1e-12 * max(abs(z), 1e-300) else 0.0
    bound, *_ = ab13md(np.asarray(M, dtype=complex), np.ones(n, dtype=int), np.ones(n, dtype=int))
    return float(bound)


class _DGLmi:
    """The D-G scaling LMI of ``M`` for real scalar blocks of ``sizes`` (``full``: which blocks keep their
    repetition with full scalings), built once with beta^2 as a cvxpy parameter: each :meth:`certifies`
    solves it again at another beta from the same canonical form (cvxpy's DPP cache: about 4 ms a solve
    against 70 to 90 ms for a problem built anew, the same problem data either way)."""

    def __init__(self, M: np.ndarray, sizes: Sequence[int], full: Sequence[bool]):
        import cvxpy as cp  # noqa: PLC0415 - optional dependency, loaded on use

        n = M.shape[0]
        self._beta2 = cp.Parameter(nonneg=True)
        D = cp.Variable((n, n), hermitian=True)
        G = cp.Variable((n, n), hermitian=True)
        cons = []
        start = 0
        mask = np.zeros((n, n), dtype=bool)
        for size, f in zip(sizes, full, strict=True):
            sl = slice(start, start + size)
            if f:
                mask[sl, sl] = True
            else:
                mask[np.arange(start, start + size), np.arange(start, start + size)] = True
            start += size
        off = np.argwhere(~mask)
        if len(off):
            cons += [D[off[:, 0], off[:, 1]] == 0, G[off[:, 0], off[:, 1]] == 0]
        Mc = cp.Constant(M)
        lhs = Mc.H @ D @ Mc + 1j * (G @ Mc - Mc.H @ G) - self._beta2 * D
        eps = 1e-7
        cons += [D >> np.eye(n), 0.5 * (lhs + lhs.H) << -eps * np.eye(n), cp.abs(D) <= 1e7]
        self._problem = cp.Problem(cp.Minimize(0), cons)

    def certifies(self, beta: float) -> bool:
        """True if the LMI is feasible at ``beta``: mu(M) < beta proven (CLARABEL). A solution CLARABEL calls
        inaccurate (near the bound, where a bisection spends its last steps) proves nothing: False, without
        cvxpy's warning about it."""
        import cvxpy as cp  # noqa: PLC0415

        self._beta2.value = beta * beta
        try:
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", "Solution may be inaccurate", UserWarning)
                self._problem.solve(solver=cp.CLARABEL)
        except cp.SolverError:
            return False
        return self._problem.status == cp.OPTIMAL


def _dg_lmi(M: np.ndarray, sizes: Sequence[int], full: Sequence[bool] | None) -> _DGLmi:
    return _DGLmi(np.asarray(M, dtype=complex), list(sizes), list(full or [True] * len(sizes)))


def dg_certifies(M: np.ndarray, sizes: Sequence[int], beta: float = 1.0, full: Sequence[bool] | None = None) -> bool:
    """True if the D-G scaling LMI proves mu(M) < ``beta`` for real scalar blocks of ``sizes`` (``full``:
    which blocks keep their repetition with full scalings; default all; cvxpy + CLARABEL)."""
    return _dg_lmi(M, sizes, full).certifies(beta)


def mu_upper_dg(M: np.ndarray, sizes: Sequence[int], full: Sequence[bool] | None = None, rtol: float = 1e-4) -> float:
    """Upper bound of mu [-] by the D-G scaling LMI (:func:`dg_certifies`), bisected on beta to ``rtol``
    (one LMI, solved again at each beta)."""
    lmi = _dg_lmi(M, sizes, full)
    hi = float(np.linalg.norm(M, 2)) * (1 + rtol) + 1e-12
    lo = 0.0
    if not lmi.certifies(hi):
        return hi
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if lmi.certifies(mid):
            hi = mid
        else:
            lo = mid
    return hi


def boundary_matrix(loop: UncertainLoop, s: complex) -> np.ndarray:
    """M(s) = d + c (s I - a)^-1 b."""
    n = loop.a.shape[0]
    return loop.d + loop.c @ np.linalg.solve(s * np.eye(n) - loop.a, loop.b)


def _interval_matrix(loop: UncertainLoop, line: BoundaryLine, t_lo: float, t_hi: float) -> np.ndarray:
    """M over the interval [t_lo, t_hi] of the line (t_hi = inf: the tail) as an LFT in one more real
    scalar delta_s repeated n times: the matrix of the structure (Delta, delta_s I_n) (module doc)."""
    a, b, c, d = loop.a, loop.b, loop.c, loop.d
    n = a.shape[0]
    if np.isfinite(t_hi):  # s = s_m + k delta_s: (s I - a)^-1 = (X + k delta_s)^-1 with X = s_m I - a
        k = line.direction * 0.5 * (t_hi - t_lo)
        Xi = np.linalg.inv(line.point(0.5 * (t_lo + t_hi)) * np.eye(n) - a)
        return np.block([[d + c @ Xi @ b, -k * (c @ Xi)], [Xi @ b, -k * Xi]])
    # tail: 1/(s - s0) = tau / u with tau = tau_m + h delta_s in [0, 1/t_lo]; (s I - a)^-1 = tau (u I - tau a')^-1
    a1 = a - line.origin * np.eye(n)
    u = line.direction
    tau_m = h = 0.5 / t_lo
    Y = np.linalg.inv(u * np.eye(n) - tau_m * a1)
    return np.block([[d + tau_m * c @ Y @ b, h * c @ (tau_m * Y @ a1 + np.eye(n))], [Y @ b, h * Y @ a1]])


@dataclass
class LineCertificate:
    """The outcome of :func:`certify_line`: ``certified`` (mu < 1 proven on the whole line), the point
    upper bounds ``mu`` [-] at the line parameters ``t`` (|s| [rad/s] along a damping line, Im s along a
    vertical line), the largest of them ``peak`` at ``t_peak``, and the number of bound evaluations."""

    certified: bool
    t: np.ndarray
    mu: np.ndarray
    peak: float
    t_peak: float
    evaluations: int = 0
    reason: str = ""


def _grid(loop: UncertainLoop, points: int) -> np.ndarray:
    lam = np.abs(np.linalg.eigvals(loop.a))
    lam = lam[lam > 1e-9]
    lo, hi = (lam.min(), lam.max()) if lam.size else (1.0, 1.0)
    t = np.geomspace(lo / 100.0, hi * 100.0, points)
    return np.unique(np.concatenate([[0.0], t, lam]))


def certify_line(loop: UncertainLoop, line: BoundaryLine, *, points: int = 40, method: str = "hybrid",
                 between: str = "interval") -> LineCertificate:
    """Prove mu(M(s)) < 1 on the whole line (module doc), or find where the bound reaches 1.

    Parameters
    ----------
    loop
        The uncertain loop.
    line
        The boundary half-line.
    points
        Grid points on the line (geometric between 1/100 of the smallest and 100 times the largest
        nominal pole modulus, plus the moduli themselves and t = 0); every interval between them and
        the tail beyond the last are certified as intervals, halved where needed.
    method
        ``ab13md`` (repeated parameters as independent copies), ``dg`` (the LMI keeping repetitions at
        the points) or ``hybrid`` (AB13MD first, the LMI where AB13MD's point bound reaches 1).
    between
        ``interval``: every interval proven as an LFT in the line parameter (module doc; its cost grows
        with the states and channels: minutes for the lateral SCA's 18 states and 15 channels);
        ``refine``: each local maximum of the point bounds on the grid refined by a bounded scalar
        search between its neighbours (xatol 1e-3 relative), certified when every refined maximum and
        the bound at infinity (M = d) stay below 1. This finds a peak between grid points but is no
        proof that none is missed.

    Returns
    -------
    LineCertificate
    """
    poles = np.linalg.eigvals(loop.a)
    t = _grid(loop, points)
    sizes = list(loop.sizes)
    n = loop.a.shape[0]
    count = 0
    mus: dict[float, float] = {}

    def point_mu(tk: float) -> float:
        nonlocal count
        if tk not in mus:
            count += 1
            M = boundary_matrix(loop, line.point(tk))
            mu = mu_upper_ab13md(M, sizes) if method != "dg" else mu_upper_dg(M, sizes)
            if method == "hybrid" and mu >= 1.0 - LEVEL_MARGIN and any(s > 1 for s in sizes):
                count += 1
                mu = min(mu, 1.0 - 2 * LEVEL_MARGIN) if dg_certifies(M, sizes, 1.0 - LEVEL_MARGIN) else mu
            mus[tk] = mu
        return mus[tk]

    for tk in t:
        point_mu(float(tk))
    if not line.inside(poles):
        return _certificate(False, mus, count, "a nominal pole is not inside the region")
    if between == "refine":
        return _refined(loop, sizes, t, mus, point_mu)
    intervals = [(float(t[i]), float(t[i + 1]), 0) for i in range(len(t) - 1)] + [(float(t[-1]), np.inf, 0)]
    while intervals:
        lo, hi, depth = intervals.pop()
        count += 1
        M = _interval_matrix(loop, line, lo, hi)
        if mu_upper_ab13md(M, [*sizes, *([1] * n)]) < 1.0 - LEVEL_MARGIN:
            continue
        if method != "ab13md" and any(s > 1 for s in sizes) and dg_certifies(
                M, [*sizes, n], 1.0 - LEVEL_MARGIN, [True] * len(sizes) + [False]):
            count += 1
            continue
        mid = 2.0 * lo if not np.isfinite(hi) else 0.5 * (lo + hi)
        if point_mu(mid) >= 1.0 - LEVEL_MARGIN:
            return _certificate(False, mus, count, f"point bound {mus[mid]:.4g} at t = {mid:.4g}")
        if depth >= MAX_SPLITS:
            return _certificate(False, mus, count, f"interval [{lo:.4g}, {hi:.4g}] not certified")
        intervals += [(lo, mid, depth + 1), (mid, hi, depth + 1)]
    return _certificate(True, mus, count, "")


def _refined(loop: UncertainLoop, sizes: list[int], t: np.ndarray, mus: dict[float, float],
             point_mu: Callable[[float], float]) -> LineCertificate:
    """The ``between="refine"`` check of :func:`certify_line`."""
    values = [mus[float(tk)] for tk in t]
    for i in range(len(t)):
        left, right = values[i - 1] if i else -np.inf, values[i + 1] if i + 1 < len(t) else -np.inf
        if values[i] < max(left, right):
            continue
        lo, hi = float(t[max(i - 1, 0)]), float(t[min(i + 1, len(t) - 1)])
        if hi > lo:
            scipy.optimize.minimize_scalar(lambda x: -point_mu(float(x)), bounds=(lo, hi), method="bounded",
                                           options={"xatol": 1e-3 * max(hi, 1e-9)})
    at_inf = mu_upper_ab13md(loop.d, sizes) if loop.d.size else 0.0
    peak = max(mus.values())
    if peak >= 1.0 - LEVEL_MARGIN or at_inf >= 1.0 - LEVEL_MARGIN:
        where = min(mus, key=lambda k: -mus[k])
        return _certificate(False, mus, len(mus), f"point bound {max(peak, at_inf):.4g} at t = {where:.4g}")
    return _certificate(True, mus, len(mus), "")


def _certificate(ok: bool, mus: dict[float, float], count: int, reason: str) -> LineCertificate:
    t = np.array(sorted(mus))
    mu = np.array([mus[k] for k in t])
    i = int(np.argmax(mu))
    return LineCertificate(ok, t, mu, float(mu[i]), float(t[i]), count, reason)


def damping_of(a: np.ndarray) -> float:
    """Least damping ratio -Re(lambda)/|lambda| [-] of the eigenvalues of ``a`` (|lambda| <= 1e-8 rad/s left
    out, as :func:`criteria.linear.min_damping` does; real poles 1 or -1)."""
    lam = np.linalg.eigvals(a)
    lam = lam[np.abs(lam) > 1e-8]
    return float(np.min(-lam.real / np.abs(lam))) if lam.size else 1.0


def max_real_part_of(a: np.ndarray) -> float:
    """Largest real part [rad/s] of the eigenvalues of ``a``."""
    return float(np.max(np.linalg.eigvals(a).real))


def _search(loop: UncertainLoop, value: Callable[[np.ndarray], float], starts: int, seed: int) -> tuple[float, np.ndarray]:
    """Smallest ``value(A(delta))`` over the box: the nominal, the seeded random corners and the REFINED
    best of them refined by bounded local searches (LOCAL_SEARCH)."""
    n = len(loop.sizes)
    rng = np.random.default_rng(seed)
    candidates = [np.zeros(n), *rng.choice([-1.0, 1.0], size=(starts, n))]

    def f(x: np.ndarray) -> float:
        try:
            return value(loop.matrix(np.clip(x, -1.0, 1.0)))
        except np.linalg.LinAlgError:
            return np.inf

    ranked = sorted(candidates, key=f)[:REFINED]
    best = (f(ranked[0]), ranked[0])
    for x0 in ranked:
        x = x0
        for method, options in LOCAL_SEARCH:
            res = scipy.optimize.minimize(f, x, method=method, bounds=[(-1.0, 1.0)] * n, options=options)
            x = np.clip(res.x, -1.0, 1.0)
        best = min(best, (f(x), x), key=lambda b: b[0])
    return best


def worst_damping(loop: UncertainLoop, *, starts: int = 64, seed: int = 0) -> tuple[float, np.ndarray]:
    """The lowest damping [-] found in the box and its normalised parameters delta (a value that model
    attains: the lower end of the bracket)."""
    return _search(loop, damping_of, starts, seed)


def worst_max_real_part(loop: UncertainLoop, *, starts: int = 64, seed: int = 0) -> tuple[float, np.ndarray]:
    """The largest real part [rad/s] found in the box and its delta."""
    value, delta = _search(loop, lambda a: -max_real_part_of(a), starts, seed)
    return -value, delta


@dataclass
class RobustBound:
    """A bracket on a criterion's worst value over the box: ``guaranteed`` (no model in the box is worse,
    proven by mu), ``found`` (attained by the model at normalised parameters ``delta``), in the
    criterion's unit; ``certificate`` is the line at ``guaranteed`` (its mu curve and peak)."""

    guaranteed: float
    found: float
    delta: np.ndarray
    names: tuple[str, ...]
    certificate: LineCertificate
    evaluations: int = 0
    perturbation: dict[str, float] = field(default_factory=dict)


def _bisect(ok: Callable[[float], LineCertificate], good: float, bad: float, tol: float) -> tuple[float, LineCertificate, int]:
    """The value nearest ``bad`` (to ``tol``) that ``ok`` certifies, starting from a certified ``good``."""
    cert = ok(good)
    count = cert.evaluations
    if not cert.certified:
        raise ValueError(f"not certified even at {good}: {cert.reason}")
    while abs(bad - good) > tol:
        mid = 0.5 * (good + bad)
        c = ok(mid)
        count += c.evaluations
        if c.certified:
            good, cert = mid, c
        else:
            bad = mid
    return good, cert, count


def guaranteed_damping(loop: UncertainLoop, *, tol: float = 1e-3, method: str = "hybrid", points: int = 40,
                       starts: int = 64, seed: int = 0, lowest: float = -0.99, between: str = "interval",
                       below: float = 0.1) -> RobustBound:
    """Bracket on the lowest damping ratio [-] over the box: the largest zeta whose sector line mu
    certifies (bisection to ``tol``, from ``below`` under the found value where that is certified, else
    from ``lowest``, which must be), and the search's lowest damping (:func:`worst_damping`)."""
    found, delta = worst_damping(loop, starts=starts, seed=seed)
    top = min(found, damping_of(loop.a))

    def line(z: float) -> LineCertificate:
        return certify_line(loop, BoundaryLine.damping(z), points=points, method=method, between=between)

    start = max(lowest, top - below)
    try:
        g, cert, count = _bisect(line, start, top, tol)
    except ValueError:
        g, cert, count = _bisect(line, lowest, start, tol)
    return RobustBound(g, found, delta, loop.names, cert, count, dict(zip(loop.names, map(float, delta))))


def guaranteed_max_real_part(loop: UncertainLoop, *, tol: float = 1e-3, method: str = "hybrid", points: int = 40,
                             starts: int = 64, seed: int = 0, highest: float = 1e3, between: str = "interval"
                             ) -> RobustBound:
    """Bracket on the largest real part [rad/s] over the box: the smallest sigma whose vertical line mu
    certifies (bisection to ``tol``, from ``highest``), and the search's largest real part."""
    found, delta = worst_max_real_part(loop, starts=starts, seed=seed)
    g, cert, count = _bisect(lambda s: certify_line(loop, BoundaryLine.real_part(s), points=points, method=method,
                                                    between=between), highest, found, tol)
    return RobustBound(g, found, delta, loop.names, cert, count, dict(zip(loop.names, map(float, delta))))


def stability_margin(loop: UncertainLoop, *, tol: float = 1e-3, method: str = "hybrid", points: int = 40,
                     highest: float = 100.0) -> tuple[float, LineCertificate]:
    """The largest scaling k [-] of the box (delta in [-k, k]^n, to ``tol``) for which mu proves every pole in
    the open left half-plane, and the imaginary-axis certificate at it."""
    k, cert, _ = _bisect(lambda k: certify_line(loop.scaled(k), BoundaryLine.real_part(0.0), points=points,
                                                method=method), 1e-3, highest, tol)
    return k, cert


def robust_damping(loop: object, states: Sequence[str] | None = None, *, tol: float = 2e-3, points: int = 30,
                   between: str = "refine", method: str = "ab13md", starts: int = 1024) -> dict:
    """The bracket on :func:`criteria.linear.min_damping` [-] over the box of an uncertain loop (any object
    with :class:`UncertainLoop`'s fields; physical values by its ``parameters(delta)`` where it has one),
    its lateral subsystem chosen as the criterion chooses its modes (:meth:`UncertainLoop.coupled_to`
    ``states``); the bound of ``mops robust`` (keys in :mod:`mops.commands.robust`)."""
    full = UncertainLoop.of(loop)
    sub = full.coupled_to(states) if states else full
    b = guaranteed_damping(sub, tol=tol, points=points, between=between, method=method, starts=starts)
    physical = getattr(loop, "parameters", None)
    return {"found": b.found, "guaranteed": b.guaranteed, "frequency": b.certificate.t_peak,
            "perturbation": physical(b.delta) if callable(physical) else b.perturbation,
            "certified": b.certificate.certified, "t": b.certificate.t.tolist(), "mu": b.certificate.mu.tolist(),
            "evaluations": b.evaluations}


def sector_mu(loop: object, zeta: float, states: Sequence[str] | None = None, points: int = 20) -> float:
    """Criterion: the peak mu upper bound [-] along the sector line of damping ``zeta`` [-] over the box of an
    uncertain loop (its subsystem coupled to ``states``, as :func:`robust_damping`); below 1, every model
    in the box keeps its damping above ``zeta`` (up to the refined grid's check, :func:`certify_line`). A
    nominal pole already outside the sector counts as 1 plus how far its damping falls short."""
    full = UncertainLoop.of(loop)
    sub = full.coupled_to(states) if states else full
    short = zeta - damping_of(sub.a)
    if short >= 0.0:
        return 1.0 + short
    return certify_line(sub, BoundaryLine.damping(zeta), points=points, method="ab13md", between="refine").peak
