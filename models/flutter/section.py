"""Typical wing section with an actuated aileron: the aggregate 7-state aeroservoelastic plant.

One CasADi symbolic model (Carl & Gojny, "Damping augmentation of flexible structures -- a robust
state space approach", eqs. 3 to 13; numbers from the project's equivalent section,
``docs/models/flutter.md``) gives every run-time form: the right-hand side, the exact Jacobians
(A, B, C, D) of the linear plant and, through them, the simulation.

States x = [h, theta, zeta, h_dot, theta_dot, zeta_dot, zeta_ddot] (paper eq. 12): plunge h [m]
(down), pitch theta [rad] (leading edge up, about the elastic axis E), aileron zeta [rad] (trailing
edge down) and their rates. Inputs u = [zeta_c, alpha0]: the aileron command [rad] and the initial
angle of attack [rad]. Outputs: h, theta, h_dot, theta_dot (the wing states the feedback uses), zeta,
zeta_dot. U is an equivalent airspeed (EAS) with the sea-level density rho0.

The aileron is driven by a linear third-order actuator loop zeta = G_c(s) (zeta_c + d F) with the
compliance d [rad/(N m)] (G_d = d G_c), F the hinge moment load on the actuator (paper eq. 11).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import control
import numpy as np

from models.parameters import Parameter, ParameterSet

__all__ = [
    "PARAMETERS",
    "STATES",
    "INPUTS",
    "OUTPUTS",
    "WING_STATES",
    "ACTUATORS",
    "Actuator",
    "symbolic_model",
    "structural_matrices",
    "linear_matrices",
    "plant",
    "locked_aileron_matrix",
]

STATES = ("h", "theta", "zeta", "h_dot", "theta_dot", "zeta_dot", "zeta_ddot")
INPUTS = ("zeta_c", "alpha0")
OUTPUTS = ("h", "theta", "h_dot", "theta_dot", "zeta", "zeta_dot")
WING_STATES = ("h", "theta", "h_dot", "theta_dot")

_REF = "docs/models/flutter.md, equivalent section"
PARAMETERS = ParameterSet([
    Parameter("eas", 250.0, "m/s", "environment", "case parameter (U_D = 250 m/s, " + _REF + ")",
              lower=0.0, upper=2000.0, description="equivalent airspeed U"),
    Parameter("mass_factor", 1.0, "-", "uncertain", "fuel mass -15 %/+15 %, " + _REF,
              lower=0.5, upper=1.5, description="scales m, S and I together"),
    Parameter("rho0", 1.225, "kg/m^3", "known", "ISA sea-level density (EAS reference)"),
    Parameter("semichord", 1.5, "m", "known", _REF, lower=0.0, description="b"),
    Parameter("elastic_axis", -0.45, "-", "known", _REF,
              description="a, elastic axis in semichords aft of mid-chord"),
    Parameter("cg_offset", 0.03, "-", "known", _REF,
              description="x_theta, CG in semichords aft of the elastic axis"),
    Parameter("gyration_sq", 0.25, "-", "known", _REF,
              description="r_theta^2, squared radius of gyration about E in b^2"),
    Parameter("mass_ratio", 340.0, "-", "known", _REF, lower=0.0,
              description="mu = m / (pi rho0 b^2)"),
    Parameter("f_bending", 1.4, "Hz", "known", _REF + " (uncoupled, U = 0, nominal mass)", lower=0.0),
    Parameter("f_torsion", 3.0, "Hz", "known", _REF + " (uncoupled, U = 0, nominal mass)", lower=0.0),
    Parameter("structural_damping", 0.02, "-", "known",
              "paper Sec. 3.3 (D_S = 0.02) and " + _REF + "; dampers c = 2 zeta m w at nominal mass",
              lower=0.0),
    Parameter("hinge", 0.5, "-", "known", _REF + " (hinge at 75 % chord)", lower=-1.0, upper=1.0,
              description="c, hinge line in semichords aft of mid-chord"),
    Parameter("c_h_alpha", -0.25, "1/rad", "uncertain", "assumption: typical plain flap (" + _REF + ")",
              description="hinge-moment slope with angle of attack"),
    Parameter("c_h_zeta", -0.55, "1/rad", "uncertain", "assumption: typical plain flap (" + _REF + ")",
              description="hinge-moment slope with aileron deflection"),
    Parameter("aileron_inertia", 0.002, "-", "known",
              _REF + "; mass-balanced aileron (S_f = 0); fuel does not change it (assumption)",
              lower=0.0, description="J_f about the hinge in m b^2 (nominal mass)"),
    Parameter("actuator_bandwidth", 12.0, "Hz", "known", "paper Sec. 2.2/3.5 and " + _REF, lower=0.1,
              description="f_B of the actuator loop (robust: 3/5/8/12/15 Hz; conventional: 3 Hz)"),
    Parameter("actuator_compliance", 6e-8, "rad/(N m)", "known", _REF + " (robust loop)", lower=0.0,
              description="d in G_d = d G_c; positive: the surface yields with the hinge moment"),
    Parameter("conventional_lag", 10.0, "Hz", "known", _REF + " (conventional loop only)", lower=0.1,
              description="first-order lag of the conventional proportional loop"),
])


@dataclass(frozen=True)
class Actuator:
    """An actuator-loop variant: its bandwidth [Hz] and compliance [rad/(N m)] (docs/models/flutter.md)."""

    kind: str  # "robust" (state-controlled, 3rd order) or "conventional" (proportional 2nd order + lag)
    bandwidth_hz: float
    compliance: float

    def overrides(self) -> dict[str, float]:
        """Model parameter values this variant sets."""
        return {"actuator_bandwidth": self.bandwidth_hz, "actuator_compliance": self.compliance}


ACTUATORS: dict[str, Actuator] = {
    **{f"robust_{f}hz": Actuator("robust", float(f), 6e-8) for f in (3, 5, 8, 12, 15)},
    "conventional_3hz": Actuator("conventional", 3.0, 5 * 6e-8),
}


def _actuator_polynomial(kind: str, p: dict[str, ca.SX]) -> tuple[ca.SX, ca.SX, ca.SX]:
    """Monic denominator coefficients (a2, a1, a0) of G_c(s) = a0 / (s^3 + a2 s^2 + a1 s + a0)."""
    w = 2 * np.pi * p["actuator_bandwidth"]
    if kind == "robust":  # w^3 / ((s + w)(s^2 + 1.4 w s + w^2))
        return 2.4 * w, 2.4 * w**2, w**3
    if kind == "conventional":  # w^2 / (s^2 + w s + w^2) / (1 + s / w_lag)
        wl = 2 * np.pi * p["conventional_lag"]
        return w + wl, w**2 + w * wl, w**2 * wl
    raise ValueError(f"unknown actuator kind {kind!r}; expected 'robust' or 'conventional'")


def _section(p: dict[str, ca.SX]) -> dict[str, ca.SX]:
    """Section properties [SI] from the parameters: mass, unbalance, inertia, springs, dampers."""
    b = p["semichord"]
    m0 = p["mass_ratio"] * np.pi * p["rho0"] * b**2  # kg/m, nominal mass per metre of span
    i0 = m0 * p["gyration_sq"] * b**2
    w_h, w_t = 2 * np.pi * p["f_bending"], 2 * np.pi * p["f_torsion"]
    zs = p["structural_damping"]
    m = p["mass_factor"] * m0
    return {
        "m": m, "S": m * p["cg_offset"] * b, "I": p["mass_factor"] * i0,
        "k_h": m0 * w_h**2, "k_theta": i0 * w_t**2,
        "c_h": 2 * zs * m0 * w_h, "c_theta": 2 * zs * i0 * w_t,
        "J_f": p["aileron_inertia"] * m0 * b**2,
    }


def _flap_coefficients(c: ca.SX) -> tuple[ca.SX, ca.SX]:
    """Thin-airfoil plain-flap lift and quarter-chord moment slopes (docs/models/flutter.md, Theodorsen)."""
    c_l_zeta = 2 * (ca.sqrt(1 - c**2) + ca.acos(c))
    c_m_zeta = -0.5 * (1 - c) * ca.sqrt(1 - c**2)
    return c_l_zeta, c_m_zeta


@lru_cache(maxsize=None)
def symbolic_model(kind: str = "robust") -> ca.Function:
    """CasADi Function ``(x[7], u[2], p) -> (xdot[7], y[6])`` of the section with actuator ``kind``.

    ``p`` is ``PARAMETERS.vector(...)``; SI units and radians throughout.
    """
    pv, p = PARAMETERS.symbols()
    x, u = ca.SX.sym("x", len(STATES)), ca.SX.sym("u", len(INPUTS))
    h, th, ze, hd, thd, zed, zedd = ca.vertsplit(x)
    zeta_c, alpha0 = u[0], u[1]
    s = _section(p)
    b, a, U, rho = p["semichord"], p["elastic_axis"], p["eas"], p["rho0"]
    c_l_zeta, c_m_zeta = _flap_coefficients(p["hinge"])
    # U^2 * alpha, alpha = alpha0 + theta + h'/U + (1/2 - a) b theta'/U, written without 1/U
    u2_alpha = U**2 * (alpha0 + th) + U * (hd + (0.5 - a) * b * thd)
    lift = rho * b * (2 * np.pi * u2_alpha + c_l_zeta * U**2 * ze)  # N/m
    moment = (0.5 + a) * b * lift + 2 * rho * U**2 * b**2 * c_m_zeta * ze  # N m/m about E, nose up
    hinge_moment = 2 * rho * b**2 * (p["c_h_alpha"] * u2_alpha + p["c_h_zeta"] * U**2 * ze)
    mass = ca.vertcat(ca.horzcat(s["m"], s["S"]), ca.horzcat(s["S"], s["I"]))
    force = ca.vertcat(-lift - s["c_h"] * hd - s["k_h"] * h,
                       moment - s["c_theta"] * thd - s["k_theta"] * th - s["J_f"] * zedd)
    hdd, thdd = ca.vertsplit(ca.solve(mass, force))
    load = hinge_moment - s["J_f"] * thdd  # paper eq. 11 with S_f = 0
    a2, a1, a0 = _actuator_polynomial(kind, p)
    zeddd = a0 * (zeta_c + p["actuator_compliance"] * load - ze) - a1 * zed - a2 * zedd
    xdot = ca.vertcat(hd, thd, zed, hdd, thdd, zedd, zeddd)
    y = ca.vertcat(h, th, hd, thd, ze, zed)
    return ca.Function(f"flutter_section_{kind}", [x, u, pv], [xdot, y], ["x", "u", "p"], ["xdot", "y"])


@lru_cache(maxsize=None)
def structural_matrices() -> ca.Function:
    """CasADi Function ``p -> (M_S, B_S, K_S)``: 2x2 wing mass [kg/m, kg, kg m], damping, stiffness."""
    pv, p = PARAMETERS.symbols()
    s = _section(p)
    mass = ca.vertcat(ca.horzcat(s["m"], s["S"]), ca.horzcat(s["S"], s["I"]))
    damping = ca.diag(ca.vertcat(s["c_h"], s["c_theta"]))
    stiffness = ca.diag(ca.vertcat(s["k_h"], s["k_theta"]))
    return ca.Function("flutter_structure", [pv], [mass, damping, stiffness], ["p"], ["M", "B", "K"])


@lru_cache(maxsize=None)
def _jacobians(kind: str) -> ca.Function:
    f = symbolic_model(kind)
    x, u, pv = ca.SX.sym("x", len(STATES)), ca.SX.sym("u", len(INPUTS)), ca.SX.sym("p", len(PARAMETERS))
    xdot, y = f(x, u, pv)
    jac = [ca.jacobian(xdot, x), ca.jacobian(xdot, u), ca.jacobian(y, x), ca.jacobian(y, u)]
    # the model is linear in (x, u): the Jacobians at x = 0, u = 0 are exact
    jac = [ca.substitute(j, ca.vertcat(x, u), ca.DM.zeros(len(STATES) + len(INPUTS))) for j in jac]
    return ca.Function(f"flutter_linear_{kind}", [pv], jac, ["p"], ["A", "B", "C", "D"])


def linear_matrices(kind: str = "robust", **params: float) -> tuple[np.ndarray, ...]:
    """Exact (A, B, C, D) of the 7-state plant; ``params`` override PARAMETERS by name (SI)."""
    return tuple(np.array(m) for m in _jacobians(kind)(PARAMETERS.vector(params)))


@lru_cache(maxsize=4096)
def _plant(kind: str, items: tuple[tuple[str, float], ...]) -> control.StateSpace:
    a, b, c, d = linear_matrices(kind, **dict(items))
    return control.ss(a, b, c, d, states=list(STATES), inputs=list(INPUTS), outputs=list(OUTPUTS),
                      name=f"flutter_section_{kind}")


def plant(eas: float, mass_factor: float = 1.0, actuator: str = "robust_12hz",
          **params: float) -> control.StateSpace:
    """The 7-state plant at airspeed ``eas`` [m/s EAS] and ``mass_factor`` [-], named signals.

    ``actuator`` names an :data:`ACTUATORS` variant; ``params`` override further model parameters.
    Cached: the same arguments return the same (immutable in use) object.
    """
    act = ACTUATORS[actuator]
    values = {**act.overrides(), **params, "eas": float(eas), "mass_factor": float(mass_factor)}
    return _plant(act.kind, tuple(sorted(values.items())))


def locked_aileron_matrix(eas: float, mass_factor: float = 1.0, **params: float) -> np.ndarray:
    """4x4 system matrix of the wing states (h, theta, h_dot, theta_dot) with the aileron locked.

    With zeta held at zero the wing rows of the 7-state model decouple from the actuator, so this is
    the wing block of A [SI].
    """
    a = linear_matrices("robust", eas=eas, mass_factor=mass_factor, **params)[0]
    idx = [STATES.index(n) for n in WING_STATES]
    return a[np.ix_(idx, idx)]
