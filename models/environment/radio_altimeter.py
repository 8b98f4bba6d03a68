"""Radio altimeter: height of its antenna over the ground below it (docs/models/autoland.md sec. 3).

Noise, bias and quantisation are added by :mod:`models.sensors`.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca

from models.environment.runway import surface_height
from models.environment.units import FT
from models.parameters import Parameter, ParameterSet

__all__ = ["RADIO_ALTIMETER_PARAMETERS", "radio_height"]

RADIO_ALTIMETER_PARAMETERS = ParameterSet([
    Parameter("radio_altimeter_range", 2500 * FT, "m", "known",
              "assumption: 2500 ft, the usual range of a transport aircraft's radio altimeter",
              lower=100.0, upper=2000.0, description="largest height the radio altimeter reports"),
])


def radio_height(x_ant: ca.SX | float, h_ant: ca.SX | float, p: Mapping[str, ca.SX | float]) -> ca.SX | float:
    """Radio height [m] of an antenna at runway x [m] and height h [m] above threshold elevation,
    measured vertically to the ground, limited to the altimeter's range."""
    return ca.fmin(h_ant - surface_height(x_ant, p), p["radio_altimeter_range"])
