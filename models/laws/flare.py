"""Flare law (thesis Sec. 6.3, Figs. 6.7 and 6.8) and the throttle retard.

* **Initiation** when the radio height falls below ``fl_H_flare`` (latched by the mode logic).
* **Runway-relative sink rate** (Fig. 6.8): a complementary filter of the radio height H_ra and the
  inertial vertical speed h', reset at flare initiation (H^ = H_ra, b^ = 0):
  H^' = h' + b^ + K_H1 (H_ra - H^), b^' = K_H2 (H_ra - H^). b^ estimates the rate at which the runway
  surface rises under the aircraft (a runway slope times the ground speed), so h'_rwy = h' + b^ is
  the sink rate relative to the runway (thesis Sec. 6.8: even a 1 % slope matters).
* **Exponential sink-rate law**: h'_cmd = -(H^ + H_bias) / tau_h'.
* **Pitch command**: theta_c = K_FW theta^_0 + K_RW (h'_cmd - h'_rwy) + K_FL (h'_cmd,0 - h'_cmd), with
  theta^_0 the recursive mean of the approach pitch command (a first-order filter, time constant
  ``fl_tau_theta0``, 30 s as the thesis's Fig. 6.23; held from flare initiation), and
  h'_cmd,0 = -(H_flare + H_bias) / tau_h' the sink-rate command at initiation: K_FL (negative) feeds
  the commanded reduction of the sink rate forward into pitch (about 1 / V per m/s). Reading of
  Fig. 6.7, whose block labels are lost in the text: the roles of K_FL, K_FW and K_RW are a project
  assumption; their values start at the thesis's tuned ones (docs/autoland-setups.md).
* **Pitch-rate ramp**: the pitch reference moves towards theta_c at most ``fl_theta_ramp`` [rad/s].
* **Retard** when the radio height falls below ``fl_H_retard``: idle throttle.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca

from models.parameters import Parameter, ParameterSet

__all__ = ["PARAMETERS", "STATE_NAMES", "law", "runway_sink_rates", "sink_rate_command"]

_TUNED = "thesis's tuned value (docs/autoland-setups.md)"
_A = "assumption: project choice"
_READ = ("assumption: start value for this reading of Fig. 6.7 (the thesis's tuned K_FL -0.04, K_RW 0.12, "
         "docs/autoland-setups.md, make the RCAM's flare oscillate: measured, nominal landing)")
PARAMETERS = ParameterSet([
    Parameter("fl_H_flare", 12.1, "m", "known", _TUNED, 5.0, 30.0, "radio height of flare initiation"),
    Parameter("fl_H_retard", 6.0, "m", "known", _TUNED, 0.0, 20.0, "radio height of the throttle retard"),
    Parameter("fl_H_bias", 1.4, "m", "known", _TUNED, -10.0, 10.0, "height bias of the exponential flare"),
    Parameter("fl_tau_h", 3.9, "s", "known", _TUNED, 0.5, 15.0, "time constant tau_h' of the exponential flare"),
    Parameter("fl_theta_ramp", 0.18, "rad/s", "known", _TUNED, 0.005, 1.0, "pitch-rate ramp limit of the flare"),
    Parameter("fl_K_FL", -0.03, "rad/(m/s)", "known", _READ, -0.5, 0.5,
              "pitch feed-forward per commanded sink-rate reduction"),
    Parameter("fl_K_FW", 1.0, "1", "known", _TUNED, 0.0, 2.0, "weight of the approach pitch feed-forward"),
    Parameter("fl_K_RW", 0.05, "rad/(m/s)", "known", _READ, 0.0, 1.0, "pitch per runway-relative sink-rate error"),
    Parameter("fl_tau_theta0", 30.0, "s", "known",
              "thesis Fig. 6.23 (filtered tau = 30 s); assumption as a first-order filter",
              1.0, 100.0, "time constant of the recursive mean of the approach pitch command"),
    Parameter("fl_K_H1", 1.0, "1/s", "known", _A, 0.05, 10.0, "height gain of the runway-relative sink-rate filter"),
    Parameter("fl_K_H2", 0.25, "1/s^2", "known", _A, 0.0, 10.0, "slope gain of the runway-relative sink-rate filter"),
])
STATE_NAMES = ("fl_H_hat", "fl_b_hat", "fl_theta0")
"""Filtered radio height [m], runway rise rate [m/s], recursive mean of the approach pitch command [rad]."""


def sink_rate_command(H: ca.SX, p: Mapping[str, ca.SX]) -> ca.SX:
    """Exponential flare h'_cmd [m/s, up positive] at the runway-relative height ``H`` [m]."""
    return -(H + p["fl_H_bias"]) / p["fl_tau_h"]


def runway_sink_rates(m: Mapping[str, ca.SX], s: ca.SX, p: Mapping[str, ca.SX]) -> tuple[ca.SX, ca.SX]:
    """(h'_cmd, h'_rwy) [m/s, up positive]: the flare's sink-rate command and the runway-relative vertical speed."""
    return sink_rate_command(s[0], p), m["h_dot"] + s[1]


def law(m: Mapping[str, ca.SX], s: ca.SX, theta_c_approach: ca.SX, flare: ca.SX,
        p: Mapping[str, ca.SX]) -> tuple[ca.SX, ca.SX, ca.SX, dict[str, ca.SX]]:
    """(state derivative, pitch command theta_c [rad], sink-rate error h'_cmd - h'_rwy [m/s], signals).

    ``theta_c_approach`` the approach pitch command [rad] (TECS) the mean follows before the flare;
    ``flare`` 1 in the flare (the filters run from their reset, the mean holds), else 0."""
    H_hat, b_hat, theta0 = ca.vertsplit(s)
    e_H = m["h_radio"] - H_hat
    h_dot_cmd, h_dot_rwy = runway_sink_rates(m, s, p)
    error = h_dot_cmd - h_dot_rwy
    theta_c = (p["fl_K_FW"] * theta0 + p["fl_K_RW"] * error
               + p["fl_K_FL"] * (sink_rate_command(p["fl_H_flare"], p) - h_dot_cmd))
    s_dot = ca.vertcat(flare * (h_dot_rwy + p["fl_K_H1"] * e_H), flare * p["fl_K_H2"] * e_H,
                       (1.0 - flare) * (theta_c_approach - theta0) / p["fl_tau_theta0"])
    return s_dot, theta_c, error, {"h_dot_cmd": h_dot_cmd, "h_dot_rwy": h_dot_rwy, "theta_c_flare": theta_c}
