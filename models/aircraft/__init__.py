"""The aircraft interface: what the NDI generator, the laws, the sensors and the scenarios take of an aircraft.

An aircraft is any object (a module or an instance) with the members below; the RCAM
(:mod:`models.rcam.interface`) is one implementation, a JSBSim import (:mod:`models.jsbsim`) wrapped
by :class:`models.aircraft.actuated.Actuated` another. docs/models/aircraft-interface.md is the guide.

**The model** (:class:`AircraftModel`, checked by :func:`check_aircraft`): ``STATE_NAMES`` (including
:data:`AIRCRAFT_STATES`, ``u, v, w`` first), ``INPUT_NAMES``, ``OUTPUT_NAMES`` (including
:data:`AIRCRAFT_OUTPUTS`, and :data:`GEAR_OUTPUTS` for a landing), ``DISTURBANCE_NAMES`` (wind x, y, z
in the runway frame [m/s], ``h_ground`` [m]), ``PARAMETERS`` (a :class:`~models.parameters.ParameterSet`:
known, uncertain and environment parameters with unit, range and source),
``aircraft_function(...) -> ca.Function (x, u, wind, p, h_ground) -> (xdot, y)`` and
``symbolic_model()`` (a :class:`~models.trim.SymbolicModel`).

**The flight-control declarations** (:class:`Aircraft`, checked by :func:`check_controls`): which
inputs are commands, the surfaces and engines, their limits, the thrust map, the on-board model's
engine states and tunable tolerances, the gravity of the dynamics, reference values and a trim.

Aircraft are found by name through the ``models`` plug-in kind (entry points of group
``mops.models``, or a plug-in object): :func:`find_aircraft` takes a plug-in's ``aircraft`` member
(or its ``model()``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import lru_cache
from importlib import metadata
from typing import Any, Literal, Protocol

import casadi as ca
import numpy as np

from models.parameters import ParameterSet
from models.trim import SymbolicModel, TrimPoint

__all__ = ["AIRCRAFT_STATES", "AIRCRAFT_OUTPUTS", "GEAR_OUTPUTS", "DEFAULT_AIRCRAFT", "AircraftModel", "Aircraft",
           "check_aircraft", "check_controls", "find_aircraft", "input_vector", "surface_commands",
           "symbolic_model_of"]

AIRCRAFT_STATES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "h")
"""States every aircraft model has: body velocity over ground [m/s] (first), body rates [rad/s], Euler
angles [rad], runway position [m] and CG height above the threshold [m]."""
AIRCRAFT_OUTPUTS = ("Vcas", "Vtas", "Vgnd", "nx", "ny", "nz", "gamma", "chi", "alpha", "h_dot", "thrust1", "thrust2",
                    "x_ils", "y_ils", "h_ils", "x_ra", "h_ra")
"""Outputs the sensors read (:func:`models.scenarios.composition.true_measurements`): air and inertial
data, the thrust of each of the two engines the sensor set has channels for, the ILS and radio-altimeter
antenna positions (runway frame, heights above the threshold)."""
GEAR_OUTPUTS = ("x_gear", "y_gear", "h_gear", "h_dot_gear")
"""The main-gear contact point (runway x, y [m], height above the threshold [m], vertical speed up
[m/s]) a landing reads for the touchdown."""
DEFAULT_AIRCRAFT = "rcam"
"""The aircraft of a scenario or law built without one."""
_MODEL_MEMBERS = ("STATE_NAMES", "INPUT_NAMES", "OUTPUT_NAMES", "PARAMETERS", "aircraft_function", "symbolic_model")
_CONTROL_MEMBERS = ("NAME", "INPUT_KIND", "GRAVITY", "SURFACES", "TRIM_POSITIONS", "POSITION_LIMITS",
                    "ENGINE_COMMANDS", "THROTTLE_LIMITS", "INVERSE_MODEL_TOLERANCES", "REFERENCES",
                    "APPROACH_GUESS", "thrust_per_weight", "throttle_for_thrust", "onboard_engine_states",
                    "trim_flight")


class AircraftModel(Protocol):
    """The symbolic plant (module doc): what trim, linearisation and simulation need."""

    STATE_NAMES: Sequence[str]
    INPUT_NAMES: Sequence[str]
    OUTPUT_NAMES: Sequence[str]
    DISTURBANCE_NAMES: Sequence[str]
    PARAMETERS: ParameterSet

    def aircraft_function(self, *args: Any, **kwargs: Any) -> ca.Function:
        """``(x, u, wind, p, h_ground) -> (xdot, y)``, y ordered as ``OUTPUT_NAMES``."""

    def symbolic_model(self, *args: Any, **kwargs: Any) -> SymbolicModel:
        """The same model for :mod:`models.trim` and :mod:`models.linearize`."""


class Aircraft(AircraftModel, Protocol):
    """An aircraft the laws and scenarios fly: the model plus its flight-control declarations.

    ``aircraft_function(ground_effect=True, backlash=True, limits=True, name=None)`` takes the options
    the scenarios switch (ground effect, throttle backlash, actuator limits; an aircraft without one
    ignores it). Its outputs must not depend on its inputs (the commands drive actuator states).
    Optional members: ``AUTOPILOT``, the landing's controller when none is given, ``MONTE_CARLO``,
    distributions (:mod:`models.montecarlo`) of its own parameters for the landing's Monte Carlo set,
    and ``CONTROL_AFFINE`` (default True): False where the rate derivatives are not affine in the
    surfaces, so that the NDI inverts the tangent at zero surfaces (:func:`models.ndi.moment_inversion`).
    """

    NAME: str
    """Name of the aircraft (its plug-in's), used in the names of generated functions."""
    INPUT_KIND: Literal["commands", "positions"]
    """``"commands"``: the inputs are actuator commands (the laws need this); ``"positions"``: surface
    and throttle positions (wrap with :class:`models.aircraft.actuated.Actuated`)."""
    GRAVITY: float
    """Gravity of the dynamics [m/s^2], used by the laws' kinematic relations."""
    SURFACES: tuple[str, str, str]
    """States of the roll, pitch and yaw surface positions [rad], the unknowns of the NDI."""
    TRIM_POSITIONS: Mapping[str, str]
    """Input name -> the state it equals in a trim (surface and throttle positions)."""
    POSITION_LIMITS: Mapping[str, tuple[str, str]]
    """State -> names of the parameters of its lower and upper position limit; a trim beyond them is refused."""
    ENGINE_COMMANDS: tuple[str, ...]
    """The throttle command inputs, held equal by the trims and the laws."""
    THROTTLE_LIMITS: tuple[str, str]
    """Names of the parameters of the least and greatest throttle command (idle, maximum)."""
    INVERSE_MODEL_TOLERANCES: tuple[str, ...]
    """Uncertain parameters (factors, nominal 1) of the on-board model that the SCA may tune as
    ``ndi_<name>``; the others enter the inverse at their nominal values."""
    REFERENCES: Mapping[str, float]
    """Reference values: ``approach_speed`` [m/s, calibrated] at ``approach_mass`` [kg]."""
    APPROACH_GUESS: Mapping[str, float]
    """Starting guess of the approach trim by state and input name (SI, rad; the others start at 0)."""

    def thrust_per_weight(self, throttle: ca.SX, mass: ca.SX) -> ca.SX:
        """Thrust of all engines over weight [1] at a common throttle setting (the throttle states' unit)."""

    def throttle_for_thrust(self, thrust_w: ca.SX, mass: ca.SX) -> ca.SX:
        """The inverse of :meth:`thrust_per_weight`."""

    def onboard_engine_states(self, measured: Mapping[str, ca.SX]) -> dict[str, ca.SX]:
        """Engine states of the on-board model that give the measured thrusts (``thrust1``, ... [N])."""

    def trim_flight(self, airspeed: float, gamma: float = 0.0, altitude: float = 300.0, bank: float = 0.0, *,
                    cas: bool = False, params: Mapping[str, float] | None = None,
                    ground_effect: bool = True) -> tuple[SymbolicModel, TrimPoint]:
        """Steady flight at ``airspeed`` [m/s, TAS unless ``cas``], ``gamma``, ``bank`` [rad], CG height
        ``altitude`` [m above the threshold]; raises :class:`models.trim.TrimError` beyond the limits."""



def symbolic_model_of(aircraft: Any, function: ca.Function) -> SymbolicModel:
    """``function`` (x, u, wind, p, h_ground) -> (xdot, y) of ``aircraft`` (its names and parameter
    table) as the :class:`~models.trim.SymbolicModel` of trim and linearisation (d = wind_x, wind_y,
    wind_z, h_ground)."""
    x, u, d = ca.SX.sym("x", len(aircraft.STATE_NAMES)), ca.SX.sym("u", len(aircraft.INPUT_NAMES)), ca.SX.sym("d", 4)
    p = ca.SX.sym("p", len(aircraft.PARAMETERS))
    xdot, y = function(x, u, d[0:3], p, d[3])
    fun = ca.Function(function.name() + "_model", [x, u, d, p], [xdot, y], ["x", "u", "d", "p"], ["xdot", "y"])
    return SymbolicModel(fun, aircraft.STATE_NAMES, aircraft.INPUT_NAMES, aircraft.OUTPUT_NAMES,
                         aircraft.DISTURBANCE_NAMES)


def _label(aircraft: object) -> str:
    return getattr(aircraft, "__name__", type(aircraft).__name__)


def check_aircraft(aircraft: object) -> None:
    """Raise ``TypeError`` naming what ``aircraft`` lacks of the model part of the interface (module
    doc): names, parameter table, model functions and their sizes."""
    missing = [n for n in _MODEL_MEMBERS if not hasattr(aircraft, n)]
    if missing:
        raise TypeError(f"aircraft model {_label(aircraft)} lacks {missing}")
    states, inputs, outputs = tuple(aircraft.STATE_NAMES), tuple(aircraft.INPUT_NAMES), tuple(aircraft.OUTPUT_NAMES)
    no_states, no_outputs = sorted(set(AIRCRAFT_STATES) - set(states)), sorted(set(AIRCRAFT_OUTPUTS) - set(outputs))
    problems = [f"states {no_states} missing" if no_states else "",
                "u, v, w must be the first three states" if states[:3] != ("u", "v", "w") else "",
                f"outputs {no_outputs} missing" if no_outputs else "",
                "state, input and output names must be unique"
                if len({*states, *inputs, *outputs}) != len(states) + len(inputs) + len(outputs) else "",
                "PARAMETERS must be a models.parameters.ParameterSet"
                if not isinstance(aircraft.PARAMETERS, ParameterSet) else ""]
    f = aircraft.aircraft_function()
    sizes = [f.size1_in(i) for i in range(5)], [f.size1_out(i) for i in range(2)]
    want = ([len(states), len(inputs), 3, len(aircraft.PARAMETERS), 1], [len(states), len(outputs)])
    if sizes != want:
        problems.append(f"aircraft_function(x, u, wind, p, h_ground) -> (xdot, y) has sizes {sizes}, expected {want}")
    model = aircraft.symbolic_model()
    if (tuple(model.states), tuple(model.inputs), tuple(model.outputs)) != (states, inputs, outputs):
        problems.append("symbolic_model() must have the aircraft's states, inputs and outputs")
    problems = [p for p in problems if p]
    if problems:
        raise TypeError(f"aircraft model {_label(aircraft)}: " + "; ".join(problems))


def check_controls(aircraft: object) -> None:
    """Raise ``TypeError`` naming what ``aircraft`` lacks of the flight-control declarations (module
    doc) or where they disagree with its model: commands as inputs, surfaces and trim positions among
    its states, limits and tolerances among its parameters, the thrust map's inverse, outputs free of
    the inputs."""
    missing = [n for n in _CONTROL_MEMBERS if not hasattr(aircraft, n)]
    if missing:
        raise TypeError(f"aircraft {_label(aircraft)} lacks the flight-control declarations {missing}")
    states, inputs, params = set(aircraft.STATE_NAMES), tuple(aircraft.INPUT_NAMES), aircraft.PARAMETERS
    limit_params = [n for pair in (*aircraft.POSITION_LIMITS.values(), aircraft.THROTTLE_LIMITS) for n in pair]
    not_uncertain = [n for n in aircraft.INVERSE_MODEL_TOLERANCES if n not in params or params[n].kind != "uncertain"]
    problems = [
        f"INPUT_KIND is {aircraft.INPUT_KIND!r}: the laws need actuator commands (wrap position inputs with "
        "models.aircraft.actuated.Actuated)" if aircraft.INPUT_KIND != "commands" else "",
        f"SURFACES {[s for s in aircraft.SURFACES if s not in states]} are not states"
        if len(aircraft.SURFACES) != 3 or not set(aircraft.SURFACES) <= states else "",
        "TRIM_POSITIONS must map every input to a state"
        if set(aircraft.TRIM_POSITIONS) != set(inputs) or not set(aircraft.TRIM_POSITIONS.values()) <= states else "",
        f"ENGINE_COMMANDS {list(aircraft.ENGINE_COMMANDS)} are not inputs"
        if not set(aircraft.ENGINE_COMMANDS) <= set(inputs) else "",
        f"limit parameters {[n for n in limit_params if n not in params]} are not parameters"
        if not set(limit_params) <= set(params.names) else "",
        f"position limits of {[s for s in aircraft.POSITION_LIMITS if s not in states]}, which are not states"
        if not set(aircraft.POSITION_LIMITS) <= states else "",
        f"INVERSE_MODEL_TOLERANCES {not_uncertain} are not uncertain parameters" if not_uncertain else "",
        "REFERENCES need approach_speed and approach_mass"
        if not {"approach_speed", "approach_mass"} <= set(aircraft.REFERENCES) else "",
        "every input must be a surface command (TRIM_POSITIONS to a SURFACES state) or in ENGINE_COMMANDS"
        if set(inputs) != {n for n, s in aircraft.TRIM_POSITIONS.items() if s in aircraft.SURFACES}
        | set(aircraft.ENGINE_COMMANDS) else "",
    ]
    throttle, mass = ca.SX.sym("throttle"), ca.SX.sym("mass")
    round_trip = ca.Function("round_trip", [throttle, mass],
                             [aircraft.throttle_for_thrust(aircraft.thrust_per_weight(throttle, mass), mass)])
    m0 = params["mass"].nominal if "mass" in params else 1.0e5
    lo, hi = (params[n].nominal if n in params else np.nan for n in aircraft.THROTTLE_LIMITS)
    if not np.allclose([float(round_trip(t, m0)) for t in (lo, hi)], [lo, hi], rtol=1e-12, atol=1e-15):
        problems.append("throttle_for_thrust is not the inverse of thrust_per_weight at the throttle limits")
    f = aircraft.aircraft_function()
    x, u, w, p, h = (ca.SX.sym(n, f.size1_in(i)) for i, n in enumerate(("x", "u", "wind", "p", "h_ground")))
    if ca.depends_on(f(x, u, w, p, h)[1], u):
        problems.append("its outputs depend on its inputs: the inputs must be commands that drive actuator states")
    problems = [p for p in problems if p]
    if problems:
        raise TypeError(f"aircraft {_label(aircraft)}: " + "; ".join(problems))


def _of_plugin(plugin: object, name: str) -> object:
    """The aircraft of a ``models`` plug-in: its ``aircraft`` member, else its ``model()``."""
    if hasattr(plugin, "aircraft"):
        return plugin.aircraft
    if callable(getattr(plugin, "model", None)):
        return plugin.model()
    raise TypeError(f"models plug-in {name} offers neither an aircraft nor a model()")


@lru_cache(maxsize=None)
def _plugin_aircraft(name: str) -> object:
    eps = {ep.name: ep for ep in metadata.entry_points(group="mops.models")}
    if name not in eps:
        raise KeyError(f"no aircraft named {name!r} among the models plug-ins (known: {', '.join(sorted(eps))})")
    return _of_plugin(eps[name].load(), repr(name))


def find_aircraft(aircraft: str | object | None = None) -> Any:
    """The aircraft ``aircraft``: the name of a ``models`` plug-in declared as an entry point
    (``"rcam"``, ``"jsbsim:737"``; loaded once per process), a plug-in object (one registered on
    import, ``mops.registry.get("models", name)``), an aircraft (returned as it is), or None for
    :data:`DEFAULT_AIRCRAFT`. A plug-in gives its ``aircraft`` member, else its ``model()``."""
    if aircraft is None:
        aircraft = DEFAULT_AIRCRAFT
    if isinstance(aircraft, str):
        return _plugin_aircraft(aircraft)
    return aircraft if hasattr(aircraft, "STATE_NAMES") else _of_plugin(aircraft, type(aircraft).__name__)


def _surface_inputs(aircraft: Aircraft) -> list[str]:
    by_state = {state: name for name, state in aircraft.TRIM_POSITIONS.items()}
    return [by_state[s] for s in aircraft.SURFACES]


def input_vector(aircraft: Aircraft, surfaces: ca.SX, throttle: ca.SX) -> ca.SX:
    """The aircraft's input vector (``INPUT_NAMES`` order) from the roll, pitch and yaw surface commands
    ``surfaces`` (3,) [rad] and one ``throttle`` command for every engine."""
    values = dict(zip(_surface_inputs(aircraft), ca.vertsplit(surfaces))) | dict.fromkeys(aircraft.ENGINE_COMMANDS,
                                                                                         throttle)
    return ca.vertcat(*[values[n] for n in aircraft.INPUT_NAMES])


def surface_commands(aircraft: Aircraft, inputs: ca.SX) -> ca.SX:
    """The roll, pitch and yaw surface commands (3,) of an input vector (``INPUT_NAMES`` order)."""
    names = list(aircraft.INPUT_NAMES)
    return ca.vertcat(*[inputs[names.index(n)] for n in _surface_inputs(aircraft)])
