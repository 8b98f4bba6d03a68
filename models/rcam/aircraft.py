"""The extended RCAM as one symbolic CasADi model: x' = f(x, u, wind, p, h_ground), y = g(...).

Interface (stable names, used by the simulation, trim and linearisation):

* ``STATE_NAMES``: rigid body ``u, v, w`` [m/s] (body velocity over ground, F_b: x forward, y right,
  z down), ``p, q, r`` [rad/s], ``phi, theta, psi`` [rad] (3-2-1, psi relative to the runway heading),
  position ``x, y`` [m] in the runway frame (x along the runway in the landing direction, 0 at the
  threshold; y right of the centreline) and ``h`` [m] (CG height above the threshold, up);
  surfaces ``dA, dT, dR`` [rad]; throttle positions ``thr1, thr2`` [rad] (after rate limit and
  backlash) and engine states ``dth1, dth2`` [rad, throttle-equivalent; thrust dth M_REF G].
  See :mod:`models.rcam.actuators`.
* ``INPUT_NAMES``: commands ``dA_c, dT_c, dR_c, dth1_c, dth2_c`` [rad].
* ``wind`` (3,): velocity of the air mass in the runway frame (x along the runway, y right, z down)
  [m/s]; a headwind is negative x. It enters through the air-relative velocity only.
* ``h_ground`` [m]: height above the threshold of the surface below the CG (runway slope, terrain;
  the environment's job), used for the ground effect. Ground contact is the simulation's job.
* ``p``: the symbols of ``PARAMETERS`` by name (see :class:`models.parameters.ParameterSet`).
* ``OUTPUT_NAMES``: see the table ``_OUTPUT_DOC`` below (SI, rad); load factors are specific force
  over G in body axes with ``nz`` positive up (1 in level flight).

:func:`aircraft_rhs` returns ``(xdot, outputs)``; :func:`aircraft_function` wraps it as
``ca.Function('rcam', [x, u, wind, p, h_ground], [xdot, y])`` (inputs named ``x, u, wind, p,
h_ground``, outputs ``xdot, y``, y ordered as ``OUTPUT_NAMES``). Options: ``ground_effect``,
``const_density`` (the published 1.225 kg/m^3 and sea-level ISA for CAS), ``backlash`` (the throttle
dead band) and ``limits`` (actuator position and rate limits); the last two are off for trim and
linearisation (:func:`symbolic_model`).
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca

from models.parameters import ParameterSet
from models.trim import SymbolicModel
from models.environment import atmosphere
from models.rcam import actuators, aerodynamics, airframe
from models.rcam.airframe import ENGINE_X, ENGINE_Y, ENGINE_Z, G, M_REF
from models.rigid_body import dcm_body_to_runway, euler_rates, rigid_body_rates

__all__ = ["STATE_NAMES", "INPUT_NAMES", "WIND_NAMES", "OUTPUT_NAMES", "PARAMETERS",
           "DISTURBANCE_NAMES", "aircraft_rhs", "aircraft_function", "symbolic_model"]

STATE_NAMES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "h",
               "dA", "dT", "dR", "thr1", "thr2", "dth1", "dth2")
INPUT_NAMES = ("dA_c", "dT_c", "dR_c", "dth1_c", "dth2_c")
WIND_NAMES = ("wind_x", "wind_y", "wind_z")
DISTURBANCE_NAMES = (*WIND_NAMES, "h_ground")

_OUTPUT_DOC = {
    "Vtas": "true airspeed |V_b - wind_b| [m/s]",
    "Vcas": "calibrated airspeed [m/s]",
    "mach": "Mach number",
    "alpha": "angle of attack atan2(w_a, u_a) [rad]",
    "beta": "sideslip asin(v_a / Vtas) [rad]",
    "mu": "bank angle of the air-path (wind) axes about the air velocity [rad]",
    "gamma": "flight path angle over ground, positive up [rad]",
    "chi": "track angle over ground relative to the runway heading [rad]",
    "Vgnd": "ground speed, horizontal [m/s]",
    "h_dot": "vertical speed of the CG, positive up [m/s]",
    "nx": "load factor along body x (specific force / G)",
    "ny": "load factor along body y",
    "nz": "load factor, body z positive up (1 in level flight)",
    "h_agl": "CG height above the surface below it, h - h_ground [m]",
    "x_gear": "main-gear contact point, runway x [m]",
    "y_gear": "main-gear contact point, runway y [m]",
    "h_gear": "main-gear contact point height above the threshold [m]",
    "h_dot_gear": "vertical speed of the main-gear point, positive up [m/s]",
    "x_ils": "ILS antenna, runway x [m]",
    "y_ils": "ILS antenna, runway y [m]",
    "h_ils": "ILS antenna height above the threshold [m]",
    "x_ra": "radio-altimeter antenna, runway x [m]",
    "y_ra": "radio-altimeter antenna, runway y [m]",
    "h_ra": "radio-altimeter antenna height above the threshold [m]",
    "thrust1": "thrust of engine 1 [N]",
    "thrust2": "thrust of engine 2 [N]",
    "CL": "lift coefficient", "CD": "drag coefficient",
    "q_bar": "dynamic pressure [Pa]",
    "rho": "air density [kg/m^3]",
}
OUTPUT_NAMES = tuple(_OUTPUT_DOC)

PARAMETERS: ParameterSet = (airframe.AIRFRAME_PARAMETERS + aerodynamics.AERO_PARAMETERS
                            + actuators.ACTUATOR_PARAMETERS + atmosphere.ATMOSPHERE_PARAMETERS)


def _point(p: Mapping[str, ca.SX], name: str) -> ca.SX:
    return airframe.body_point(p, p[f"{name}_x"], p[f"{name}_y"], p[f"{name}_z"])


def aircraft_rhs(x: ca.SX, u: ca.SX, wind: ca.SX, p: Mapping[str, ca.SX], h_ground: ca.SX | float = 0.0, *,
                 ground_effect: bool = True, const_density: bool = False,
                 backlash: bool = True, limits: bool = True) -> tuple[ca.SX, dict[str, ca.SX]]:
    """State derivative (SI, rad) and named outputs of the extended RCAM (see the module docstring)."""
    V_b, omega = x[0:3], x[3:6]
    phi, theta, psi, h = x[6], x[7], x[8], x[11]
    surfaces, thr, dth = x[12:15], x[15:17], x[17:19]
    C_rb = dcm_body_to_runway(phi, theta, psi)

    # air-relative velocity and air data
    V_a = V_b - C_rb.T @ wind
    uw2 = V_a[0] ** 2 + V_a[2] ** 2
    Vtas = ca.sqrt(uw2 + V_a[1] ** 2)
    uw = ca.sqrt(uw2)
    cos_a, sin_a = V_a[0] / uw, V_a[2] / uw
    alpha = ca.atan2(V_a[2], V_a[0])
    beta = ca.asin(V_a[1] / Vtas)
    if const_density:
        air = atmosphere.Air(T=atmosphere.T0, p=atmosphere.P0, rho=1.225, a=atmosphere.A0)  # docs/models/rcam.md sec. 1
    else:
        air = atmosphere.isa(p["airport_elevation"] + h, p["isa_dT"])
    q_bar = 0.5 * air.rho * Vtas**2
    h_agl = h - h_ground

    # forces and moments about the CG, body axes
    coef = aerodynamics.coefficients(alpha, beta, omega, Vtas, surfaces, h_agl if ground_effect else None, p)
    F_a, M_a = aerodynamics.forces_moments(coef, q_bar, cos_a, sin_a, p)
    thrust = dth * (M_REF * G)
    r_e1 = airframe.body_point(p, ENGINE_X, -ENGINE_Y, ENGINE_Z)
    r_e2 = airframe.body_point(p, ENGINE_X, ENGINE_Y, ENGINE_Z)
    F_e = ca.vertcat(thrust[0] + thrust[1], 0.0, 0.0)
    M_e = ca.cross(r_e1, ca.vertcat(thrust[0], 0, 0)) + ca.cross(r_e2, ca.vertcat(thrust[1], 0, 0))
    F = F_a + F_e
    Ixx, Iyy, Izz, Ixz = airframe.inertia(p)
    V_dot, omega_dot = rigid_body_rates(V_b, omega, C_rb, F, M_a + M_e, p["mass"], Ixx, Iyy, Izz, Ixz, G)

    # kinematics and actuators
    V_r = C_rb @ V_b
    xdot = ca.vertcat(
        V_dot, omega_dot, euler_rates(omega, phi, theta), V_r[0], V_r[1], -V_r[2],
        actuators.surface_rates(surfaces, u[0:3], p, limits),
        *[actuators.throttle_rate(thr[i], u[3 + i], p, backlash, limits) for i in range(2)],
        *[actuators.engine_rate(dth[i], thr[i], p) for i in range(2)],
    )

    # outputs
    f_spec = F / p["mass"]
    Vgnd = ca.sqrt(V_r[0] ** 2 + V_r[1] ** 2)
    V_ar = C_rb @ V_a  # air velocity, runway frame
    y_w = C_rb[:, 1] - (C_rb[:, 1].T @ V_ar) * V_ar / Vtas**2  # wind-axes y direction (unnormalised)
    y_k = ca.vertcat(-V_ar[1], V_ar[0], 0.0)  # horizontal, right of the air velocity
    z_k = ca.cross(V_ar, y_k)
    y = {
        "Vtas": Vtas, "Vcas": atmosphere.cas_from_tas(Vtas, air), "mach": Vtas / air.a,
        "alpha": alpha, "beta": beta, "mu": ca.atan2(y_w.T @ z_k, Vtas * (y_w.T @ y_k)),
        "gamma": ca.atan2(-V_r[2], Vgnd), "chi": ca.atan2(V_r[1], V_r[0]), "Vgnd": Vgnd, "h_dot": -V_r[2],
        "nx": f_spec[0] / G, "ny": f_spec[1] / G, "nz": -f_spec[2] / G, "h_agl": h_agl,
    }
    position = ca.vertcat(x[9], x[10], -h)
    for name in ("gear", "ils", "ra"):
        r_p = _point(p, name)
        pos = position + C_rb @ r_p
        y.update({f"x_{name}": pos[0], f"y_{name}": pos[1], f"h_{name}": -pos[2]})
        if name == "gear":
            y["h_dot_gear"] = -(C_rb @ (V_b + ca.cross(omega, r_p)))[2]
    y.update({"thrust1": thrust[0], "thrust2": thrust[1], "CL": coef.CL, "CD": coef.CD,
              "q_bar": q_bar, "rho": air.rho})
    return xdot, {k: y[k] for k in OUTPUT_NAMES}


def aircraft_function(ground_effect: bool = True, const_density: bool = False, backlash: bool = True,
                      limits: bool = True, name: str = "rcam") -> ca.Function:
    """``ca.Function(name, [x, u, wind, p, h_ground], [xdot, y])``; y ordered as ``OUTPUT_NAMES``."""
    x = ca.SX.sym("x", len(STATE_NAMES))
    u = ca.SX.sym("u", len(INPUT_NAMES))
    wind = ca.SX.sym("wind", 3)
    h_ground = ca.SX.sym("h_ground")
    p_vec, p = PARAMETERS.symbols()
    xdot, y = aircraft_rhs(x, u, wind, p, h_ground, ground_effect=ground_effect,
                           const_density=const_density, backlash=backlash, limits=limits)
    return ca.Function(name, [x, u, wind, p_vec, h_ground], [xdot, ca.vertcat(*y.values())],
                       ["x", "u", "wind", "p", "h_ground"], ["xdot", "y"])


def symbolic_model(ground_effect: bool = True, const_density: bool = False, backlash: bool = False,
                   limits: bool = False) -> SymbolicModel:
    """The RCAM as a :class:`~models.trim.SymbolicModel` for trim and linearisation.

    Disturbances ``d = (wind_x, wind_y, wind_z, h_ground)``. The backlash dead band and the actuator
    limits are off by default (see :mod:`models.rcam.actuators`); check a trim with
    :func:`models.rcam.operating_point.check_limits`.
    """
    f = aircraft_function(ground_effect, const_density, backlash, limits)
    x, u, d = ca.SX.sym("x", len(STATE_NAMES)), ca.SX.sym("u", len(INPUT_NAMES)), ca.SX.sym("d", 4)
    p = ca.SX.sym("p", len(PARAMETERS))
    xdot, y = f(x, u, d[0:3], p, d[3])
    fun = ca.Function("rcam_model", [x, u, d, p], [xdot, y], ["x", "u", "d", "p"], ["xdot", "y"])
    return SymbolicModel(fun, STATE_NAMES, INPUT_NAMES, OUTPUT_NAMES, DISTURBANCE_NAMES)
