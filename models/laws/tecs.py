"""Total Energy Control System (TECS), the speed and path tracking function (thesis Sec. 6.3, Fig. 6.4).

Inputs are the flight-path angle error gamma_e [rad] (from the guidance mode, e.g. the glide slope's
eq. 6.6) and the calibrated airspeed. The acceleration error is
V'_e / g = K_V (V_c - Vcas) / g - V^' / g (thesis: Vcas, not the filtered speed, in the proportional
feedback), V^' the complementary-filtered acceleration of Fig. 6.5:
V^' = V' + (Vcas - V^) / tau_V, the state V^ following V^' (V' inertial, eq. 6.3).

Total energy rate error E_e = gamma_e + V'_e / g drives the thrust per unit weight,
dT_c / W = K_TP E_e + K_TI int E_e; the distribution error with priority gain K_F,
D_e = K_F gamma_e - (2 - K_F) V'_e / g, drives the pitch reference to the SCA,
dtheta_ref = K_EP D_e + K_EI int D_e (increments on the engagement values). K_F = 1 weighs path
and speed equally, K_F -> 2 gives the path priority. Reading of Fig. 6.4, whose labels survive only
in part: proportional paths on the errors (so that the engagement on the trim is free of transients;
Lambregts' original feeds back the measured gamma and V'/g there) is a project assumption.

When the thrust command saturates it stays at its limit, its integrator holds, and the speed loop is
opened (V'_e leaves the distribution error): the elevator then tracks the path alone, the speed floats.
The thrust command passes a first-order filter (``tecs_tau_T``): in turbulence the inertial
acceleration in V'_e is broadband, and what the engines (lag ``tau_engine``, 1.5 s) cannot follow only
moves the lever. It becomes a throttle command through the aircraft's inverse thrust map (its
``throttle_for_thrust``; the RCAM's thrust is dth m_ref g per engine, docs/models/rcam.md sec. 3) and the
backlash compensation (Fig. 6.3,
"BL comp"), an inverse of the lever's dead band: behind a dead band of width w the lever sits at
command - w/2 while the command rises and at command + w/2 while it falls, so the command is the
demand plus w/2 in the direction the demand last moved, cmd = demand + w/2 sigma. The direction
sigma in [-1, 1] comes from a play (hysteresis) of width ``tecs_bl_hyst`` on the demand (state
``tecs_bl_ref``, following the demand at ``tecs_bl_tau`` once it leaves the play):
sigma = sat((demand - ref) / (h / 2)). Reversals of the demand smaller than h (noise) do not flip it;
a reversal larger than h carries the command across the dead band, where the lever does not move.
Nothing is differentiated. The thesis decides from the measured N1 that the lever has crossed the
band; this inverse needs no measurement (the RCAM has no N1; an earlier version estimated the lever
from the measured thrust through an inverted engine lag, a high-gain loop around the engines that
oscillated at 14 rad/s and raised the throttle activity).
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca

from models.aircraft import Aircraft, find_aircraft
from models.aircraft.actuators import dead_band
from models.environment.units import DEG
from models.parameters import Parameter, ParameterSet

__all__ = ["LAW_STATES", "PARAMETERS", "STATE_NAMES", "acceleration", "law", "thrust_per_weight", "throttle_command"]

_GAIN = "assumption: start value of the tuning (project choice; thesis Table 6.3 gives no numbers)"
PARAMETERS = ParameterSet([
    Parameter("tecs_K_TP", 1.0, "1/rad", "known", _GAIN, 0.0, 10.0,
              "thrust per weight per energy-rate error (proportional)"),
    Parameter("tecs_K_TI", 0.3, "1/(rad s)", "known", _GAIN, 0.0, 10.0,
              "thrust per weight per integrated energy-rate error"),
    Parameter("tecs_K_EP", 1.0, "rad/rad", "known", _GAIN, 0.0, 10.0, "pitch reference per distribution error"),
    Parameter("tecs_K_EI", 0.3, "1/s", "known", _GAIN, 0.0, 10.0, "pitch reference per integrated distribution error"),
    Parameter("tecs_K_F", 1.0, "1", "known", "thesis Fig. 6.4 (priority gain; 1 = balanced, assumption)", 0.0, 2.0,
              "priority gain shifting control priority to the flight path"),
    Parameter("tecs_K_V", 0.1, "1/s", "known", _GAIN, 0.0, 2.0, "commanded acceleration per speed error"),
    Parameter("tecs_tau_V", 5.0, "s", "known", _GAIN, 0.2, 30.0, "time constant of the V'/g complementary filter"),
    Parameter("tecs_tau_T", 1.0, "s", "known",
              "assumption: project choice, below the engine lag tau_engine 1.5 s (docs/models/rcam.md sec. 6)",
              0.02, 10.0, "time constant of the thrust command filter"),
    Parameter("tecs_bl_comp", 1.0, "1", "known", "project switch (1: backlash compensation on, 0: off)", 0.0, 1.0,
              "backlash compensation on (1) or off (0)"),
    Parameter("tecs_bl_width", 0.35 * DEG, "rad", "known",
              "assumption: mid of the drawn throttle backlash 0.2..0.5 deg (docs/models/autoland.md sec. 5)",
              0.0, 2 * DEG, "throttle backlash width assumed by the compensation"),
    Parameter("tecs_bl_hyst", 0.1 * DEG, "rad", "known",
              "assumption: project choice, above the demand's fine noise in turbulence (docs/autoland-setups.md)",
              1e-4 * DEG, 1 * DEG, "play on the demand before the compensation's direction flips"),
    Parameter("tecs_bl_tau", 0.1, "s", "known", "assumption: project choice (5 frames; the throttle servo's 0.1 s)",
              0.02, 1.0, "time constant of the play following the demand"),
])

LAW_STATES = ("tecs_int_E", "tecs_int_D", "tecs_V_hat", "tecs_thrust")
"""States of :func:`law`: integrated energy-rate error [rad s], integrated distribution error [rad s],
filtered speed [m/s], filtered thrust command increment per weight [1]."""
STATE_NAMES = (*LAW_STATES, "tecs_bl_ref")
""":data:`LAW_STATES`, then the play state on the throttle demand [rad] of :func:`throttle_command`."""


def acceleration(m: Mapping[str, ca.SX], alpha: ca.SX) -> ca.SX:
    """Inertial acceleration along the flight path over g [1] (thesis eq. 6.3) from the body load
    factors (``nx``, ``nz`` positive up), the angle of attack ``alpha`` [rad] (velocity in the body
    x-z plane, sideslip neglected) and the flight-path angle ``gamma`` [rad]."""
    return m["nx"] * ca.cos(alpha) - m["nz"] * ca.sin(alpha) - ca.sin(m["gamma"])


def law(gamma_e: ca.SX, V_c: ca.SX, m: Mapping[str, ca.SX], alpha: ca.SX, s: ca.SX, p: Mapping[str, ca.SX],
        thrust_limits: tuple[ca.SX, ca.SX],
        aircraft: Aircraft | str | None = None) -> tuple[ca.SX, ca.SX, ca.SX, dict[str, ca.SX]]:
    """(state derivative, filtered dT_c / W [1], dtheta_ref [rad], signals) of TECS (module doc).

    ``gamma_e`` [rad], ``V_c`` commanded calibrated airspeed [m/s], ``alpha`` [rad], ``s`` the
    :data:`LAW_STATES`; ``thrust_limits`` the least and greatest dT_c / W the engines can give (the speed
    loop opens beyond them); ``aircraft`` gives the gravity (None: the default aircraft)."""
    G = find_aircraft(aircraft).GRAVITY
    int_E, int_D, V_hat, thrust_f = ca.vertsplit(s)
    V_hat_dot = G * acceleration(m, alpha) + (m["Vcas"] - V_hat) / p["tecs_tau_V"]
    Vdot_e = p["tecs_K_V"] * (V_c - m["Vcas"]) / G - V_hat_dot / G
    E_e = gamma_e + Vdot_e
    thrust_free = p["tecs_K_TP"] * E_e + p["tecs_K_TI"] * int_E
    saturated = ca.logic_or(thrust_free < thrust_limits[0], thrust_free > thrust_limits[1])
    speed = ca.if_else(saturated, 0.0, 1.0)  # speed loop opened when thrust saturates: the path has priority
    D_e = p["tecs_K_F"] * gamma_e - (2.0 - p["tecs_K_F"]) * speed * Vdot_e
    thrust = ca.fmin(ca.fmax(thrust_free, thrust_limits[0]), thrust_limits[1])
    theta_ref = p["tecs_K_EP"] * D_e + p["tecs_K_EI"] * int_D
    s_dot = ca.vertcat(ca.if_else(saturated, 0.0, E_e), D_e, V_hat_dot, (thrust - thrust_f) / p["tecs_tau_T"])
    return s_dot, thrust_f, theta_ref, {"thrust_cmd": thrust, "E_e": E_e, "D_e": D_e, "Vdot_e": Vdot_e,
                                        "V_hat_dot": V_hat_dot, "speed_loop": speed}


def thrust_per_weight(throttle: ca.SX, mass: ca.SX, aircraft: Aircraft | str | None = None) -> ca.SX:
    """Thrust of all engines per weight [1] at a throttle setting (the aircraft's thrust map; None: the
    default aircraft) for an aircraft of ``mass`` [kg]."""
    return find_aircraft(aircraft).thrust_per_weight(throttle, mass)


def throttle_command(thrust_w: ca.SX, ref: ca.SX, p: Mapping[str, ca.SX],
                     aircraft: Aircraft | str | None = None) -> tuple[ca.SX, ca.SX, dict[str, ca.SX]]:
    """(throttle command [rad], derivative of the play state ``ref`` [rad/s], signals) for a thrust per
    weight ``thrust_w`` [1]: inverse thrust map, then the backlash compensation (module doc). Signals:
    ``thr_demand`` [rad] and the direction ``bl_sigma`` [-1..1]."""
    demand = find_aircraft(aircraft).throttle_for_thrust(thrust_w, p["mass"])
    half = 0.5 * p["tecs_bl_hyst"]
    error = demand - ref
    sigma = ca.fmin(ca.fmax(error / half, -1.0), 1.0)
    command = demand + p["tecs_bl_comp"] * 0.5 * p["tecs_bl_width"] * sigma
    return command, dead_band(error, half) / p["tecs_bl_tau"], {"thr_demand": demand, "bl_sigma": sigma}
