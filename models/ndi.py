"""Nonlinear dynamic inversion of the moment equations, generated from the CasADi aircraft model.

Thesis eq. (5.29): the surface commands u_c that give commanded body-rate derivatives nu,

    u_c = G(x, p*)^-1 (nu - f(x, p*)),    omega' = f(x, p*) + G(x, p*) u_c,

with f the body-rate derivatives at zero surface deflection and G their Jacobian with respect to the
surfaces, both taken from an on-board copy of the aircraft model whose parameters ``p*`` are inputs
of the law (the uncertain ones p*_u may be tuned, the known ones p_k come from the case). Nothing is
derived by hand: f and G are CasADi evaluations and Jacobians of the model's right-hand side, so a
change of the aircraft model changes the inversion. The aircraft is an argument (the interface of
:mod:`models.aircraft`: its ``SURFACES`` are the unknowns). The inversion requires the body-rate
derivatives to be affine in the surfaces (the RCAM's are, thesis Sec. 5.3); :func:`moment_inversion` checks it
symbolically and refuses a model where G depends on the surfaces.

As in the thesis (Sec. 5.3, "dynamic motivator and engine models are replaced with static
versions"), the surface actuators are left out of the inversion: the surface positions of the state
are the unknowns. Engine thrust is an input (the engine states of x).

Incremental engagement (thesis Sec. 5.3, the initialisation algorithm): at engagement the inverse is
evaluated with nu = 0, its output u_c0 is stored, and from then on the law commands the surface
positions at engagement plus ``u_c - u_c0``, so the command does not jump when the law engages
(:func:`engagement_offset`, :func:`incremental_command`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca

from models.aircraft import Aircraft

__all__ = ["MomentInversion", "moment_inversion", "aircraft_moment_inversion", "engagement_offset",
           "incremental_command", "NotControlAffine"]


class NotControlAffine(ValueError):
    """The body-rate derivatives of the model are not affine in the controls (G depends on them)."""


@dataclass(frozen=True)
class MomentInversion:
    """The inversion of a model's moment equations (module doc), as CasADi functions.

    ``affine(x, wind, p, h_ground) -> (f, G)``: body-rate derivatives at zero surfaces [rad/s^2] and
    their Jacobian with respect to the surfaces [rad/s^2 per rad] (3 x n_controls).
    ``inverse(nu, x, wind, p, h_ground) -> u_c``: surface positions [rad] giving omega' = nu
    [rad/s^2]. ``controls`` names the inverted surfaces (states of the model); the entries of ``x`` at
    ``control_index`` are ignored by both functions.
    """

    affine: ca.Function
    inverse: ca.Function
    controls: tuple[str, ...]
    control_index: tuple[int, ...]


def moment_inversion(rhs: ca.Function, state_names: Sequence[str], rates: Sequence[str],
                     controls: Sequence[str], name: str = "ndi", tangent: bool = False) -> MomentInversion:
    """The inversion of ``rhs(x, u, wind, p, h_ground) -> (xdot, ...)`` for the body rates named
    ``rates`` (states) by the surfaces named ``controls`` (states, as many as rates).

    Raises :class:`NotControlAffine` when the Jacobian of the rate derivatives with respect to the
    controls depends on the controls, unless ``tangent``: then the model is inverted by its tangent
    at zero controls (G taken there; e.g. a drag term in |elevator| that reaches the moments through
    the offset of the aerodynamic reference point). ``ValueError`` for unknown names or a non-square
    inversion.
    """
    state_names = list(state_names)
    unknown = [n for n in (*rates, *controls) if n not in state_names]
    if unknown:
        raise ValueError(f"unknown state(s) {unknown}; the model has {state_names}")
    if len(rates) != len(controls):
        raise ValueError(f"{len(rates)} rates cannot be inverted by {len(controls)} controls")
    x = ca.SX.sym("x", rhs.size1_in(0))
    u = ca.DM.zeros(rhs.size1_in(1))  # actuator commands drive actuator states only
    wind, p, h_ground = (ca.SX.sym(n, rhs.size1_in(i)) for i, n in ((2, "wind"), (3, "p"), (4, "h_ground")))
    ri = [state_names.index(n) for n in rates]
    ci = [state_names.index(n) for n in controls]
    delta = ca.SX.sym("delta", len(ci))
    x_delta = ca.vertcat(*[delta[ci.index(i)] if i in ci else x[i] for i in range(x.numel())])
    omega_dot = rhs(x_delta, u, wind, p, h_ground)[0][ri]
    G = ca.jacobian(omega_dot, delta)
    if ca.depends_on(G, delta) and tangent:
        G = ca.substitute(G, delta, ca.DM.zeros(len(ci)))
    elif ca.depends_on(G, delta):
        raise NotControlAffine(f"d({', '.join(rates)})'/d({', '.join(controls)}) depends on the controls: "
                               "the inversion would need a root finder")
    f = ca.substitute(omega_dot, delta, ca.DM.zeros(len(ci)))
    nu = ca.SX.sym("nu", len(ri))
    args, names = [x, wind, p, h_ground], ["x", "wind", "p", "h_ground"]
    affine = ca.Function(f"{name}_affine", args, [f, G], names, ["f", "G"])
    inverse = ca.Function(f"{name}_inverse", [nu, *args], [ca.solve(G, nu - f)], ["nu", *names], ["u_c"])
    return MomentInversion(affine, inverse, tuple(controls), tuple(ci))


def aircraft_moment_inversion(aircraft: Aircraft, ground_effect: bool = False) -> MomentInversion:
    """The inversion of an aircraft (interface of :mod:`models.aircraft`): rates (p, q, r) by its
    ``SURFACES``, from its ``aircraft_function`` without backlash and limits (p: its ``PARAMETERS``);
    by the tangent at zero surfaces where the aircraft declares ``CONTROL_AFFINE = False``.

    The on-board model has no ground effect by default (the law is designed for flight away from
    the ground; thesis Sec. 5.3 removes the terrain from the inverse model)."""
    rhs = aircraft.aircraft_function(ground_effect=ground_effect, backlash=False, limits=False,
                                     name=f"{aircraft.NAME}_onboard")
    return moment_inversion(rhs, aircraft.STATE_NAMES, ("p", "q", "r"), aircraft.SURFACES,
                            name=f"{aircraft.NAME}_ndi", tangent=not getattr(aircraft, "CONTROL_AFFINE", True))


def engagement_offset(inv: MomentInversion, x, wind, p, h_ground=0.0):
    """Command offset [rad] stored at engagement: surface positions at engagement minus the inverse's
    output for nu = 0 there (thesis Sec. 5.3); numbers or CasADi expressions."""
    u0 = inv.inverse(ca.DM.zeros(len(inv.controls)), x, wind, p, h_ground)
    return ca.vertcat(*[x[i] for i in inv.control_index]) - u0


def incremental_command(inv: MomentInversion, nu, x, wind, p, offset, h_ground=0.0):
    """Surface commands [rad] of the incrementally engaged inversion: inverse(nu, x) + ``offset``
    (:func:`engagement_offset`), equal to the surfaces at engagement for nu = 0 at the engagement state."""
    return inv.inverse(nu, x, wind, p, h_ground) + offset
