"""The RCAM as an implementation of the aircraft interface (:mod:`models.aircraft`, docs/models/aircraft-interface.md).

The model part is :mod:`models.rcam.aircraft`; this module adds the flight-control declarations:
inputs are actuator commands (``dA_c, dT_c, dR_c`` [rad] to the surface actuators, ``dth1_c, dth2_c``
[rad, RCAM throttle scale] to the throttle servos), the NDI surfaces ``dA, dT, dR``, the limits of
:mod:`models.rcam.actuators`, the thrust map ``thrust_i = dth_i M_REF G`` (docs/models/rcam.md sec. 3),
the 8 inverse-model tolerances the thesis tunes, the approach reference speed, the trim helper
(:func:`models.rcam.operating_point.trim_flight`), the RCAM's stand-in autopilot and the distributions
of its parameters in the autoland's Monte Carlo set.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping

import casadi as ca

from models.environment.units import DEG
from models.montecarlo import Uniform
from models.ndi import MomentInversion, aircraft_moment_inversion
from models.rcam import aircraft, autopilot_standin
from models.rcam.airframe import G, M_REF
from models.rcam.operating_point import trim_flight

__all__ = ["NAME", "STATE_NAMES", "INPUT_NAMES", "OUTPUT_NAMES", "DISTURBANCE_NAMES", "PARAMETERS", "INPUT_KIND",
           "GRAVITY", "SURFACES", "TRIM_POSITIONS", "POSITION_LIMITS", "ENGINE_COMMANDS", "THROTTLE_LIMITS",
           "INVERSE_MODEL_TOLERANCES", "REFERENCES", "APPROACH_GUESS", "AUTOPILOT", "MONTE_CARLO", "aircraft_function",
           "symbolic_model", "thrust_per_weight", "throttle_for_thrust", "onboard_engine_states", "trim_flight",
           "rcam_moment_inversion"]

NAME = "rcam"
STATE_NAMES, INPUT_NAMES, OUTPUT_NAMES = aircraft.STATE_NAMES, aircraft.INPUT_NAMES, aircraft.OUTPUT_NAMES
DISTURBANCE_NAMES, PARAMETERS = aircraft.DISTURBANCE_NAMES, aircraft.PARAMETERS
aircraft_function, symbolic_model = aircraft.aircraft_function, aircraft.symbolic_model

INPUT_KIND = "commands"
GRAVITY = G
SURFACES = ("dA", "dT", "dR")  # aileron (roll), tailplane (pitch), rudder (yaw)
TRIM_POSITIONS = {"dA_c": "dA", "dT_c": "dT", "dR_c": "dR", "dth1_c": "thr1", "dth2_c": "thr2"}
POSITION_LIMITS = {"dA": ("min_dA", "max_dA"), "dT": ("min_dT", "max_dT"), "dR": ("min_dR", "max_dR"),
                   "thr1": ("min_throttle", "max_throttle"), "thr2": ("min_throttle", "max_throttle")}
ENGINE_COMMANDS = ("dth1_c", "dth2_c")
THROTTLE_LIMITS = ("min_throttle", "max_throttle")
INVERSE_MODEL_TOLERANCES = ("tol_CY_beta", "tol_Cl_beta", "tol_Cn_beta", "tol_Cl_p", "tol_Cl_r", "tol_Cn_p",
                            "tol_Cn_r", "tol_Cn_dR")
"""The 8 uncertain parameters of the inverse model tuned in the thesis (its dCY, dClbeta, dCnbeta,
dClp, dClr, dCnp, dCnr, dCndR; docs/autoland-setups.md)."""
REFERENCES = {"approach_speed": 70.0, "approach_mass": 120_000.0}
"""docs/models/rcam.md sec. 6: 70 m/s calibrated at 120 t."""
APPROACH_GUESS = {"u": 70.0, "w": 7.0, "theta": 0.05, "dT": -0.25, "dT_c": -0.25,
                  **dict.fromkeys(("thr1", "thr2", "dth1", "dth2", "dth1_c", "dth2_c"), 0.05)}
"""A typical RCAM approach [m/s, rad] (assumption: the trim's starting point only)."""
AUTOPILOT = autopilot_standin
"""The RCAM-only stand-in autopilot, the landing's controller when none is given."""
MONTE_CARLO = {  # docs/models/autoland.md sec. 5, the project's default distributions (assumed)
    "mass": Uniform(100_000.0, 150_000.0),
    "x_cg": Uniform(0.15, 0.31),
    "throttle_backlash": Uniform(0.2 * DEG, 0.5 * DEG),
    "tau_engine": Uniform(1.2, 1.8),
}
"""The RCAM's own parameters drawn per landing (models.scenarios.landing.monte_carlo adds the environment's)."""


def thrust_per_weight(throttle: ca.SX, mass: ca.SX) -> ca.SX:
    """Thrust of both engines per weight [1] at a throttle-equivalent setting [rad] (RCAM thrust map)."""
    return 2.0 * throttle * M_REF / mass


def throttle_for_thrust(thrust_w: ca.SX, mass: ca.SX) -> ca.SX:
    """Throttle-equivalent setting [rad] of both engines for a thrust per weight ``thrust_w`` [1]."""
    return thrust_w * mass / (2.0 * M_REF)


def onboard_engine_states(measured: Mapping[str, ca.SX]) -> dict[str, ca.SX]:
    """Engine states ``dth1, dth2`` [rad] from the measured thrusts ``thrust1, thrust2`` [N]."""
    return {"dth1": measured["thrust1"] / (M_REF * G), "dth2": measured["thrust2"] / (M_REF * G)}


def rcam_moment_inversion(ground_effect: bool = False) -> MomentInversion:
    """The RCAM's inversion of (p, q, r) by (dA, dT, dR) (:func:`models.ndi.aircraft_moment_inversion`)."""
    return aircraft_moment_inversion(sys.modules[__name__], ground_effect=ground_effect)
