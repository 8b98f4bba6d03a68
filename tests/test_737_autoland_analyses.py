"""The autoland set-ups' nominal landing, approach simulations and linearised approach fly the 737 with its own
signal names (``aircraft: b737``; setups/autoland_landing.py, setups/autoland_linear.py)."""

from __future__ import annotations

import numpy as np
import pytest

from models.aircraft import find_aircraft
from models.jsbsim.b737_landing import POSITIONS
from mops.api import Case
from setups.autoland_landing import (
    aircraft_signals,
    approach_signals,
    monte_carlo,
    nominal,
    nominal_signals,
)
from setups.autoland_linear import approach_loop

LANDING = Case("nominal", {"flaps": 1.0, "gear": 1.0})  # flaps full, gear down (models/jsbsim/b737_landing.py)


def test_the_signal_names_are_the_aircraft_s_declarations():
    rcam, b737 = aircraft_signals(), aircraft_signals("b737")
    assert (rcam["pitch"], rcam["pitch_cmd"], rcam["throttle"], rcam["throttle_cmd"]) == ("dT", "cmd_dT_c", "thr1",
                                                                                         "cmd_dth1_c")
    assert (rcam["tau_pitch"], rcam["rate_pitch"]) == ("tau_surface", "rate_dT")
    ac = find_aircraft("b737")
    assert b737["pitch"] == ac.SURFACES[1] == "elevator" and b737["pitch_cmd"] == "cmd_elevator_c"
    assert (b737["throttle"], b737["throttle_cmd"]) == ("throttle1", "cmd_throttle1_c")
    assert {"throttle1", "cmd_throttle1_c"} <= set(approach_signals("b737"))
    assert {b737["tau_pitch"], b737["rate_pitch"]} <= set(ac.PARAMETERS.names)


@pytest.mark.slow
def test_the_nominal_landing_flies_the_737():
    landing = nominal([{}], [LANDING], aircraft="b737", x_start=-1100.0, duration=30.0)[0]
    assert set(landing.signals) == set(nominal_signals("b737"))
    assert landing.meta["failed"] == 0.0 and 200.0 < landing.meta["XTDnom"] < 1000.0
    assert 0.0 < landing.meta["DEdot"] < 2.0 and 0.0 < landing.meta["VZTDnom"] < 4.0


def test_the_linearised_approach_breaks_at_the_737_s_commands():
    loop = approach_loop([{}], [LANDING], aircraft="b737")[0]
    ac = find_aircraft("b737")
    assert set(ac.INPUT_NAMES) <= set(loop.plant.input_labels)


@pytest.mark.slow
def test_the_outer_main_gear_is_the_given_half_track_off_the_touchdown_point():
    case = Case("nominal", {**LANDING.params, "airport_elevation": 0.0, "isa_dT": 0.0})
    got = monte_carlo([{}], [case], n=2, seed=1, aircraft="b737", log=POSITIONS, half_track=2.54)[0]  # the
    # simulator of tests/test_bench_sim_737.py's Monte Carlo test (one compilation)
    assert not np.any(got.failed)
    assert np.allclose(got.samples["y_gear_td"] - np.abs(got.samples["y_td"]), 2.54, atol=1e-12)
