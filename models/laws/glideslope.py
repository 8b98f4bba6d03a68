"""Glide slope mode (thesis Sec. 6.3, Fig. 6.6, eq. 6.6): the flight-path angle error for TECS.

gamma_e = (K_h dh^ + dh') / V, eq. 6.6 with dh the height below the beam [m] (positive when low) and
dh' = -Vgnd tan(theta_GS) - h' its rate (the beam descends at Vgnd tan(theta_GS)). The ILS height
deviation is noisy and, close in, jumpy; the complementary vertical-speed filter of Fig. 6.6 blends it
with the inertial vertical speed: dh^' = dh' + (dh_ILS - dh^) / tau_h, so dh^ follows the ILS at low
and the vertical speed at high frequencies. dh_ILS is the angular deviation times the distance to the
glide path antenna, that distance estimated from the barometric height (h / tan(theta_GS)).
The mode is engaged from the start: the landings start established on the beam (capture outside the
scenario; assumption). For the capture/offset step of the glide slope set-up the glide-path reference
can be offset: ``offset`` [m] above the beam (``gs_ref_offset``, stepped by the controller at its
``ap_step_t``; 0 by default) enters as gamma_e = (K_h (dh^ + offset) + dh') / V, the filter still
estimating the deviation from the beam.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca

from models.parameters import Parameter, ParameterSet

__all__ = ["PARAMETERS", "STATE_NAMES", "height_above_beam", "law"]

PARAMETERS = ParameterSet([
    Parameter("gs_K_h", 0.15, "1/s", "known", "assumption: start value of the tuning (thesis Table 6.4 tunable K_h)",
              0.0, 2.0, "vertical speed per metre below the beam"),
    Parameter("gs_tau_h", 4.0, "s", "known", "assumption: start value of the tuning (thesis Table 6.4 tunable tau_h)",
              0.2, 30.0, "time constant of the complementary vertical-speed filter"),
    Parameter("gs_ref_offset", 0.0, "m", "known",
              "scenario definition of the glide slope set-up (docs/autoland-setups.md, Table 6.4: offset step)",
              -50.0, 50.0, "glide-path reference offset above the beam after the command step"),
])
STATE_NAMES = ("gs_dh_hat",)
"""Filtered height below the beam [m]."""
_H_MIN = 10.0  # m, floor of the height used for the distance estimate (assumption)


def height_above_beam(gs_dev: ca.SX, h_baro: ca.SX, p: Mapping[str, ca.SX]) -> ca.SX:
    """Height of the ILS antenna above the beam [m] from the deviation [uA] (75 uA at 0.12 theta_GS,
    docs/models/autoland.md sec. 3), the distance to the antenna estimated from the barometric height [m]."""
    theta_gs = p["glide_path_angle"]
    return gs_dev * (0.12 * theta_gs / 75.0) * ca.fmax(h_baro, _H_MIN) / ca.tan(theta_gs)


def law(m: Mapping[str, ca.SX], s: ca.SX, p: Mapping[str, ca.SX],
        offset: ca.SX | float = 0.0) -> tuple[ca.SX, ca.SX, dict[str, ca.SX]]:
    """(state derivative, gamma_e [rad], signals) of the glide slope mode for a glide-path reference
    ``offset`` [m] above the beam (module doc)."""
    v_gnd = ca.fmax(m["Vgnd"], 10.0)
    dh_rate = -v_gnd * ca.tan(p["glide_path_angle"]) - m["h_dot"]
    dh_ils = -height_above_beam(m["gs_dev"], m["h_baro"], p)
    gamma_e = (p["gs_K_h"] * (s[0] + offset) + dh_rate) / v_gnd
    return dh_rate + (dh_ils - s[0]) / p["gs_tau_h"], gamma_e, {"gs_dh": dh_ils, "gs_dh_hat": s[0]}
