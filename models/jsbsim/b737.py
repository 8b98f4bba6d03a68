"""The JSBSim 737 as an aircraft the laws fly (:class:`models.jsbsim.flown.FlownJSBSim`), with each number's source.

Source file: ``aircraft/737/737.xml`` of the ``jsbsim`` package (docs/models/737.md). Its flight
control system maps the pilot commands to the surface positions without actuator dynamics
(``aerosurface_scale`` components, no ``actuator`` component): the position limits come from those
components' ranges (:meth:`~models.jsbsim.model.JSBSimModel.input_limits`: elevator +-0.3 rad,
ailerons and rudder +-0.35 rad, throttles 0 to 1); the lags and rate limits are assumptions.

``plugin`` is the ``models`` plug-in ``b737`` (its ``aircraft`` member is this aircraft; trim and
linearisation are the bare import's, :class:`models.jsbsim.plugin.AircraftPlugin`).
"""

from __future__ import annotations

from functools import cached_property

from models.aircraft.actuated import Actuator
from models.jsbsim.flown import FlownJSBSim
from models.jsbsim.plugin import AircraftPlugin

__all__ = ["ACTUATOR_LAGS", "ANTENNAS", "INVERSE_MODEL_TOLERANCES", "DROPPED_TOLERANCES", "REFERENCES",
           "boeing_737", "plugin"]

_LAG = ("assumption: first-order lag and rate limit of a transport's hydraulic surface actuator (737.xml has "
        "no actuator component); position limits from 737.xml's aerosurface_scale range")
_THROTTLE = ("assumption: autothrottle servo lag and rate (full travel in 5 s; 737.xml has none); limits 0..1 "
             "(models.jsbsim.model input_limits: above 1 JSBSim's turbine augments, not imported)")
ACTUATOR_LAGS = {  # position: (tau [s], rate [unit/s], unit, source)
    "elevator": (0.1, 0.698, "rad", _LAG),   # 40 deg/s
    "aileron": (0.1, 0.698, "rad", _LAG),
    "rudder": (0.1, 0.698, "rad", _LAG),
    "throttle1": (0.1, 0.2, "1", _THROTTLE),
    "throttle2": (0.1, 0.2, "1", _THROTTLE),
}
ANTENNAS = {  # structural frame of 737.xml (x aft, y right, z up) [m]
    # assumption: both under the forward fuselage at the nose gear's station (737.xml contact "Nose Gear",
    # x 158 in = 4.013 m), 1 m below the structural origin's height (the file gives no antenna locations)
    "ils": (4.013, 0.0, -1.0),
    "radio_altimeter": (4.013, 0.0, -1.0),
}
INVERSE_MODEL_TOLERANCES = ("k_CYb", "k_Clb", "k_Cnb", "k_Clp", "k_Clr", "k_Cnr", "k_Cndr")
"""The thesis's 8 lateral inverse-model tolerances (dCY, dClbeta, dCnbeta, dClp, dClr, dCnp, dCnr, dCndR)
on the 737's functions of the same derivative (737.xml: CYb, Clb, Cnb, Clp, Clr, Cnr, Cndr)."""
DROPPED_TOLERANCES = {"tol_Cn_p": "737.xml has no yaw moment due to roll rate (no Cnp function)"}
REFERENCES = {
    # assumption: 140 kt calibrated, the approach of the import's validation against JSBSim's own trim (flaps
    # full, gear down, -3 deg; docs/models/jsbsim.md sec. 6); mass: 737.xml's loaded mass (empty weight, point
    # masses, tank contents)
    "approach_speed": 72.0222,
    "approach_mass": 48534.4,
}
_GUESS = {  # a 140 kt approach trim of the import (docs/models/jsbsim.md sec. 1): the trim's start only
    "theta": 0.02, "elevator": -0.13, "elevator_c": -0.13,
    **dict.fromkeys(("throttle1", "throttle2", "throttle1_c", "throttle2_c"), 0.47), "n2_1": 79.0, "n2_2": 79.0,
}


class _FlownPlugin(AircraftPlugin):
    """The 737's model plug-in with the flown aircraft as its ``aircraft`` member."""

    @cached_property
    def aircraft(self) -> FlownJSBSim:
        """The 737 with actuators, antennas and declarations (built on first use)."""
        model = self.model()
        limits = model.input_limits()
        actuators = [Actuator(n, unit, tau, rate, *limits[n], source)
                     for n, (tau, rate, unit, source) in ACTUATOR_LAGS.items()]
        return FlownJSBSim(model, actuators, ils=ANTENNAS["ils"], radio_altimeter=ANTENNAS["radio_altimeter"],
                           tolerances=INVERSE_MODEL_TOLERANCES, references=REFERENCES, approach_guess=_GUESS,
                           name="b737")


plugin = _FlownPlugin("737")


def boeing_737() -> FlownJSBSim:
    """The flown 737 (one per process)."""
    return plugin.aircraft
