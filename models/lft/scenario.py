"""The uncertain closed loop of a scenario as an LFT in its normalised uncertain case parameters.

The aircraft's Jacobians at the trim, with the uncertain parameters left symbolic (p = centre +
half_width * delta), are an exact LFT where they are rational in delta (:func:`models.lft.graph.lft_of`;
the RCAM's tolerances enter its coefficients linearly and its inertias through I^-1, so they are).
The trim is taken at the nominal case and held: :func:`uncertain_loop` measures how far the trim of the
box's corners moves (``trim_shift``), which is zero where the parameters do not enter the equilibrium
(the lateral tolerances in wings-level flight). The plant is then wrapped as
:meth:`models.scenarios.composition.Composition.linear_plant` wraps it (hold and transport delay as Pade
approximations, dropped states removed; the uncertainty channels w, z bypass the delays, which act on
commands and measurements only) and closed with the law's linear form.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import casadi as ca
import control
import numpy as np
import scipy.linalg

from models.lft.arithmetic import LFT
from models.lft.graph import lft_of
from models.scenarios.composition import Composition

__all__ = ["UncertainClosedLoop", "uncertain_plant", "uncertain_loop", "level_flight_loop", "LEVEL_FLIGHT"]

Box = Mapping[str, tuple[float, float]]


@dataclass(frozen=True)
class UncertainClosedLoop:
    """x' = A(delta) x with A(delta) = a + b Delta (I - d Delta)^-1 c; Delta = blockdiag(delta_k I_{sizes[k]})
    in ``names`` order; delta_k = (p_k - centre_k) / half_width_k; ``states`` name x (SI, rad).
    ``trim_shift`` [state units] is the largest change of the trim over the box's tried corners;
    ``jacobian_sizes`` the block sizes of the aircraft Jacobian's LFT."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    sizes: tuple[int, ...]
    names: tuple[str, ...]
    states: tuple[str, ...]
    centre: dict[str, float] = field(default_factory=dict)
    half_width: dict[str, float] = field(default_factory=dict)
    trim_shift: float = 0.0

    def parameters(self, delta: np.ndarray) -> dict[str, float]:
        """Physical parameter values (their units) of normalised ``delta``."""
        return {n: self.centre[n] + self.half_width[n] * float(x) for n, x in zip(self.names, delta, strict=True)}


InertiaOf = Callable[[Mapping[str, ca.SX]], tuple[ca.SX, ca.SX, ca.SX, ca.SX]]
"""Ixx, Iyy, Izz, Ixz [kg m^2] of a parameter dict (the body inertia [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]])."""

RATE_STATES = ("p", "q", "r")
"""The body rates whose derivatives the moment equations give (I omega' = M - omega x I omega)."""

INERTIA_TOL = 1e-9  # relative residual of E(delta) J(delta) = N(delta_rest) allowed at the checked points


def _inertia_matrix(inertia: InertiaOf, p: Mapping[str, ca.SX]) -> ca.SX:
    Ixx, Iyy, Izz, Ixz = inertia(p)
    return ca.vertcat(ca.horzcat(Ixx, 0, -Ixz), ca.horzcat(0, Iyy, 0), ca.horzcat(-Ixz, 0, Izz))


def _jacobian_lft(comp: Composition, xc: np.ndarray, u: np.ndarray, p_vec: np.ndarray, names: list[str],
                  centre: np.ndarray, half: np.ndarray, inertia: InertiaOf | None = None, checks: int = 4) -> LFT:
    """The LFT of [[A, B], [C, D]] of the sensed aircraft at (xc, u) in delta of the named parameters.

    With ``inertia``, the Jacobian is taken as E(delta)^-1 N(delta), E the identity with the body inertia
    in the rows of :data:`RATE_STATES`' derivatives and N = E J the moment Jacobian, whose LFTs are built
    apart and multiplied as matrices: the inverse inertia then occupies 1, 1 and 2 channels for Ixx, Izz
    and Ixz (their coefficient matrices' ranks), where the entry-by-entry walk gives each entry its own
    copy of 1/det(I). This needs N free of the inertia parameters (true where omega = 0 at the trim: the
    gyroscopic term's Jacobian vanishes); it is checked at ``checks`` seeded points of the box and a
    residual above INERTIA_TOL raises ValueError."""
    model = comp.sensed_model()
    all_names = list(comp.parameters.names)
    index = [all_names.index(n) for n in names]
    x, uu, delta = ca.SX.sym("x", len(xc)), ca.SX.sym("u", len(u)), ca.SX.sym("delta", len(names))

    def with_parameters(values: ca.SX) -> ca.SX:
        p = ca.SX(ca.DM(p_vec))
        for k, i in enumerate(index):
            p[i] = values[k]  # the LFT maps delta -> centre + half * delta
        return p

    p_all = ca.SX.sym("p", len(p_vec))
    xdot, y = model.function(x, uu, ca.SX(0, 1), p_all)
    jac = ca.Function("plant_jacobians", [x, uu, p_all], [ca.vertcat(ca.horzcat(ca.jacobian(xdot, x), ca.jacobian(xdot, uu)),
                                                         ca.horzcat(ca.jacobian(y, x), ca.jacobian(y, uu)))])

    def jacobian(p: ca.SX) -> ca.SX:
        return jac(ca.DM(xc), ca.DM(u), p)

    J = jacobian(with_parameters(delta))
    if inertia is None:
        return lft_of(ca.Function("jac_delta", [delta], [J]).expand(), centre, half)
    p_sym = with_parameters(delta)
    I_b = _inertia_matrix(inertia, dict(zip(all_names, ca.vertsplit(p_sym), strict=True)))
    moved = [k for k in range(len(names)) if ca.depends_on(I_b, delta[k])]
    rows = [list(model.states).index(s) for s in RATE_STATES]
    E = ca.SX.eye(J.shape[0])
    E[rows, rows] = I_b
    held = ca.vertcat(*[ca.SX(centre[k]) if k in moved else delta[k] for k in range(len(names))])
    E0 = ca.substitute(E, delta, held)
    N = ca.mtimes(E0, jacobian(with_parameters(held)))
    E_fun, N_fun = ca.Function("E", [delta], [E]), ca.Function("N", [delta], [N])
    J_fun = ca.Function("J", [delta], [J])
    rng = np.random.default_rng(0)
    for d in rng.uniform(-1.0, 1.0, (checks, len(names))):
        p = centre + half * d
        lhs, rhs = np.asarray(E_fun(p) @ J_fun(p)), np.asarray(N_fun(p))
        if np.abs(lhs - rhs).max() > INERTIA_TOL * max(np.abs(rhs).max(), 1.0):
            raise ValueError("the inertia enters the Jacobian beyond I^-1 (omega != 0 at the trim?): "
                             f"residual {np.abs(lhs - rhs).max():.3g}")
    E_lft = lft_of(E_fun.expand(), centre, half)
    N_lft = lft_of(N_fun.expand(), centre, half)
    return (E_lft.inverse() @ N_lft).reduced()


def _pade(delay: float, order: int) -> tuple[np.ndarray, ...]:
    one = control.tf2ss(*control.pade(delay, order))
    return tuple(np.asarray(m, dtype=float) for m in (one.A, one.B, one.C, one.D))


def uncertain_plant(comp: Composition, xc: np.ndarray, u: np.ndarray, p_vec: np.ndarray, box: Box, *,
                    dropped: tuple[str, ...] = (), pade_order: int = 1, hold_frames: float = 0.5,
                    inertia: InertiaOf | None = None) -> tuple[control.StateSpace, list[int]]:
    """The plant of :meth:`Composition.linear_plant` with the uncertainty channels: inputs the commands and
    ``w0 .. w{m-1}``, outputs the channels and ``z0 ..``; and the parameter index of each channel."""
    names = list(box)
    centre = np.array([0.5 * (lo + hi) for lo, hi in box.values()])
    half = np.array([0.5 * (hi - lo) for lo, hi in box.values()])
    lft = _jacobian_lft(comp, xc, u, p_vec, names, centre, half, inertia)
    model = comp.sensed_model()
    nx, nu = len(model.states), len(model.inputs)
    m = len(lft.channels)
    J0, N21, N12, N11 = lft.D, lft.C, lft.B, lft.A
    A, B, C, D = J0[:nx, :nx], J0[:nx, nx:], J0[nx:, :nx], J0[nx:, nx:]
    Lx, Ly, Rx, Ru = N21[:nx], N21[nx:], N12[:, :nx], N12[:, nx:]
    keep = [i for i, s in enumerate(model.states) if s not in dropped]
    gone = [i for i in range(nx) if i not in keep]
    if np.any(A[np.ix_(keep, gone)]) or np.any(C[:, gone]) or np.any(Rx[:, gone]):
        raise ValueError(f"states {list(dropped)} influence the others; they cannot be dropped")
    A, B, C, Lx, Rx = A[np.ix_(keep, keep)], B[keep], C[:, keep], Lx[keep], Rx[:, keep]
    states = [model.states[i] for i in keep]
    # hold on every command: u = Ch xh + Dh uc
    Ah, Bh, Ch, Dh = (np.kron(np.eye(nu), M) for M in _pade(hold_frames * comp.dt, pade_order))
    nh = Ah.shape[0] // nu
    A1 = np.block([[A, B @ Ch], [np.zeros((Ah.shape[0], len(keep))), Ah]])
    B1 = np.block([[B @ Dh, Lx], [Bh, np.zeros((Ah.shape[0], m))]])
    C1 = np.block([[C, D @ Ch], [Rx, Ru @ Ch]])
    D1 = np.block([[D @ Dh, Ly], [Ru @ Dh, N11]])
    states += [f"{n}_pade{k + 1}" for n in model.inputs for k in range(nh)]
    # transport delay on every channel (not on z)
    frames = dict(zip(comp.parameters.names, p_vec))["fcc_delay_frames"]
    ny = C.shape[0]
    if frames > 0:
        Ad, Bd, Cd, Dd = (np.kron(np.eye(ny), M) for M in _pade(frames * comp.dt, pade_order))
        n1, nd = A1.shape[0], Ad.shape[0]
        A1 = np.block([[A1, np.zeros((n1, nd))], [Bd @ C1[:ny], Ad]])
        B1 = np.vstack([B1, Bd @ D1[:ny]])
        C1 = np.block([[Dd @ C1[:ny], Cd], [C1[ny:], np.zeros((m, nd))]])
        D1 = np.vstack([Dd @ D1[:ny], D1[ny:]])
        states += [f"{n}_pade{k + 1}" for n in comp.measurements for k in range(nd // ny)]
    w, z = [f"w{k}" for k in range(m)], [f"z{k}" for k in range(m)]
    sys = control.ss(A1, B1, C1, D1, name="uncertain_aircraft", states=states,
                     inputs=[*model.inputs, *w], outputs=[*comp.measurements, *z])
    return sys, list(lft.channels)


def uncertain_loop(comp: Composition, xc: np.ndarray, u: np.ndarray, p_vec: np.ndarray,
                   controller: control.StateSpace, box: Box, *, dropped: tuple[str, ...] = (), pade_order: int = 1,
                   hold_frames: float = 0.5, trim_shift: float = 0.0, inertia: InertiaOf | None = None
                   ) -> UncertainClosedLoop:
    """The closed loop of :func:`uncertain_plant` and ``controller`` (positive interconnection by signal
    names, its other inputs at zero), from w to z, as an :class:`UncertainClosedLoop`."""
    plant, channels = uncertain_plant(comp, xc, u, p_vec, box, dropped=dropped, pade_order=pade_order,
                                      hold_frames=hold_frames, inertia=inertia)
    m = len(channels)
    w, z = [f"w{k}" for k in range(m)], [f"z{k}" for k in range(m)]
    cl = control.interconnect([plant, controller], inputs=w, outputs=z, check_unused=False)
    order = np.argsort(channels, kind="stable")
    names = list(box)
    sizes = tuple(int(c) for c in np.bincount(np.asarray(channels, dtype=int), minlength=len(names)))
    A, B, C, D = (np.asarray(M, dtype=float) for M in (cl.A, cl.B, cl.C, cl.D))
    return UncertainClosedLoop(A, B[:, order], C[order], D[np.ix_(order, order)], sizes, tuple(names),
                               tuple(_own_name(n) for n in cl.state_labels),
                               {n: 0.5 * (lo + hi) for n, (lo, hi) in box.items()},
                               {n: 0.5 * (hi - lo) for n, (lo, hi) in box.items()}, trim_shift)


def _own_name(label: str) -> str:
    """A closed-loop state label without the subsystem prefix python-control adds."""
    for prefix in ("uncertain_aircraft_", "fcc_"):
        if label.startswith(prefix):
            return label[len(prefix):]
    return label


def level_flight_loop(tunables: Mapping[str, float], case: object, box: Box, pade_order: int = 1,
                      corners_checked: int = 4, seed: int = 0) -> UncertainClosedLoop:
    """The level-flight scenario's closed loop (:meth:`LevelFlight.linear_loop`) at ``case.params`` as an
    LFT over ``box`` (uncertain case parameters -> [low, high]); the trim of ``corners_checked`` seeded
    corners of the box is compared with the nominal one (``trim_shift``)."""
    from models.rcam import airframe  # noqa: PLC0415 - the level flight's aircraft
    from models.scenarios.level_flight import _DROPPED, level_flight  # noqa: PLC0415 - the scenario's own constant

    lf = level_flight()
    params = dict(case.params)  # type: ignore[attr-defined]
    own = set(lf.parameters.names)
    law = {k: v for k, v in tunables.items() if k in own}
    centre = {n: 0.5 * (lo + hi) for n, (lo, hi) in box.items()}
    at_centre = {**params, **centre}
    tr = lf.trim(at_centre)
    rng = np.random.default_rng(seed)
    shift = 0.0
    for bits in rng.integers(0, 2, size=(corners_checked, len(box))):
        corner = {**params, **{n: r[b] for (n, r), b in zip(box.items(), bits, strict=True)}}
        other = lf.trim(corner)
        shift = max(shift, float(np.max(np.abs(other.point.x - tr.point.x))),
                    float(np.max(np.abs(other.point.u - tr.point.u))))
        lf.forget(corner)
    _, controller = lf.linear_loop(at_centre, law, pade_order=pade_order)
    p_vec = lf.parameter_vector(at_centre, law)
    return uncertain_loop(lf, tr.point.x, tr.point.u, p_vec, controller, box, dropped=_DROPPED,
                          pade_order=pade_order, trim_shift=shift, inertia=airframe.inertia)


@dataclass(frozen=True)
class RobustAnalysis:
    """A ``robust`` plug-in (:mod:`mops.commands.robust`): the analysis function ``analysis`` ("module:name", as a run
    file names it) has the uncertain form ``build(tunables, case, box, **analysis args) -> UncertainClosedLoop``,
    and ``bounds`` maps criterion functions of its results to the functions that bound them over the box."""

    analysis: str
    build: Callable[..., UncertainClosedLoop]
    bounds: Mapping[str, str]


LEVEL_FLIGHT = RobustAnalysis("setups.sca_lateral:linear", level_flight_loop,
                              {"criteria.linear:min_damping": "criteria.mu:robust_damping"})
"""The lateral SCA's linear analysis (``setups.sca_lateral:linear``) as an LFT of the level flight; its
damping criterion bounded by :func:`criteria.mu.robust_damping`."""
