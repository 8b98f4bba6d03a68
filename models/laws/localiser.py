"""Localiser track: the bank reference to the SCA that holds the runway centreline (assumption).

The thesis's lateral modes are outside its text (Sec. 6.3 discusses the longitudinal functions only),
so this law is the project's: the lateral offset y^ [m, right positive] from the localiser deviation
(docs/models/autoland.md sec. 3: sector from the course width at the localiser antenna, the distance
to it estimated from the barometric height on the glide path) and its rate Vgnd sin(chi) give a
lateral acceleration demand a_y = -(K_y y^ + K_ydot y^') and the coordinated-turn bank
phi_ref = a_y / g, limited to phi_max. The heading reference is the measured heading (no heading
error: the SCA's yaw law then only coordinates the turn), so the aircraft crabs into a crosswind.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca

from models.aircraft import Aircraft, find_aircraft
from models.environment.ils import FULL_SCALE_UA
from models.environment.units import DEG
from models.parameters import Parameter, ParameterSet

__all__ = ["PARAMETERS", "lateral_offset", "references"]

_H_MIN = 10.0  # m, floor of the height used for the distance estimate (assumption)
_A = "assumption: localiser track of the project (the thesis's lateral modes are not in its text)"
PARAMETERS = ParameterSet([
    Parameter("loc_K_y", 0.0225, "1/s^2", "known", _A, 0.0, 1.0, "lateral acceleration per metre of offset"),
    Parameter("loc_K_ydot", 0.24, "1/s", "known", _A, 0.0, 5.0, "lateral acceleration per m/s of drift"),
    Parameter("loc_phi_max", 10 * DEG, "rad", "known", _A, 0.0, 30 * DEG, "bank reference limit"),
])


def lateral_offset(loc_dev: ca.SX, h_baro: ca.SX, p: Mapping[str, ca.SX]) -> ca.SX:
    """Lateral offset of the localiser antenna from the centreline [m] from the deviation [uA]."""
    x_loc = p["runway_length"] + p["loc_antenna_beyond_end"]
    loc_half = ca.fmin(ca.atan2(p["loc_course_width"], x_loc), 3 * DEG)
    d_loc = x_loc - p["gs_antenna_x"] + ca.fmax(h_baro, _H_MIN) / ca.tan(p["glide_path_angle"])
    return ca.tan(loc_dev * loc_half / FULL_SCALE_UA) * d_loc


def references(m: Mapping[str, ca.SX], p: Mapping[str, ca.SX],
               aircraft: Aircraft | str | None = None) -> dict[str, ca.SX]:
    """Bank and heading references [rad] of the SCA (module doc) and the offset estimate ``loc_y`` [m];
    ``aircraft`` gives the gravity (None: the default aircraft)."""
    G = find_aircraft(aircraft).GRAVITY
    y = lateral_offset(m["loc_dev"], m["h_baro"], p)
    a_y = -(p["loc_K_y"] * y + p["loc_K_ydot"] * ca.fmax(m["Vgnd"], 10.0) * ca.sin(m["chi"]))
    phi = ca.fmin(ca.fmax(a_y / G, -p["loc_phi_max"]), p["loc_phi_max"])
    return {"phi_ref": phi, "psi_ref": m["psi"], "loc_y": y}
