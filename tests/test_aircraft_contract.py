"""The aircraft model contract (docs/architecture.md "The aircraft model"), enforced with the RCAM."""

from __future__ import annotations

import types

import numpy as np
import pytest

from models.rcam import aircraft, operating_point
from models.aircraft import AIRCRAFT_OUTPUTS, AIRCRAFT_STATES, check_aircraft


def test_the_rcam_meets_the_contract():
    check_aircraft(aircraft)
    for p in aircraft.PARAMETERS:  # every parameter with a unit and a source
        assert p.unit and p.source, p.name
    assert set(AIRCRAFT_STATES) <= set(aircraft.STATE_NAMES)
    assert set(AIRCRAFT_OUTPUTS) <= set(aircraft.OUTPUT_NAMES)


def test_the_rcam_trim_helper_gives_a_balanced_point():
    model, point = operating_point.trim_flight(70.0, 0.0, 300.0, cas=True)
    v = point.values()
    assert v["Vcas"] == pytest.approx(70.0, abs=1e-8)
    moving = {"x", "h", "psi", "y"}  # the trim releases the position and heading derivatives
    rates = [d for n, d in zip(model.states, point.xdot) if n not in moving]
    assert np.max(np.abs(rates)) < 1e-8


@pytest.mark.parametrize("change, message", [
    (lambda m: delattr(m, "symbolic_model"), "lacks"),
    (lambda m: setattr(m, "STATE_NAMES", ("v", "u", *m.STATE_NAMES[2:])), "first three"),
    (lambda m: setattr(m, "OUTPUT_NAMES", tuple(n for n in m.OUTPUT_NAMES if n != "x_ils")), "x_ils"),
    (lambda m: setattr(m, "PARAMETERS", list(m.PARAMETERS)), "ParameterSet"),
])
def test_a_model_breaking_the_contract_is_named(change, message):
    broken = types.ModuleType("broken")
    broken.__dict__.update({n: getattr(aircraft, n) for n in ("STATE_NAMES", "INPUT_NAMES", "OUTPUT_NAMES",
                                                               "PARAMETERS", "aircraft_function", "symbolic_model")})
    change(broken)
    with pytest.raises(TypeError, match=message):
        check_aircraft(broken)
