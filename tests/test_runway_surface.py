"""Runway surface and terrain heights (autoland.md sec. 3) at and around the threshold, by hand."""

import pytest

from models.environment.runway import RUNWAY_PARAMETERS, surface_height

NOMINAL = dict(zip(RUNWAY_PARAMETERS.names, RUNWAY_PARAMETERS.vector()))


@pytest.mark.parametrize("x, expected", [
    (-200.0, 2.0 - 0.01 * 200.0),  # terrain before the threshold: offset + its own slope
    (-1e-9, 2.0 - 1e-11),
    (0.0, 0.0),                    # the runway starts at the threshold elevation
    (0.5, 0.004),                  # half a metre in: already the runway's gradient
    (1500.0, 12.0),
])
def test_surface_height_by_hand(x, expected):
    p = dict(NOMINAL, runway_slope=0.008, terrain_offset=2.0, terrain_slope=0.01)
    assert float(surface_height(x, p)) == pytest.approx(expected, abs=1e-12)
