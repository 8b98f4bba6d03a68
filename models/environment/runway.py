"""Runway with slope, and the terrain before the threshold (docs/models/autoland.md sec. 3, docs/models/rcam.md sec. 6).

Heights are above the threshold elevation. The runway surface rises by ``runway_slope`` per metre in
the landing direction from the threshold (x = 0) on; before the threshold the terrain is the named
profile ``terrain_offset + terrain_slope * x`` (flat at threshold elevation by default).
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca

from models.parameters import Parameter, ParameterSet

__all__ = ["RUNWAY_PARAMETERS", "surface_height"]

RUNWAY_PARAMETERS = ParameterSet([
    Parameter("runway_slope", 0.0, "1", "environment",
              "docs/models/autoland.md sec. 5: uniform -0.8 % to +0.8 % (bounds widened to 2 %)",
              lower=-0.02, upper=0.02, description="runway gradient, positive rising in the landing direction"),
    Parameter("runway_length", 3000.0, "m", "environment", "assumption: docs/models/autoland.md sec. 3 (3000 m)",
              lower=1000.0, upper=5000.0),
    Parameter("terrain_offset", 0.0, "m", "environment",
              "assumption: docs/models/autoland.md sec. 3 (flat at threshold elevation by default)",
              lower=-100.0, upper=100.0, description="terrain height just before the threshold"),
    Parameter("terrain_slope", 0.0, "1", "environment", "assumption: flat by default", lower=-0.2, upper=0.2,
              description="terrain gradient before the threshold, rising in the landing direction"),
])


def surface_height(x: ca.SX | float, p: Mapping[str, ca.SX | float]) -> ca.SX | float:
    """Height [m] of the ground (runway or terrain) above the threshold elevation at runway x [m]."""
    return ca.if_else(x >= 0.0, p["runway_slope"] * x, p["terrain_offset"] + p["terrain_slope"] * x)
