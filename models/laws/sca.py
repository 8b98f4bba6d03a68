"""The stability and command augmentation (SCA) law: attitude loops, PI body-rate loops, NDI (thesis Ch. 5).

Written once in continuous time, ``law(measured, references, states, p) -> (states', commands,
signals)`` in CasADi expressions: the linearisation takes its Jacobians as they stand and the flight
control computer integrates its states over the frame (:func:`models.laws.frame.frame_step`). Chain (thesis Fig. 5.2):

1. **State estimation** (thesis Sec. 5.3): the complementary alpha filter (eq. 5.31)
   alpha^ = alpha / (tau_a s + 1) + tau_a s / (tau_a s + 1) alpha_i, alpha_i = theta - gamma_a,
   gamma_a = asin(h' / Vtas) (eq. 5.32); the sideslip estimator, second order (Fig. 5.6, gains K1,
   K2): beta^' = beta_i' + K2 (beta_est - beta^) + z, z' = K1 (beta_est - beta^), with beta_est the
   sideslip that explains the measured lateral load factor in the on-board model (its side force
   linearised in beta at beta = 0 by CasADi evaluation and Jacobian, exact for the RCAM) and the
   inertial rate (eq. 5.34) beta_i' = (ny g + g sin(phi) cos(theta)) / Vtas - r cos(alpha) + p sin(alpha).
   The thesis prints -ny g; with this model's ny (specific force along body y over g) the kinematic
   relation needs +ny g (in steady sideslip the specific force balances gravity, ny = -sin(phi) cos(theta)).
2. **Bank command model** (thesis Sec. 5.1: the reference from a command filter; Fig. 5.2: Theta'_ref
   fed forward), with ``sca_w_phi`` > 0: phi_m'' = w^2 (phi_ref - phi_m) - 2 zeta w phi_m'; phi_m replaces
   phi_ref below, phi_m' is fed forward into the bank channel of eq. 5.27 and phi_m'' into the roll
   channel of nu, so the feedback only regulates the deviation from the model (K_phi, Kip need not make
   the command response fast). ``sca_w_phi`` = 0 (the default) is the law without it.
3. **Attitude loops through the kinematics** (eq. 5.27): Theta'_cmd = (K_phi (phi_ref - phi),
   K_theta (theta_ref - theta), psi'_ref + K_psi (psi_ref - psi)) with the coordinated-turn yaw-rate
   reference psi'_ref = g tan(phi_ref) / Vtas (of phi_m with the command model), and
   Omega_ref = T_Phi(phi, theta)^-1 Theta'_cmd (the derivative of T_Phi neglected, as in the thesis).
4. **PI rate loops** (eq. 5.30): Omega'_cmd = Kp (Omega_ref - Omega) + Ki int (Omega_ref - Omega).
   In pitch this is the law of Sec. 6.3, q'_cmd = K_q (q_ref - q) + K_iq int(...), with
   q_ref = cos(phi) K_theta (theta_ref - theta) + ... (so K_q K_theta (theta_ref - theta) - K_q q in level flight).
5. **NDI** (eq. 5.29, :mod:`models.ndi`): surfaces from Omega'_cmd with the on-board model of
   parameters p* (the case's known parameters; the uncertain ones nominal, or the law's ``ndi_<name>``
   tunables for the aircraft's ``INVERSE_MODEL_TOLERANCES``), engaged incrementally: the stored offsets
   ``ndi_offset_*`` (set at engagement by :func:`engagement_parameters`) make the command equal the
   surfaces at engagement.

Inputs to the on-board model are measurements only: air-relative velocity from Vtas, alpha^ and
beta^, body rates, barometric height (density), the engine states that give the measured thrusts, no wind.

The aircraft (interface of :mod:`models.aircraft`) is an argument of every function that needs it
(``aircraft=None``: :data:`models.aircraft.DEFAULT_AIRCRAFT`); :func:`parameters` gives the law's
parameter table for it, and the module's ``PARAMETERS`` is that of the default aircraft.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

import casadi as ca
import numpy as np

from models.aircraft import Aircraft, find_aircraft
from models.ndi import MomentInversion, aircraft_moment_inversion, engagement_offset
from models.parameters import Parameter, ParameterSet

__all__ = ["STATE_NAMES", "MEASUREMENTS", "REFERENCES", "parameters", "law",
           "onboard_parameters", "engagement_parameters", "alpha_filter_start", "initial_state"]

_GAIN = "assumption: start value of the tuning (project choice), thesis Table 5.3 gives no usable numbers"
_P = "thesis Sec. 5.4: inverse-model parameter p*_u, bounded by the model tolerance (30 %)"
_FILTER = ("thesis Sec. 5.1 (y_ref from a command filter) and Fig. 5.2 (Theta'_ref fed forward); "
           "off by default (the autopilots' outer loops shape their own commands), the value a set-up's choice")
_ENGAGE = "computed at engagement (thesis Sec. 5.3 initialisation), not a user setting"

_GAINS = ParameterSet([
    Parameter("sca_K_phi", 0.9, "1/s", "known", _GAIN, 0.1, 10.0, "bank attitude gain of KE (eq. 5.27)"),
    Parameter("sca_K_theta", 1.0, "1/s", "known", _GAIN, 0.1, 10.0, "pitch attitude gain of KE (Sec. 6.3)"),
    Parameter("sca_K_psi", 0.3, "1/s", "known", _GAIN, 0.01, 5.0, "heading gain of KE (eq. 5.27)"),
    Parameter("sca_Kpp", 1.5, "1/s", "known", _GAIN, 0.1, 20.0, "roll-rate proportional gain (eq. 5.30)"),
    Parameter("sca_Kip", 0.3, "1/s^2", "known", _GAIN, 0.0, 20.0, "roll-rate integral gain (eq. 5.30)"),
    Parameter("sca_K_q", 2.5, "1/s", "known", _GAIN, 0.1, 20.0, "pitch-rate gain (Sec. 6.3)"),
    Parameter("sca_Kiq", 0.5, "1/s^2", "known", _GAIN, 0.0, 20.0, "pitch-rate integral gain (eq. 5.30)"),
    Parameter("sca_Kpr", 1.5, "1/s", "known", _GAIN, 0.1, 20.0, "yaw-rate proportional gain (eq. 5.30)"),
    Parameter("sca_Kir", 0.3, "1/s^2", "known", _GAIN, 0.0, 20.0, "yaw-rate integral gain (eq. 5.30)"),
    Parameter("sca_w_phi", 0.0, "rad/s", "known", _FILTER, 0.0, 10.0,
              "natural frequency of the bank command model (0: none, phi_ref enters eq. 5.27 directly)"),
    Parameter("sca_zeta_phi", 0.8, "1", "known", _FILTER, 0.1, 2.0, "damping of the bank command model"),
    Parameter("sca_tau_alpha", 1.0, "s", "known", "thesis Sec. 5.3 (eq. 5.31: 1 s)", 0.05, 10.0,
              "time constant of the complementary alpha filter"),
    Parameter("sca_K1_beta", 0.2, "1/s^2", "known", "thesis Sec. 5.3 (Fig. 5.6: K1 = 0.2)", 0.0, 10.0,
              "integral gain of the sideslip estimator"),
    Parameter("sca_K2_beta", 1.0, "1/s", "known", "thesis Sec. 5.3 (Fig. 5.6: K2 = 1)", 0.0, 10.0,
              "proportional gain of the sideslip estimator"),
])
_OFFSETS = ParameterSet([Parameter(f"ndi_offset_{s}", 0.0, "rad", "known", _ENGAGE, -1.0, 1.0,
                                   f"engagement offset of {s}") for s in ("dA", "dT", "dR")])

STATE_NAMES = ("int_p", "int_q", "int_r", "alpha_filter", "beta_hat", "beta_int", "phi_cmd", "phi_cmd_dot")
"""Integrals of the rate errors [rad], alpha^ - alpha_i [rad], beta^ [rad], estimator integral [rad/s],
the bank command model's phi_m [rad] and phi_m' [rad/s] (at rest without the model)."""
MEASUREMENTS = ("p", "q", "r", "phi", "theta", "psi", "Vtas", "alpha", "ny", "h_dot", "h_baro", "thrust1",
                "thrust2")
"""Sensor channels the law reads (names of :data:`models.sensors.CHANNEL_NAMES`)."""
REFERENCES = ("phi_ref", "theta_ref", "psi_ref")
"""Commanded bank, pitch attitude and heading [rad]."""


@lru_cache(maxsize=8)
def parameters(aircraft: Aircraft | str | None = None) -> ParameterSet:
    """The law's parameters for ``aircraft``: gains, the inverse model's ``ndi_<name>`` for each of its
    ``INVERSE_MODEL_TOLERANCES`` (within that tolerance's range), the engagement offsets ``ndi_offset_*``."""
    ac = find_aircraft(aircraft)
    tolerances = [Parameter(f"ndi_{n}", 1.0, "1", "known", _P, ac.PARAMETERS[n].lower, ac.PARAMETERS[n].upper,
                            f"inverse model's {ac.PARAMETERS[n].description}") for n in ac.INVERSE_MODEL_TOLERANCES]
    return _GAINS + ParameterSet(tolerances) + _OFFSETS


def __getattr__(name: str):
    if name == "PARAMETERS":  # the default aircraft's table, found when first asked for
        return parameters()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@lru_cache(maxsize=8)
def _inversion(ac: Aircraft) -> MomentInversion:
    return aircraft_moment_inversion(ac, ground_effect=False)


@lru_cache(maxsize=8)
def _side_force_map(ac: Aircraft) -> ca.Function:
    """(Vtas, alpha, x, p) -> (ny, d ny / d beta) at beta = 0 [1, 1/rad] of the on-board model (velocity of x
    replaced by the air data). The RCAM's side force is linear in beta, so the map is exact there."""
    inv_rhs = ac.aircraft_function(ground_effect=False, backlash=False, limits=False, name=f"{ac.NAME}_onboard_ny")
    vtas, alpha, beta = ca.SX.sym("Vtas"), ca.SX.sym("alpha"), ca.SX.sym("beta")
    x, p = ca.SX.sym("x", len(ac.STATE_NAMES)), ca.SX.sym("p", len(ac.PARAMETERS))
    x_b = ca.vertcat(_air_velocity(vtas, alpha, beta), x[3:])
    ny = inv_rhs(x_b, ca.DM.zeros(len(ac.INPUT_NAMES)), ca.DM.zeros(3), p, 0.0)[1][ac.OUTPUT_NAMES.index("ny")]
    at_zero = [ca.substitute(e, beta, 0.0) for e in (ny, ca.jacobian(ny, beta))]
    return ca.Function("ny_of_beta", [vtas, alpha, x, p], at_zero)


def _air_velocity(vtas, alpha, beta):
    return vtas * ca.vertcat(ca.cos(alpha) * ca.cos(beta), ca.sin(beta), ca.sin(alpha) * ca.cos(beta))


def _onboard_value(p: Mapping, name: str, ac: Aircraft):
    """p* of one aircraft parameter: the law's ``ndi_*`` value for the aircraft's
    ``INVERSE_MODEL_TOLERANCES``, the nominal value for the other uncertain ones (the computer cannot
    know them), the case's otherwise."""
    if name in ac.INVERSE_MODEL_TOLERANCES:
        return p[f"ndi_{name}"]
    q = ac.PARAMETERS[name]
    return q.nominal if q.kind == "uncertain" else p[name]


def onboard_parameters(p: Mapping[str, ca.SX], aircraft: Aircraft | str | None = None) -> ca.SX:
    """The on-board model's parameter vector p* (the aircraft's ``PARAMETERS`` order): the known and
    environment parameters p_k of the case, the uncertain ones p*_u of the law (thesis eq. 5.29)."""
    ac = find_aircraft(aircraft)
    return ca.vertcat(*[_onboard_value(p, n, ac) for n in ac.PARAMETERS.names])


def _onboard_state(m: Mapping[str, ca.SX], alpha_hat, beta_hat, surfaces, ac: Aircraft) -> ca.SX:
    """Aircraft state of the on-board model from measurements (air-relative velocity, no wind)."""
    x = {n: 0.0 for n in ac.STATE_NAMES}
    x.update(p=m["p"], q=m["q"], r=m["r"], phi=m["phi"], theta=m["theta"], h=m["h_baro"])
    x.update(ac.onboard_engine_states(m))
    x.update(zip(ac.SURFACES, surfaces))
    v = _air_velocity(m["Vtas"], alpha_hat, beta_hat)
    x.update(u=v[0], v=v[1], w=v[2])
    return ca.vertcat(*[x[n] for n in ac.STATE_NAMES])


def law(m: Mapping[str, ca.SX], ref: Mapping[str, ca.SX], s: ca.SX, p: Mapping[str, ca.SX],
        aircraft: Aircraft | str | None = None) -> tuple[ca.SX, ca.SX, dict[str, ca.SX]]:
    """(state derivative, surface commands (dA_c, dT_c, dR_c) [rad], named signals) of the law.

    ``m``: measurements by name (:data:`MEASUREMENTS`, SI, rad); ``ref``: :data:`REFERENCES`;
    ``s``: states (:data:`STATE_NAMES`); ``p``: parameters by name (the aircraft's and :func:`parameters`).
    The sideslip estimate uses the rudder command of the same frame (the surfaces depend on the
    states only, so there is no algebraic loop).
    """
    ac = find_aircraft(aircraft)
    G = ac.GRAVITY
    int_p, int_q, int_r, a_filt, beta_hat, beta_int, phi_m, phi_m_dot = ca.vertsplit(s)
    p_star = onboard_parameters(p, ac)
    # 1. estimation: complementary alpha filter (eq. 5.31, 5.32), sideslip estimator (Fig. 5.6, eq. 5.34)
    alpha_i = m["theta"] - ca.asin(m["h_dot"] / m["Vtas"])
    alpha_hat = a_filt + alpha_i
    beta_dot_i = ((m["ny"] * G + G * ca.sin(m["phi"]) * ca.cos(m["theta"])) / m["Vtas"]
                  - m["r"] * ca.cos(alpha_hat) + m["p"] * ca.sin(alpha_hat))
    # 2. bank command model (second order, sca_w_phi > 0): its rate and acceleration fed forward (doc item 2)
    w_m, on = p["sca_w_phi"], p["sca_w_phi"] > 0.0
    phi_m_ddot = ca.if_else(on, w_m**2 * (ref["phi_ref"] - phi_m) - 2 * p["sca_zeta_phi"] * w_m * phi_m_dot, 0.0)
    phi_c = ca.if_else(on, phi_m, ref["phi_ref"])
    # 3. attitude loops through the kinematics (eq. 5.27), coordinated-turn yaw-rate reference
    psi_dot_ref = G * ca.tan(phi_c) / m["Vtas"]
    phi_d = ca.if_else(on, phi_m_dot, 0.0) + p["sca_K_phi"] * (phi_c - m["phi"])
    theta_d = p["sca_K_theta"] * (ref["theta_ref"] - m["theta"])
    psi_d = psi_dot_ref + p["sca_K_psi"] * (ref["psi_ref"] - m["psi"])
    sf, cf, st, ct = ca.sin(m["phi"]), ca.cos(m["phi"]), ca.sin(m["theta"]), ca.cos(m["theta"])
    omega_ref = ca.vertcat(phi_d - st * psi_d, cf * theta_d + sf * ct * psi_d, -sf * theta_d + cf * ct * psi_d)
    # 4. PI rate loops (eq. 5.30), the model's acceleration fed forward in roll
    err = omega_ref - ca.vertcat(m["p"], m["q"], m["r"])
    kp = ca.vertcat(p["sca_Kpp"], p["sca_K_q"], p["sca_Kpr"])
    ki = ca.vertcat(p["sca_Kip"], p["sca_Kiq"], p["sca_Kir"])
    nu = kp * err + ki * ca.vertcat(int_p, int_q, int_r) + ca.vertcat(phi_m_ddot, 0.0, 0.0)
    # 5. incremental NDI (eq. 5.29)
    x_hat = _onboard_state(m, alpha_hat, beta_hat, (0, 0, 0), ac)
    offset = ca.vertcat(p["ndi_offset_dA"], p["ndi_offset_dT"], p["ndi_offset_dR"])
    surfaces = _inversion(ac).inverse(nu, x_hat, ca.DM.zeros(3), p_star, 0.0) + offset
    ny0, ny_beta = _side_force_map(ac)(m["Vtas"], alpha_hat,
                                       _onboard_state(m, alpha_hat, 0.0, (0, 0, surfaces[2]), ac), p_star)
    beta_est = (m["ny"] - ny0) / ny_beta
    s_dot = ca.vertcat(err, (m["alpha"] - alpha_hat) / p["sca_tau_alpha"],
                       beta_dot_i + p["sca_K2_beta"] * (beta_est - beta_hat) + beta_int,
                       p["sca_K1_beta"] * (beta_est - beta_hat), ca.if_else(on, phi_m_dot, 0.0), phi_m_ddot)
    signals = {"phi_cmd": phi_c, "alpha_hat": alpha_hat, "beta_hat": beta_hat, "beta_est": beta_est,
               "psi_dot_ref": psi_dot_ref,
               "p_ref": omega_ref[0], "q_ref": omega_ref[1], "r_ref": omega_ref[2],
               "p_dot_cmd": nu[0], "q_dot_cmd": nu[1], "r_dot_cmd": nu[2]}
    return s_dot, surfaces, signals


def engagement_parameters(x_trim: np.ndarray, p_vec: np.ndarray, tunables: Mapping[str, float],
                          aircraft: Aircraft | str | None = None) -> dict[str, float]:
    """``ndi_offset_*`` [rad] for engagement at the aircraft state ``x_trim`` (no wind in the air-relative
    state; the aircraft's ``STATE_NAMES`` order), with the case's parameters ``p_vec`` (its
    ``PARAMETERS`` order) and the law's tunables by name (nominal where absent)."""
    ac = find_aircraft(aircraft)
    names = ac.PARAMETERS.names
    values = {**dict(zip(names, p_vec)), **{q.name: q.nominal for q in parameters(ac)}, **tunables}
    p_star = np.array([float(_onboard_value(values, n, ac)) for n in names])
    offset = np.array(engagement_offset(_inversion(ac), x_trim, np.zeros(3), p_star)).ravel()
    return dict(zip(("ndi_offset_dA", "ndi_offset_dT", "ndi_offset_dR"), offset.tolist()))


def alpha_filter_start(measured: Mapping[str, np.ndarray]) -> np.ndarray:
    """The alpha filter's state alpha^ - alpha_i [rad] at which alpha^ equals the measured alpha, from the
    readings at engagement by name (``alpha``, ``theta`` [rad], ``h_dot``, ``Vtas`` [m/s]; alpha_i as the
    law forms it): the filter starts on the vane, gust included, with no transient."""
    alpha_i = np.asarray(measured["theta"]) - np.arcsin(np.asarray(measured["h_dot"]) / np.asarray(measured["Vtas"]))
    return np.asarray(measured["alpha"]) - alpha_i


def initial_state(alpha: float, theta: float, gamma: float) -> np.ndarray:
    """Law states at engagement in steady flight at angle of attack ``alpha``, pitch ``theta`` and air-path
    angle ``gamma`` [rad]: zero integrals and sideslip estimate, alpha^ = alpha (filter state alpha - alpha_i),
    the bank command model at rest at wings level (the level-flight scenario's bank reference at engagement)."""
    return np.array([0.0, 0.0, 0.0, alpha - (theta - gamma), 0.0, 0.0, 0.0, 0.0])
