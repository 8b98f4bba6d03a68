"""Mean wind profile and shear (docs/models/autoland.md sec. 4)."""

import numpy as np
import pytest

from models.environment.units import FT, KT
from models.environment.wind import WIND_PARAMETERS, log_profile_factor, mean_wind

NOMINAL = dict(zip(WIND_PARAMETERS.names, WIND_PARAMETERS.vector()))


def test_log_law_is_the_log_profile_with_its_roughness_length():
    # 0.2 ln h + 0.4 = 0.2 ln(h / z0) with z0 = exp(-2) ft = 0.135 ft; 1.0 (to 0.1 %) at 20 ft
    z0 = np.exp(-2.0)
    assert z0 == pytest.approx(0.135, abs=5e-4)
    for h_ft in (5.0, 20.0, 50.0, 300.0):
        assert log_profile_factor(h_ft * FT) == pytest.approx(0.2 * np.log(h_ft / z0), rel=1e-12)
    assert log_profile_factor(20 * FT) == pytest.approx(1.0, abs=1e-3)


def test_floor_at_three_feet_keeps_the_wind_positive():
    assert log_profile_factor(0.0) == log_profile_factor(3 * FT) == pytest.approx(0.2 * np.log(3) + 0.4)
    assert log_profile_factor(0.0) > 0


def test_headwind_and_crosswind_directions():
    p = dict(NOMINAL, wind_head_20ft=10 * KT, wind_cross_20ft=5 * KT)
    wx, wy = mean_wind(20 * FT, p)
    assert wx == pytest.approx(-10 * KT * log_profile_factor(20 * FT))
    assert wy == pytest.approx(5 * KT * log_profile_factor(20 * FT))


def test_shear_eight_knots_per_hundred_feet():
    rate = 8 * KT / (100 * FT)
    p = dict(NOMINAL, wind_head_20ft=10 * KT, wind_shear_rate=rate)
    still = dict(p, wind_shear_rate=0.0)
    above = mean_wind(250 * FT, p)[0] - mean_wind(250 * FT, still)[0]
    at_100 = mean_wind(100 * FT, p)[0] - mean_wind(100 * FT, still)[0]
    assert above == 0.0
    assert at_100 == pytest.approx(8 * KT, rel=1e-12)  # 100 ft below the shear height: 8 kt less headwind


def test_time_ramp_shear_nine_feet_per_second_in_three_seconds():
    p = dict(NOMINAL, wind_head_20ft=10 * KT, wind_ramp_amplitude=9 * FT, wind_ramp_start=20.0)
    calm = mean_wind(100 * FT, p, 19.0)[0]
    assert mean_wind(100 * FT, p, 0.0)[0] == calm
    assert mean_wind(100 * FT, p, 21.5)[0] - calm == pytest.approx(4.5 * FT, rel=1e-12)
    assert mean_wind(100 * FT, p, 60.0)[0] - calm == pytest.approx(9 * FT, rel=1e-12)
