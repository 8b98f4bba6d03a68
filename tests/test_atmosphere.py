"""ISA and airspeed conversions against the independent ``ambiance`` package and textbook identities."""

from __future__ import annotations

import numpy as np
import pytest
from ambiance import Atmosphere

from models.environment.atmosphere import RHO0, cas_from_tas, isa, tas_from_cas


@pytest.mark.parametrize("z", np.linspace(0.0, 3000.0, 13))
def test_isa_matches_ambiance(z):
    ref = Atmosphere(z)  # geometric altitude; ambiance converts to geopotential itself
    air = isa(float(z))
    assert air.T == pytest.approx(float(ref.temperature[0]), rel=1e-6)
    assert air.p == pytest.approx(float(ref.pressure[0]), rel=1e-6)
    assert air.rho == pytest.approx(float(ref.density[0]), rel=1e-6)
    assert air.a == pytest.approx(float(ref.speed_of_sound[0]), rel=1e-6)


def test_temperature_offset_keeps_pressure_and_lowers_density():
    cold, hot = isa(1500.0, -15.0), isa(1500.0, 30.0)
    assert cold.p == hot.p
    assert hot.T - cold.T == pytest.approx(45.0)
    assert hot.rho / cold.rho == pytest.approx(cold.T / hot.T, rel=1e-12)


def test_sea_level_density_is_the_published_value():
    assert RHO0 == pytest.approx(1.225, rel=1e-6)


def test_cas_equals_tas_at_sea_level_and_is_near_eas_aloft():
    assert cas_from_tas(85.0, isa(0.0)) == pytest.approx(85.0, rel=1e-12)
    for z, dT in ((1000.0, 0.0), (1800.0, 30.0), (3000.0, -15.0)):
        air = isa(z, dT)
        V = 90.0
        eas = V * np.sqrt(air.rho / 1.225)
        cas = cas_from_tas(V, air)
        # compressibility makes CAS slightly above EAS at altitude (low Mach: a few tenths of a percent)
        assert 0.0 < cas - eas < 0.005 * eas
        assert tas_from_cas(cas, air) == pytest.approx(V, rel=1e-12)
