"""A simple stand-in autopilot for the landing model: glide path and speed hold, fixed-gain flare, retard.

Not the thesis's controller (that is the set-ups' job, docs/autoland-setups.md); a plain classical law,
written as CasADi expressions of the sampled measurements so that it runs inside the compiled
simulation, with its own discrete states and tunable gains (all named below, values are project
choices giving a stable approach of the RCAM at 50 Hz; assumption, not tuned for certification).

Longitudinal: a sink-rate command (glide path: -V_gnd tan(theta_GS) - K_h dh, dh the height above the
beam estimated from the glide slope deviation and the barometric height; flare, latched below
H_flare radio height: -(H_ra + H_bias) / tau_flare) is followed through a PI on the path error that
sets the pitch attitude command (proportional gain K_flare instead of K_path in the flare); the tailplane holds pitch by proportional attitude and rate
feedback about the trim at engagement. The throttle holds the calibrated airspeed (PI) until the
retard, latched below H_retard radio height, which commands idle.
Lateral: wings-level roll loop with a localiser track (bank command from the lateral offset estimated
from the localiser deviation, and from the track angle), and a yaw damper.
Modes: flare and retard are latched states (once set they stay), switched with ``if_else``.

The module is a controller for :class:`models.scenarios.landing.LandingModel`: ``PARAMETERS`` (tunables),
``STATE_NAMES``, ``MEASUREMENTS`` (the sensor channels it reads), ``step`` and ``initial_state``.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca
import numpy as np

from models.environment.ils import FULL_SCALE_UA
from models.environment.units import DEG
from models.parameters import Parameter, ParameterSet

__all__ = ["PARAMETERS", "STATE_NAMES", "MEASUREMENTS", "step", "initial_state"]

_T = "assumption: stand-in autopilot gain (project choice)"
PARAMETERS = ParameterSet([
    Parameter("ap_K_theta", 2.0, "rad/rad", "known", _T, 0.0, 20.0, "tailplane per pitch attitude error"),
    Parameter("ap_K_q", 1.0, "rad/(rad/s)", "known", _T, 0.0, 20.0, "tailplane per pitch rate"),
    Parameter("ap_K_path", 1.5, "rad/rad", "known", _T, 0.0, 20.0, "pitch command per path angle error"),
    Parameter("ap_K_flare", 3.0, "rad/rad", "known", _T, 0.0, 20.0, "pitch command per path angle error in the flare"),
    Parameter("ap_K_path_i", 0.3, "1/s", "known", _T, 0.0, 10.0, "integral gain of the path loop"),
    Parameter("ap_K_h", 0.15, "1/s", "known", _T, 0.0, 5.0, "sink-rate command per metre above the beam"),
    Parameter("ap_K_v", 0.01, "rad/(m/s)", "known", _T, 0.0, 1.0, "throttle per airspeed error"),
    Parameter("ap_K_v_i", 0.001, "rad/(m s)", "known", _T, 0.0, 1.0, "integral gain of the speed loop"),
    Parameter("ap_H_flare", 15.0, "m", "known", "assumption: docs/models/autoland.md sec. 3 (flare near 15 m radio height)",
              0.0, 50.0, "radio height of flare initiation"),
    Parameter("ap_H_retard", 6.0, "m", "known", "thesis's tuned value (docs/autoland-setups.md)", 0.0, 50.0,
              "radio height of the throttle retard"),
    Parameter("ap_H_bias", -2.9, "m", "known",
              "assumption: the RCAM's radio antenna is about 4.3 m above the main gear at touchdown, so the "
              "flare aims at the gear 1.4 m below the runway (the thesis's 1.4 m on ATTAS)", -10.0, 10.0,
              "height bias of the exponential flare"),
    Parameter("ap_tau_flare", 3.5, "s", "known",
              "assumption: (H_flare + H_bias) / tau matches the 3 deg sink rate at 70 m/s", 0.5, 20.0,
              "time constant of the exponential flare"),
    Parameter("ap_K_phi", 1.0, "rad/rad", "known", _T, 0.0, 20.0, "aileron per bank error"),
    Parameter("ap_K_p", 0.5, "rad/(rad/s)", "known", _T, 0.0, 20.0, "aileron per roll rate"),
    Parameter("ap_K_r", 1.0, "rad/(rad/s)", "known", _T, 0.0, 20.0, "rudder per yaw rate (yaw damper)"),
    Parameter("ap_K_y", 0.0225, "1/s^2", "known", _T, 0.0, 1.0, "lateral acceleration per metre of offset"),
    Parameter("ap_K_ydot", 0.24, "1/s", "known", _T, 0.0, 5.0, "lateral acceleration per m/s of drift"),
    Parameter("ap_phi_max", 10 * DEG, "rad", "known", _T, 0.0, 30 * DEG, "bank command limit"),
])

MEASUREMENTS = ("Vcas", "Vgnd", "p", "q", "r", "phi", "theta", "chi", "h_dot", "gs_dev", "loc_dev", "h_radio",
                "h_baro")
"""The channels of :data:`models.sensors.CHANNEL_NAMES` this autopilot reads."""
STATE_NAMES = ("I_v", "I_path", "flare", "retard", "V_ref", "theta_0", "dT_0", "thr_0")
_G = 9.81  # m/s^2, RCAM gravity
_I_PATH_MAX = 0.2  # rad s, anti-windup bound of the path integrator (assumption)
_I_V_MAX = 100.0  # m, anti-windup bound of the speed integrator (assumption)


def _clip(x, bound):
    return ca.fmin(ca.fmax(x, -bound), bound)


def step(m: Mapping[str, ca.SX], xa: ca.SX, p: Mapping[str, ca.SX], dt: float) -> tuple[ca.SX, ca.SX, dict[str, ca.SX]]:
    """Commands ``(dA_c, dT_c, dR_c, dth1_c, dth2_c)`` [rad], next states and mode signals.

    ``m``: measurements by channel name (:data:`models.sensors.CHANNEL_NAMES`); ``xa``: states
    :data:`STATE_NAMES`; ``p``: parameters by name (these tunables and the ILS data); ``dt`` [s].
    """
    I_v, I_path, flare, retard, V_ref, theta_0, dT_0, thr_0 = ca.vertsplit(xa)
    theta_gs = p["glide_path_angle"]
    tan_gs = ca.tan(theta_gs)
    h_est = ca.fmax(m["h_baro"], 10.0)
    gs_rad = m["gs_dev"] * (0.12 * theta_gs / 75.0)  # uA back to angle (75 uA at 0.12 theta_GS)
    dh = gs_rad * h_est / tan_gs  # height above the beam, distance to the antenna from the height
    flare_next = ca.fmax(flare, ca.if_else(m["h_radio"] < p["ap_H_flare"], 1.0, 0.0))
    retard_next = ca.fmax(retard, ca.if_else(m["h_radio"] < p["ap_H_retard"], 1.0, 0.0))
    v_gnd = ca.fmax(m["Vgnd"], 10.0)
    sink_glide = -v_gnd * tan_gs - p["ap_K_h"] * dh
    sink_flare = -(m["h_radio"] + p["ap_H_bias"]) / p["ap_tau_flare"]
    h_dot_cmd = ca.if_else(flare_next > 0.5, sink_flare, sink_glide)
    path_err = (h_dot_cmd - m["h_dot"]) / v_gnd
    I_path_next = _clip(I_path + dt * path_err, _I_PATH_MAX)
    k_path = ca.if_else(flare_next > 0.5, p["ap_K_flare"], p["ap_K_path"])
    theta_cmd = theta_0 + k_path * path_err + p["ap_K_path_i"] * I_path_next
    dT_c = dT_0 + p["ap_K_theta"] * (m["theta"] - theta_cmd) + p["ap_K_q"] * m["q"]

    v_err = V_ref - m["Vcas"]
    I_v_next = _clip(I_v + dt * v_err, _I_V_MAX)
    thr_hold = thr_0 + p["ap_K_v"] * v_err + p["ap_K_v_i"] * I_v_next
    thr_c = ca.if_else(retard_next > 0.5, p["min_throttle"], thr_hold)

    x_loc = p["runway_length"] + p["loc_antenna_beyond_end"]
    loc_half = ca.fmin(ca.atan2(p["loc_course_width"], x_loc), 3 * DEG)
    d_loc = x_loc - p["gs_antenna_x"] + h_est / tan_gs  # distance to the localiser antenna, estimated
    y_est = ca.tan(m["loc_dev"] * loc_half / FULL_SCALE_UA) * d_loc
    phi_cmd = _clip(-(p["ap_K_y"] * y_est + p["ap_K_ydot"] * v_gnd * ca.sin(m["chi"])) / _G, p["ap_phi_max"])
    dA_c = p["ap_K_phi"] * (m["phi"] - phi_cmd) + p["ap_K_p"] * m["p"]
    dR_c = p["ap_K_r"] * m["r"]

    cmd = ca.vertcat(dA_c, dT_c, dR_c, thr_c, thr_c)
    xa_next = ca.vertcat(I_v_next, I_path_next, flare_next, retard_next, V_ref, theta_0, dT_0, thr_0)
    return cmd, xa_next, {"flare": flare_next, "retard": retard_next, "theta_cmd": theta_cmd,
                          "h_dot_cmd": h_dot_cmd, "phi_cmd": phi_cmd}


def initial_state(trim: Mapping[str, np.ndarray], measured: Mapping[str, np.ndarray]) -> np.ndarray:
    """States (8, N) at engagement from the trim values by name (``V_ref`` [m/s, calibrated], the
    aircraft states ``theta``, ``dT``, ``thr1`` [rad]): integrators zero, modes off, trim values held.
    The readings at engagement (``measured``) are not needed: the stand-in has no filter to start."""
    z = np.zeros_like(np.asarray(trim["V_ref"], dtype=float))
    return np.vstack([z, z, z, z, trim["V_ref"], trim["theta"], trim["dT"], trim["thr1"]])
