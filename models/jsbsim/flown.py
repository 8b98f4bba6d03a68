"""A JSBSim import as an aircraft the laws fly: actuators, antennas and flight-control declarations.

:class:`FlownJSBSim` completes a :class:`~models.jsbsim.model.JSBSimModel` to both parts of the
aircraft interface (:mod:`models.aircraft`, docs/models/aircraft-interface.md):

* **actuators** (:class:`models.aircraft.actuated.Actuated`): every position input ``NAME`` becomes a
  state driven by the command ``NAME_c`` through a rate-limited first-order lag;
* **antennas**: outputs ``x_ils, y_ils, h_ils`` and ``x_ra, y_ra, h_ra`` [m, runway frame, heights
  above the threshold] of two points given in JSBSim's structural frame (x aft, y right, z up) [m];
* **declarations**: the surfaces ``aileron, elevator, rudder`` (roll, pitch, yaw), the trim positions,
  the position limits (the actuators' ``min_*``, ``max_*``), the throttle commands, the inverse-model
  tolerances, the reference speed and mass, the trim guess;
* **thrust map** at a reference condition (sea-level ISA, the reference approach speed): a running
  turbine's thrust is T(t) = T_idle + (T_max - T_idle) t^2 with t the throttle, the spool settled
  (:mod:`models.jsbsim.turbine`: N2norm = t, thrust (idle + dmil N2norm^2)(1 - bleed));
  T_idle and T_max are the import's own thrust at idle and maximum N2 there. The on-board engine
  states are the N2 that give the measured thrusts by the same map.

The gravity of the laws is the parameter ``g0`` [m/s^2] (the import's gravity is g0 (R / (R + h))^2:
1e-4 lower at 300 m).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np

from models.aircraft import symbolic_model_of
from models.aircraft.actuated import Actuated, Actuator
from models.jsbsim.definition import body_offset
from models.jsbsim.model import JSBSimModel
from models.rigid_body import dcm_body_to_runway
from models.trim import SymbolicModel, TrimError, TrimPoint, trim

__all__ = ["FlownJSBSim", "ANTENNA_OUTPUTS"]

ANTENNA_OUTPUTS = ("x_ils", "y_ils", "h_ils", "x_ra", "y_ra", "h_ra")
"""The ILS and radio-altimeter antenna positions (runway x, y [m], height above the threshold [m])."""


class FlownJSBSim:
    """``model`` with ``actuators`` (one per input), the ILS and radio-altimeter antennas at the
    structural locations ``ils`` and ``radio_altimeter`` [m], the uncertain factors ``tolerances`` the
    SCA may tune, ``references`` (``approach_speed`` [m/s CAS], ``approach_mass`` [kg]), the trim
    ``approach_guess`` (SI, rad, by name) and ``name`` (module doc)."""

    INPUT_KIND = "commands"
    SURFACES = ("aileron", "elevator", "rudder")
    CONTROL_AFFINE = False
    """A JSBSim file's moments need not be affine in the surfaces (737.xml's ``CDde`` reads |elevator|,
    which acts on the moments through the transfer to the CG): the NDI generator is asked to invert the
    tangent at zero surfaces (an affine model's inversion is the same)."""

    def __init__(self, model: JSBSimModel, actuators: Sequence[Actuator], *, ils: Sequence[float],
                 radio_altimeter: Sequence[float], tolerances: Sequence[str], references: Mapping[str, float],
                 approach_guess: Mapping[str, float], name: str):
        self.model, self.NAME = model, name
        self.actuated = Actuated(model, actuators, name=name)
        self.antennas = {"ils": tuple(ils), "ra": tuple(radio_altimeter)}
        self.STATE_NAMES, self.INPUT_NAMES = self.actuated.STATE_NAMES, self.actuated.INPUT_NAMES
        self.OUTPUT_NAMES = (*self.actuated.OUTPUT_NAMES, *ANTENNA_OUTPUTS)
        self.DISTURBANCE_NAMES, self.PARAMETERS = self.actuated.DISTURBANCE_NAMES, self.actuated.PARAMETERS
        self.GRAVITY = float(self.PARAMETERS["g0"].nominal)
        self.TRIM_POSITIONS = {f"{n}_c": n for n in model.INPUT_NAMES}
        self.POSITION_LIMITS = {n: (f"min_{n}", f"max_{n}") for n in model.INPUT_NAMES}
        self.ENGINE_COMMANDS = tuple(f"{n}_c" for n in model.INPUT_NAMES if n.startswith("throttle"))
        self.THROTTLE_LIMITS = self.POSITION_LIMITS[self.ENGINE_COMMANDS[0][:-2]]
        self.INVERSE_MODEL_TOLERANCES = tuple(tolerances)
        self.REFERENCES = dict(references)
        self.APPROACH_GUESS = dict(approach_guess)
        self._thrust_idle, self._thrust_max = self._reference_thrust()

    def __repr__(self) -> str:
        return f"FlownJSBSim({self.NAME!r})"

    # -- the model -------------------------------------------------------------------------------
    def aircraft_function(self, ground_effect: bool = True, backlash: bool = True, limits: bool = True,
                          name: str | None = None) -> ca.Function:
        """``(x, u, wind, p, h_ground) -> (xdot, y)`` with actuators and antennas; ``limits=False`` drops
        the actuators' rate and position limits. The import has no throttle backlash, and its ground
        effect (the file's ``kCLge``, ``kCDge``) always acts: ``ground_effect`` and ``backlash`` do not apply."""
        inner = self.actuated.aircraft_function(limits=limits)
        x, u = ca.SX.sym("x", len(self.STATE_NAMES)), ca.SX.sym("u", len(self.INPUT_NAMES))
        wind, h_ground = ca.SX.sym("wind", 3), ca.SX.sym("h_ground")
        p_vec, p = self.PARAMETERS.symbols()
        xdot, y = inner(x, u, wind, p_vec, h_ground)
        s = dict(zip(self.STATE_NAMES, ca.vertsplit(x)))
        C_rb = dcm_body_to_runway(s["phi"], s["theta"], s["psi"])
        cg = (p["cg_x"], p["cg_y"], p["cg_z"])
        points = []
        for location in self.antennas.values():
            pos = ca.vertcat(s["x"], s["y"], -s["h"]) + C_rb @ ca.vertcat(*body_offset(location, cg))
            points += [pos[0], pos[1], -pos[2]]
        return ca.Function(name or f"{self.NAME}_flown", [x, u, wind, p_vec, h_ground], [xdot, ca.vertcat(y, *points)],
                           ["x", "u", "wind", "p", "h_ground"], ["xdot", "y"])

    def symbolic_model(self, limits: bool = False) -> SymbolicModel:
        """The model for trim and linearisation (d = wind_x, wind_y, wind_z, h_ground), limits off by default."""
        return symbolic_model_of(self, self.aircraft_function(limits=limits))

    def trim_flight(self, airspeed: float, gamma: float = 0.0, altitude: float = 300.0, bank: float = 0.0, *,
                    cas: bool = False, params: Mapping[str, float] | None = None,
                    ground_effect: bool = True) -> tuple[SymbolicModel, TrimPoint]:
        """Steady flight at ``airspeed`` [m/s, TAS unless ``cas``], ``gamma``, ``bank`` [rad] and CG height
        ``altitude`` [m above the threshold], zero sideslip, track 0, equal throttles (the condition of
        :mod:`models.jsbsim.operating_point`); raises :class:`~models.trim.TrimError` when no steady
        flight balances or a position lies beyond its limits. ``ground_effect`` does not apply."""
        model = self.symbolic_model()
        p = self.PARAMETERS.vector(params)
        fixed = {"Vcas" if cas else "Vtas": airspeed, "gamma": gamma, "h": altitude, "phi": bank, "beta": 0.0,
                 "chi": 0.0, "x": 0.0, "y": 0.0}
        first = self.ENGINE_COMMANDS[0]
        point = trim(model, p, fixed, released=("psi", "x", "y", "h"),
                     equal=[(first, n) for n in self.ENGINE_COMMANDS[1:]],
                     guess={"u": airspeed, "phi": bank, **self.APPROACH_GUESS})
        values, limit = point.values(), dict(zip(self.PARAMETERS.names, p))
        beyond = [f"{n} = {values[n]:.4g} outside [{limit[lo]:.4g}, {limit[hi]:.4g}]"
                  for n, (lo, hi) in self.POSITION_LIMITS.items()
                  if not limit[lo] - 1e-12 <= values[n] <= limit[hi] + 1e-12]
        if beyond:
            raise TrimError(f"{self.NAME} trim at {airspeed:g} m/s needs a position beyond its limits: "
                            + "; ".join(beyond))
        return model, point

    # -- the engines -----------------------------------------------------------------------------
    def _reference_thrust(self) -> tuple[float, float]:
        """Thrust of one engine [N] at idle and at maximum N2, sea-level ISA, the reference speed (module doc)."""
        f, m = self.model.aircraft_function(), self.model
        turbine = m.definition.engines[0].turbine
        x = np.zeros(len(m.STATE_NAMES))
        x[0] = self.REFERENCES["approach_speed"]
        k = m.OUTPUT_NAMES.index("thrust1")
        thrusts = []
        for n2 in (turbine.idle_n2, turbine.max_n2):
            x[12:12 + m.engine_count] = n2
            thrusts.append(float(f(x, np.zeros(len(m.INPUT_NAMES)), np.zeros(3), m.PARAMETERS.vector(), 0.0)[1][k]))
        return thrusts[0], thrusts[1]

    def _idle_per_weight(self, mass: ca.SX) -> ca.SX:
        return self.model.engine_count * self._thrust_idle / (mass * self.GRAVITY)

    def thrust_per_weight(self, throttle: ca.SX, mass: ca.SX) -> ca.SX:
        """Thrust of all engines over weight [1] at a common throttle [0..1] (reference condition):
        the idle thrust's times 1 + (T_max / T_idle - 1) t^2."""
        return self._idle_per_weight(mass) * (1.0 + (self._thrust_max / self._thrust_idle - 1.0) * throttle**2)

    def throttle_for_thrust(self, thrust_w: ca.SX, mass: ca.SX) -> ca.SX:
        """The throttle [0..1] of every engine for a thrust per weight ``thrust_w`` [1] (inverse of
        :meth:`thrust_per_weight`; idle below the idle thrust)."""
        ratio = thrust_w / self._idle_per_weight(mass) - 1.0
        return ca.sqrt(ca.fmax(0.0, ratio / (self._thrust_max / self._thrust_idle - 1.0)))

    def onboard_engine_states(self, measured: Mapping[str, ca.SX]) -> dict[str, ca.SX]:
        """N2 ``n2_i`` [% of max] of each engine from its measured thrust ``thrust_i`` [N] by the
        reference-condition map (module doc)."""
        t0, t1 = self._thrust_idle, self._thrust_max
        states = {}
        for i, engine in enumerate(self.model.definition.engines):
            tb = engine.turbine
            n2norm = ca.sqrt(ca.fmax(0.0, (measured[f"thrust{i + 1}"] - t0) / (t1 - t0)))
            states[f"n2_{i + 1}"] = tb.idle_n2 + n2norm * (tb.max_n2 - tb.idle_n2)
        return states
