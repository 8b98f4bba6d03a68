"""The aircraft interface (models/aircraft, docs/models/aircraft-interface.md): the RCAM as one
implementation, found by its plug-in name; the declarations checked; the scenarios fly the aircraft
they are given; a JSBSim import found by name, and actuators that make its position inputs commands."""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from models.aircraft import check_aircraft, check_controls, find_aircraft
from models.aircraft.actuated import Actuated, Actuator
from models.jsbsim.model import JSBSimModel
from models.jsbsim.operating_point import trim_flight as jsbsim_trim
from models.parameters import ParameterSet
from models.laws import autoland
from models.rcam import interface, plugin
from models.scenarios.landing import ENVIRONMENT_MONTE_CARLO, LandingModel, monte_carlo
from models.scenarios.level_flight import LevelFlight
from models.trim import trim


def rcam_copy(**changes):
    """The RCAM's interface as a plain object (not a module), with ``changes`` by member name."""
    copy = type("RcamCopy", (), {})()
    for name in interface.__all__:
        setattr(copy, name, changes.get(name, getattr(interface, name)))
    copy.NAME = changes.get("NAME", "rcam_copy")
    return copy


def test_the_rcam_is_found_by_its_plugin_name_and_meets_both_parts():
    assert find_aircraft("rcam") is interface
    assert find_aircraft(None) is interface
    assert find_aircraft(plugin) is interface  # a plug-in object, as mops.registry hands it out
    check_aircraft(interface)
    check_controls(interface)
    copy = rcam_copy()
    assert find_aircraft(copy) is copy
    check_controls(copy)


@pytest.mark.parametrize("change, message", [
    ({"INPUT_KIND": "positions"}, "need actuator commands"),
    ({"SURFACES": ("dA", "dT", "dX")}, r"SURFACES \['dX'\] are not states"),
    ({"POSITION_LIMITS": {"dA": ("min_dA", "no_such_limit")}}, r"\['no_such_limit'\] are not parameters"),
    ({"INVERSE_MODEL_TOLERANCES": ("tol_Cl_p", "mass")}, r"\['mass'\] are not uncertain parameters"),
    ({"TRIM_POSITIONS": {"dA_c": "dA"}}, "TRIM_POSITIONS must map every input"),
    ({"ENGINE_COMMANDS": ("dth1_c",)}, "every input must be a surface command"),
    ({"REFERENCES": {"approach_speed": 70.0}}, "approach_mass"),
    ({"throttle_for_thrust": lambda tw, mass: tw * mass / 200_000.0}, "not the inverse of thrust_per_weight"),
])
def test_a_declaration_that_disagrees_with_the_model_is_named(change, message):
    with pytest.raises(TypeError, match=message):
        check_controls(rcam_copy(**change))


def test_missing_declarations_and_outputs_driven_by_inputs_are_refused():
    bare = type("Bare", (), {n: getattr(interface, n) for n in ("STATE_NAMES", "INPUT_NAMES", "OUTPUT_NAMES",
                                                                  "PARAMETERS", "aircraft_function")})()
    with pytest.raises(TypeError, match="lacks the flight-control declarations"):
        check_controls(bare)
    f = interface.aircraft_function(backlash=False, limits=False)
    x, u, w, p, h = (ca.SX.sym(n, f.size1_in(i)) for i, n in enumerate(("x", "u", "wind", "p", "h_ground")))
    xdot, y = f(x, u, w, p, h)
    direct = ca.Function("direct", [x, u, w, p, h], [xdot, y + u[0]])  # an output read straight from an input
    with pytest.raises(TypeError, match="outputs depend on its inputs"):
        check_controls(rcam_copy(aircraft_function=lambda **_: direct))


def test_the_level_flight_trims_the_aircraft_it_is_given():
    heavy_table = ParameterSet([replace(q, nominal=140_000.0) if q.name == "mass" else q for q in interface.PARAMETERS])

    def heavy_trim(*args, params=None, **kw):  # the heavier aircraft's own trim: its table's nominal mass
        return interface.trim_flight(*args, params={"mass": 140_000.0, **(params or {})}, **kw)

    heavy = LevelFlight(aircraft=rcam_copy(PARAMETERS=heavy_table, trim_flight=heavy_trim), limits=False,
                        ideal_sensors=True)
    nominal = LevelFlight(aircraft="rcam", limits=False, ideal_sensors=True)
    v_heavy, v_nominal = heavy.trim({}).point.values(), nominal.trim({}).point.values()
    assert v_heavy["alpha"] > v_nominal["alpha"] + 0.005  # 17 % heavier at the same calibrated speed
    _, direct = interface.trim_flight(70.0, 0.0, heavy.parameters["h_trim"].nominal, cas=True,
                                      params={"mass": 140_000.0}, ground_effect=False)
    assert v_heavy["alpha"] == direct.values()["alpha"]
    assert heavy.parameters["mass"].nominal == 140_000.0


def test_an_aircraft_object_flies_as_the_module_does():
    """The same RCAM as a plain object: the level flight's frame (SCA, NDI, sensors) is the module's to the bit."""
    by_object, by_module = (LevelFlight(aircraft=a, limits=False) for a in (rcam_copy(), interface))
    rng = np.random.default_rng(3)
    f, g = by_object.frame_model.discrete, by_module.frame_model.discrete
    args = [rng.uniform(0.1, 1.0, f.size1_in(i)) for i in range(4)]
    args[3] = by_module.parameters.vector()
    for a, b in zip(f(*args), g(*args)):
        assert np.array_equal(np.array(a), np.array(b))
    assert by_object.parameters.names == by_module.parameters.names


def test_the_landing_binds_the_autoland_laws_to_its_aircraft():
    copy = rcam_copy()
    model = LandingModel(aircraft=copy, controller=autoland)
    assert model.law == autoland.Autoland(copy) and model.law.aircraft is copy


def test_the_landing_takes_the_aircraft_s_reference_speed_and_stand_in():
    fast = LandingModel(aircraft=rcam_copy(REFERENCES={"approach_speed": 75.0, "approach_mass": 120_000.0}))
    assert fast.parameters["approach_speed_ref"].nominal == 75.0
    assert fast.law is interface.AUTOPILOT
    no_autopilot = rcam_copy()
    del no_autopilot.AUTOPILOT
    with pytest.raises(TypeError, match="no AUTOPILOT"):
        LandingModel(aircraft=no_autopilot)


def test_the_monte_carlo_set_takes_the_aircraft_s_own_distributions():
    from models.scenarios.landing import AUTOLAND_MONTE_CARLO

    assert AUTOLAND_MONTE_CARLO == monte_carlo("rcam") == {**interface.MONTE_CARLO, **ENVIRONMENT_MONTE_CARLO}
    assert set(interface.MONTE_CARLO) <= set(interface.PARAMETERS.names)
    table = interface.PARAMETERS  # the environment's draws touch no known or uncertain aircraft parameter
    assert not [n for n in ENVIRONMENT_MONTE_CARLO if n in table and table[n].kind != "environment"]
    bare = rcam_copy()
    del bare.MONTE_CARLO
    assert monte_carlo(bare) == ENVIRONMENT_MONTE_CARLO


JSBSIM_ACTUATORS = [  # assumption: test values of the order of a transport's surface and engine actuators
    Actuator("elevator", "rad", 0.05, 0.6, -0.3, 0.3, "assumption: test value"),
    Actuator("aileron", "rad", 0.05, 0.8, -0.35, 0.35, "assumption: test value"),
    Actuator("rudder", "rad", 0.05, 0.6, -0.5, 0.5, "assumption: test value"),
    Actuator("throttle1", "1", 0.2, 0.5, 0.0, 1.0, "assumption: test value"),
    Actuator("throttle2", "1", 0.2, 0.5, 0.0, 1.0, "assumption: test value"),
]


def test_a_jsbsim_import_is_found_by_name_and_its_gaps_are_named():
    b737 = find_aircraft("jsbsim:737")
    assert isinstance(b737, JSBSimModel)
    with pytest.raises(TypeError, match="lacks the flight-control declarations"):
        check_controls(b737)
    with pytest.raises(TypeError, match=r"outputs \['h_ils', 'h_ra', 'x_ils', 'x_ra', 'y_ils'\] missing"):
        check_aircraft(b737)  # the import has no ILS or radio-altimeter antenna


def test_actuators_make_position_inputs_commands_with_the_same_trim():
    b737 = find_aircraft("jsbsim:737")
    wrapped = Actuated(b737, JSBSIM_ACTUATORS)
    assert wrapped.INPUT_NAMES == ("elevator_c", "aileron_c", "rudder_c", "throttle1_c", "throttle2_c")
    assert wrapped.STATE_NAMES[-5:] == b737.INPUT_NAMES
    f = wrapped.aircraft_function()
    x, u, w, p, h = (ca.SX.sym(n, f.size1_in(i)) for i, n in enumerate(("x", "u", "wind", "p", "h_ground")))
    xdot, y = f(x, u, w, p, h)
    assert not ca.depends_on(y, u) and ca.depends_on(xdot, u)

    # the elevator actuator: clipped command, rate limit, and without limits the plain lag
    p0 = wrapped.PARAMETERS.vector()
    x0 = np.zeros(len(wrapped.STATE_NAMES))
    x0[0] = 70.0
    k = wrapped.STATE_NAMES.index("elevator")
    rate = lambda fun, cmd: float(fun(x0, [cmd, 0, 0, 0, 0], np.zeros(3), p0, 0.0)[0][k])
    assert rate(f, 0.01) == pytest.approx(0.01 / 0.05)
    assert rate(f, 1.0) == pytest.approx(0.6)
    assert rate(wrapped.aircraft_function(limits=False), 1.0) == pytest.approx(1.0 / 0.05)

    settings = {"flaps": 1.0, "gear": 1.0}
    _, bare = jsbsim_trim(b737, 72.0, np.radians(-3.0), 300.0, params=settings)
    fixed = {"Vtas": 72.0, "gamma": np.radians(-3.0), "h": 300.0, "phi": 0.0, "beta": 0.0, "chi": 0.0,
             "x": 0.0, "y": 0.0}
    guess = {"u": 72.0, "theta": np.radians(-3.0) + 0.05, "elevator": -0.05, "elevator_c": -0.05,
             **dict.fromkeys(("throttle1", "throttle2", "throttle1_c", "throttle2_c"), 0.5), "n2_1": 80.0, "n2_2": 80.0}
    point = trim(wrapped.symbolic_model(), wrapped.PARAMETERS.vector(settings), fixed,
                 released=("psi", "x", "y", "h"), equal=[("throttle1_c", "throttle2_c")], guess=guess)
    v, b = point.values(), bare.values()
    for name in ("alpha", "theta", "elevator", "throttle1", "n2_1"):
        assert v[name] == pytest.approx(b[name], abs=1e-8), name
    assert v["elevator_c"] == pytest.approx(b["elevator"], abs=1e-8)  # the command sits at the position
