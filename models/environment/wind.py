"""Mean wind with the logarithmic height profile and a low-level wind shear (docs/models/autoland.md sec. 4 and 5).

Log law (h in ft): u(h) = u20 (0.2 ln h + 0.4), u20 the wind at 20 ft; this is the log law with a
roughness length of about 0.135 ft, so h is floored at 3 ft where the formula would turn negative.
Shear *(assumed, AC 120-28D style)*: below ``wind_shear_height`` the headwind falls by
``wind_shear_rate`` per metre of height lost, headwind decreasing toward the ground.
Shear in time (the thesis's 3 s shear of about 9 ft/s inside heavy turbulence): the headwind falls
linearly by ``wind_ramp_amplitude`` over ``wind_ramp_duration`` from ``wind_ramp_start`` on (off by
default).
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca

from models.environment.units import FT, KT
from models.parameters import Parameter, ParameterSet

__all__ = ["WIND_PARAMETERS", "log_profile_factor", "mean_wind", "shear_ramp"]

WIND_PARAMETERS = ParameterSet([
    Parameter("wind_head_20ft", 0.0, "m/s", "environment",
              "docs/models/autoland.md sec. 5: normal, mean 5 kt, sd 7 kt, within -10 kt (tail) and +25 kt",
              lower=-10 * KT, upper=25 * KT, description="headwind component at 20 ft (positive from ahead)"),
    Parameter("wind_cross_20ft", 0.0, "m/s", "environment",
              "docs/models/autoland.md sec. 5: normal, mean 0, sd 7 kt, within +-15 kt",
              lower=-15 * KT, upper=15 * KT,
              description="crosswind component at 20 ft, positive blowing toward +y (from the left)"),
    Parameter("wind_shear_rate", 0.0, "1/s", "environment",
              "docs/models/autoland.md sec. 4/5: uniform 0 to 8 kt per 100 ft (assumption, AC 120-28D style)",
              lower=0.0, upper=16 * KT / (100 * FT),
              description="headwind lost per metre of height below wind_shear_height, (m/s)/m"),
    Parameter("wind_shear_height", 200 * FT, "m", "environment", "docs/models/autoland.md sec. 4: below 200 ft",
              lower=0.0, upper=600.0, description="height above ground below which the shear acts"),
    Parameter("wind_ramp_amplitude", 0.0, "m/s", "environment",
              "docs/models/autoland.md sec. 4: the thesis's shear of about 9 ft/s in 3 s (off by default)", lower=-20.0,
              upper=20.0, description="headwind lost in the time ramp"),
    Parameter("wind_ramp_start", 0.0, "s", "environment", "assumption: scenario choice", lower=0.0, upper=1e4),
    Parameter("wind_ramp_duration", 3.0, "s", "environment", "docs/models/autoland.md sec. 4 (3 s)", lower=0.1, upper=100.0),
])

_LOG_FLOOR_FT = 3.0  # ft, docs/models/autoland.md sec. 4: floor of the log law


def log_profile_factor(h: ca.SX | float) -> ca.SX | float:
    """u(h) / u20 of the log law at height h [m] above ground (h floored at 3 ft)."""
    return 0.2 * ca.log(ca.fmax(h / FT, _LOG_FLOOR_FT)) + 0.4


def shear_ramp(t: ca.SX | float, p: Mapping[str, ca.SX | float]) -> ca.SX | float:
    """Headwind lost [m/s] at time t [s] in the time ramp (0 before its start, the amplitude after it)."""
    return p["wind_ramp_amplitude"] * ca.fmin(ca.fmax((t - p["wind_ramp_start"]) / p["wind_ramp_duration"], 0.0), 1.0)


def mean_wind(h: ca.SX | float, p: Mapping[str, ca.SX | float], t: ca.SX | float = 0.0) -> tuple:
    """Air-mass velocity (w_x, w_y) [m/s] in the runway frame at height h [m] above ground and time t [s].

    A headwind blows toward -x; the height shear (below the shear height) and the time ramp reduce
    the headwind (add +x).
    """
    f = log_profile_factor(h)
    shear = p["wind_shear_rate"] * ca.fmax(p["wind_shear_height"] - h, 0.0) + shear_ramp(t, p)
    return -p["wind_head_20ft"] * f + shear, p["wind_cross_20ft"] * f
