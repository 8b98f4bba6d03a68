"""ILS glide slope and localiser deviations in micro-amps (docs/models/autoland.md sec. 3).

Glide slope: the deviation angle is the elevation of the aircraft's antenna seen from the foot of the
glide path antenna (286.2 m past the threshold, 120 m to the right, at threshold elevation whatever
the runway slope) minus the beam angle theta_GS (+ the beam bias); 75 uA at 0.12 theta_GS, clipped at
+-150 uA, positive when the aircraft is above the path. A drawn glide path angle changes theta_GS and
the scale, the antenna stays where it is.
Localiser: angle of the antenna from the centreline seen from the localiser antenna (300 m beyond
the runway end, assumed); 150 uA (0.155 DDM) at 105 m off the centreline at the threshold, the half
sector being at most 3 deg; clipped at +-150 uA, positive when the aircraft is right of the centreline.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca

from models.environment.units import DEG
from models.parameters import Parameter, ParameterSet

__all__ = ["ILS_PARAMETERS", "FULL_SCALE_UA", "glide_slope_error", "glide_slope_deviation",
           "localiser_deviation"]

FULL_SCALE_UA = 150.0  # uA, full-scale deflection of both ILS receivers (docs/models/autoland.md sec. 3)
_GS_UA_AT_SECTOR = 75.0  # uA at 0.12 theta_GS (ICAO sector width; scale assumed, docs/models/autoland.md sec. 3)
_GS_SECTOR = 0.12  # fraction of theta_GS giving 75 uA
_LOC_UA_AT_SECTOR = 150.0  # uA (0.155 DDM) at the localiser half-sector edge
_LOC_HALF_SECTOR_MAX = 3.0 * DEG  # rad, sector width at most 6 deg

ILS_PARAMETERS = ParameterSet([
    Parameter("glide_path_angle", 3.0 * DEG, "rad", "environment",
              "docs/models/autoland.md sec. 3 (3 deg); sec. 5: uniform 2.5 to 3.25 deg", lower=2.0 * DEG, upper=4.0 * DEG),
    Parameter("gs_beam_bias_ratio", 0.0, "1", "environment",
              "docs/models/autoland.md sec. 5: normal, sd 0.04 theta_GS", lower=-0.3, upper=0.3,
              description="beam angle bias as a fraction of theta_GS (positive: beam steeper)"),
    Parameter("gs_antenna_x", 286.2, "m", "environment",
              "docs/models/autoland.md sec. 3: 15 m reference datum height / tan 3 deg", lower=0.0, upper=600.0),
    Parameter("gs_antenna_y", 120.0, "m", "environment", "assumption: docs/models/autoland.md sec. 3 (120 m right)",
              lower=-300.0, upper=300.0),
    Parameter("loc_antenna_beyond_end", 300.0, "m", "environment",
              "assumption: docs/models/autoland.md sec. 3 (300 m beyond the runway end)", lower=0.0, upper=1000.0),
    Parameter("loc_course_width", 105.0, "m", "environment",
              "docs/models/autoland.md sec. 3: 150 uA at +-105 m from the centreline at the threshold",
              lower=50.0, upper=200.0),
])


def glide_slope_error(x: ca.SX | float, y: ca.SX | float, h: ca.SX | float,
                      p: Mapping[str, ca.SX | float]) -> ca.SX | float:
    """Angular deviation [rad] from the (biased) glide path of an antenna at runway (x, y, h) [m]."""
    ground_range = ca.sqrt((p["gs_antenna_x"] - x) ** 2 + (y - p["gs_antenna_y"]) ** 2)
    beam = p["glide_path_angle"] * (1.0 + p["gs_beam_bias_ratio"])
    return ca.atan2(h, ground_range) - beam


def glide_slope_deviation(x: ca.SX | float, y: ca.SX | float, h: ca.SX | float,
                          p: Mapping[str, ca.SX | float], clip: bool = True) -> ca.SX | float:
    """Glide slope deviation [uA], positive above the path; ``clip=False`` gives the unclipped value."""
    ua = _GS_UA_AT_SECTOR / (_GS_SECTOR * p["glide_path_angle"]) * glide_slope_error(x, y, h, p)
    return ca.fmin(ca.fmax(ua, -FULL_SCALE_UA), FULL_SCALE_UA) if clip else ua


def localiser_deviation(x: ca.SX | float, y: ca.SX | float, p: Mapping[str, ca.SX | float]) -> ca.SX | float:
    """Localiser deviation [uA] of an antenna at runway (x, y) [m], positive right of the centreline."""
    x_loc = p["runway_length"] + p["loc_antenna_beyond_end"]
    half_sector = ca.fmin(ca.atan2(p["loc_course_width"], x_loc), _LOC_HALF_SECTOR_MAX)
    ua = _LOC_UA_AT_SECTOR / half_sector * ca.atan2(y, x_loc - x)
    return ca.fmin(ca.fmax(ua, -FULL_SCALE_UA), FULL_SCALE_UA)
