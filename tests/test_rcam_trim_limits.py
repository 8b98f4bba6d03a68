"""Trims that need a throttle beyond its limits are refused, with the published trim as the yardstick.

The published straight and level trim at 85 m/s (rcam.md sec. 5) needs dth = 0.0821 rad (4.70 deg) on
each engine; moving the throttle limits just across it must turn that trim into a refusal that names
the throttle, its value and the limit, and just inside it must leave the trim as published.
"""

import numpy as np
import pytest

from models.rcam.operating_point import trim_flight
from models.trim import TrimError

PUBLISHED_DTH = 0.0821  # rad, rcam.md sec. 5
LEVEL_85 = dict(airspeed=85.0, gamma=0.0, altitude=300.0, ground_effect=False, const_density=True)


def _published_trim(**params):
    return trim_flight(**LEVEL_85, params=params)[1]


@pytest.mark.parametrize("limit, bounds", [
    ({"max_throttle": np.radians(4.6)}, r"\[0\.50, 4\.60\]"),
    ({"min_throttle": np.radians(4.8)}, r"\[4\.80, 10\.00\]"),
])
def test_throttle_beyond_its_limit_is_refused(limit, bounds):
    with pytest.raises(TrimError, match=r"thr1 = 4\.70 deg outside " + bounds):
        _published_trim(**limit)


def test_throttle_just_inside_its_limits_is_accepted_as_published():
    point = _published_trim(max_throttle=np.radians(4.75), min_throttle=np.radians(4.65))
    assert round(point["dth1"], 4) == round(point["dth2"], 4) == PUBLISHED_DTH
    assert round(point["thr1"], 4) == PUBLISHED_DTH


def test_climb_beyond_full_thrust_is_refused():
    """Steady climb needs T cos(alpha) = D + W sin(gamma): at 150 t, 17 deg needs more than 2 x 205.5 kN."""
    weight = 150_000 * 9.81
    assert weight * np.sin(np.radians(17.0)) > 2 * 0.17453 * 120_000 * 9.81  # thrust alone, drag not counted
    with pytest.raises(TrimError, match=r"thr1 = \d+\.\d\d deg outside \[0\.50, 10\.00\]"):
        trim_flight(85.0, np.radians(17.0), 300.0, params={"mass": 150_000.0})
