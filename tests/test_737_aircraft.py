"""The JSBSim 737 as an aircraft the laws fly (models/jsbsim/flown.py, models/jsbsim/b737.py): both parts of
the interface, the bare import's trim kept, actuator limits from the file, antennas where declared, and the
thrust map against the import's own thrust."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from models.aircraft import check_aircraft, check_controls, find_aircraft
from models.jsbsim import b737
from models.jsbsim.operating_point import trim_flight as bare_trim

APPROACH = {"flaps": 1.0, "gear": 1.0}


@pytest.fixture(scope="module")
def flown():
    return find_aircraft("b737")


def test_the_flown_737_meets_both_parts_of_the_interface(flown):
    assert flown is b737.boeing_737()
    check_aircraft(flown)
    check_controls(flown)
    assert flown.INVERSE_MODEL_TOLERANCES == b737.INVERSE_MODEL_TOLERANCES
    assert all(flown.PARAMETERS[n].kind == "uncertain" for n in flown.INVERSE_MODEL_TOLERANCES)


def test_the_actuator_limits_are_the_file_s_surface_ranges(flown):
    limits = flown.model.input_limits()
    assert limits["elevator"] == (-0.3, 0.3) and limits["aileron"] == (-0.35, 0.35)
    for state, (lo, hi) in flown.POSITION_LIMITS.items():
        assert (flown.PARAMETERS[lo].nominal, flown.PARAMETERS[hi].nominal) == limits[state]


def test_the_trim_is_the_bare_import_s_with_each_command_at_its_position(flown):
    _, bare = bare_trim(flown.model, 72.0, np.radians(-3.0), 300.0, params=APPROACH)
    _, point = flown.trim_flight(72.0, np.radians(-3.0), 300.0, params=APPROACH)
    v, b = point.values(), bare.values()
    for name in ("alpha", "theta", "elevator", "throttle1", "n2_1"):
        assert v[name] == pytest.approx(b[name], abs=1e-8), name
    for command, state in flown.TRIM_POSITIONS.items():
        assert v[command] == pytest.approx(v[state], abs=1e-10)
    _, cas = flown.trim_flight(v["Vcas"], np.radians(-3.0), 300.0, cas=True, params=APPROACH)
    assert cas.values()["Vtas"] == pytest.approx(72.0, abs=1e-6)


def test_the_antennas_sit_at_their_structural_locations(flown):
    _, point = flown.trim_flight(72.0, np.radians(-3.0), 300.0, params=APPROACH)
    v = point.values()
    p = dict(zip(flown.PARAMETERS.names, point.p))
    ahead = p["cg_x"] - b737.ANTENNAS["ils"][0]  # body x of the antenna ahead of the CG [m]
    below = p["cg_z"] - b737.ANTENNAS["ils"][2]  # body z (down) of the antenna below the CG [m]
    th = v["theta"]  # wings level, psi released at zero track with zero sideslip
    assert v["x_ils"] == pytest.approx(v["x"] + np.cos(v["psi"]) * (ahead * np.cos(th) + below * np.sin(th)), abs=1e-9)
    assert v["h_ils"] == pytest.approx(v["h"] + ahead * np.sin(th) - below * np.cos(th), abs=1e-9)
    assert v["h_ra"] == v["h_ils"]


def test_the_thrust_map_is_the_import_s_thrust_at_the_reference_condition(flown):
    model = flown.model
    f = model.aircraft_function()
    x = np.zeros(len(model.STATE_NAMES))
    x[0] = flown.REFERENCES["approach_speed"]
    turbine = model.definition.engines[0].turbine
    mass = flown.PARAMETERS["mass"].nominal
    for throttle in (0.0, 0.3, 0.7, 1.0):
        x[12:14] = turbine.idle_n2 + throttle * (turbine.max_n2 - turbine.idle_n2)  # the settled spool
        y = dict(zip(model.OUTPUT_NAMES, np.array(f(x, np.zeros(5), np.zeros(3), model.PARAMETERS.vector(), 0.0)[1]).ravel()))
        weight = mass * flown.GRAVITY
        assert float(flown.thrust_per_weight(throttle, mass)) == pytest.approx((y["thrust1"] + y["thrust2"]) / weight,
                                                                              rel=1e-12)
        n2 = flown.onboard_engine_states({"thrust1": ca.DM(y["thrust1"]), "thrust2": ca.DM(y["thrust2"])})
        assert float(n2["n2_1"]) == pytest.approx(x[12], abs=1e-8)
