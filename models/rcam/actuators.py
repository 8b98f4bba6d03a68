"""Surface actuators and engines of the extended RCAM (docs/models/rcam.md sec. 6), as CasADi expressions.

Surfaces (aileron dA, tailplane dT, rudder dR): the command is clipped to the position limits of
docs/models/rcam.md sec. 4, then a first-order lag whose rate is limited:
``delta' = sat_rate((clip(delta_c) - delta) / tau_surface)``.

Engines, per engine i, two states:

* ``thr_i``, the throttle position at the fuel control unit [rad, RCAM throttle scale]: a fast
  first-order servo (time constant ``tau_throttle``, an assumption) on the command clipped to
  0.5..10 deg, rate limited to ``throttle_rate``, with the backlash of docs/models/rcam.md sec. 6 as a dead band
  of total width ``throttle_backlash`` between command and servo: the servo moves only when the
  command leaves the band [thr - w/2, thr + w/2]. With a fast servo this is the classic backlash
  (hysteresis) element.
* ``dth_i``, the engine's throttle-equivalent thrust state: first-order lag ``tau_engine`` on thr_i;
  the thrust is dth_i m_ref g (docs/models/rcam.md sec. 3).

The dead band has no derivative at its centre, so trim and linearisation use ``backlash=False``
(band width treated as zero); every equilibrium of that model is an equilibrium of the full one.
Likewise ``limits=False`` drops position and rate limits (a clipped iterate has zero derivative and
stalls a Newton trim); an equilibrium inside the limits is one of the limited model, which the trim
checks afterwards.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from models.aircraft.actuators import dead_band, lag_rate, saturate
from models.parameters import Parameter, ParameterSet

__all__ = ["ACTUATOR_PARAMETERS", "SURFACES", "surface_rates", "throttle_rate", "engine_rate"]

_DEG = np.pi / 180.0
_SIX = "assumption: docs/models/rcam.md sec. 6 (values commonly quoted for the RCAM challenge)"

SURFACES = ("dA", "dT", "dR")  # aileron, tailplane, rudder

ACTUATOR_PARAMETERS = ParameterSet([
    Parameter("tau_surface", 0.15, "s", "known", _SIX, 0.01, 1.0, "surface actuator lag"),
    Parameter("rate_dA", 25 * _DEG, "rad/s", "known", _SIX, 1 * _DEG, 200 * _DEG, "aileron rate limit"),
    Parameter("rate_dT", 15 * _DEG, "rad/s", "known", _SIX, 1 * _DEG, 200 * _DEG, "tailplane rate limit"),
    Parameter("rate_dR", 25 * _DEG, "rad/s", "known", _SIX, 1 * _DEG, 200 * _DEG, "rudder rate limit"),
    Parameter("min_dA", -25 * _DEG, "rad", "known", "docs/models/rcam.md sec. 4", -90 * _DEG, 0.0, "aileron lower limit"),
    Parameter("max_dA", 25 * _DEG, "rad", "known", "docs/models/rcam.md sec. 4", 0.0, 90 * _DEG, "aileron upper limit"),
    Parameter("min_dT", -25 * _DEG, "rad", "known", "docs/models/rcam.md sec. 4", -90 * _DEG, 0.0, "tailplane lower limit"),
    Parameter("max_dT", 10 * _DEG, "rad", "known", "docs/models/rcam.md sec. 4", 0.0, 90 * _DEG, "tailplane upper limit"),
    Parameter("min_dR", -30 * _DEG, "rad", "known", "docs/models/rcam.md sec. 4", -90 * _DEG, 0.0, "rudder lower limit"),
    Parameter("max_dR", 30 * _DEG, "rad", "known", "docs/models/rcam.md sec. 4", 0.0, 90 * _DEG, "rudder upper limit"),
    Parameter("min_throttle", 0.5 * _DEG, "rad", "known", "docs/models/rcam.md sec. 3", 0.0, 10 * _DEG, "idle throttle"),
    Parameter("max_throttle", 10 * _DEG, "rad", "known", "docs/models/rcam.md sec. 3", 0.5 * _DEG, 20 * _DEG,
              "maximum throttle"),
    Parameter("throttle_rate", 1.6 * _DEG, "rad/s", "known", _SIX, 0.1 * _DEG, 20 * _DEG,
              "throttle rate limit"),
    Parameter("throttle_backlash", 0.3 * _DEG, "rad", "uncertain",
              "assumption: docs/models/rcam.md sec. 6; Monte Carlo range 0.2 to 0.5 deg from docs/models/autoland.md sec. 5",
              0.0, 2 * _DEG, "total width of the throttle dead band"),
    Parameter("tau_throttle", 0.1, "s", "known",
              "assumption: fast throttle servo, not in docs/models/rcam.md (only its rate limit is given)", 0.01, 1.0,
              "throttle servo time constant"),
    Parameter("tau_engine", 1.5, "s", "uncertain",
              "assumption: docs/models/rcam.md sec. 6; Monte Carlo range 1.2 to 1.8 s from docs/models/autoland.md sec. 5",
              0.2, 5.0, "engine thrust lag"),
])


def surface_rates(delta: ca.SX, delta_c: ca.SX, p: dict[str, ca.SX], limits: bool = True) -> ca.SX:
    """Rates [rad/s] of the three surface positions ``delta`` [rad] (dA, dT, dR) for commands [rad]."""
    return ca.vertcat(*[lag_rate(delta[i], delta_c[i], p["tau_surface"], p[f"rate_{s}"], p[f"min_{s}"], p[f"max_{s}"],
                                 limits) for i, s in enumerate(SURFACES)])


def throttle_rate(thr: ca.SX, thr_c: ca.SX, p: dict[str, ca.SX], backlash: bool = True,
                  limits: bool = True) -> ca.SX:
    """Rate [rad/s] of the throttle position ``thr`` [rad] for the throttle command ``thr_c`` [rad]."""
    target = saturate(thr_c, p["min_throttle"], p["max_throttle"]) if limits else thr_c
    error = dead_band(target - thr, 0.5 * p["throttle_backlash"]) if backlash else target - thr
    rate = error / p["tau_throttle"]
    return saturate(rate, -p["throttle_rate"], p["throttle_rate"]) if limits else rate


def engine_rate(dth: ca.SX, thr: ca.SX, p: dict[str, ca.SX]) -> ca.SX:
    """Rate [rad/s] of the engine's throttle-equivalent state ``dth`` [rad] following ``thr`` [rad]."""
    return (thr - dth) / p["tau_engine"]
