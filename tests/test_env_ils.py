"""ILS and radio altimeter: the reference points of docs/models/autoland.md section 3."""

import casadi as ca
import numpy as np
import pytest

from models.environment import ENVIRONMENT_PARAMETERS
from models.environment.ils import glide_slope_deviation, localiser_deviation
from models.environment.radio_altimeter import radio_height
from models.environment.runway import surface_height
from models.environment.units import DEG

NOMINAL = dict(zip(ENVIRONMENT_PARAMETERS.names, ENVIRONMENT_PARAMETERS.vector()))


def test_on_the_glide_path_is_zero():
    # distance to the glide path antenna 1291.8 m, so 67.70 m is on a 3 deg path (to the printed digits)
    assert np.hypot(286.2 + 1000.0, 120.0) == pytest.approx(1291.8, abs=0.05)
    assert glide_slope_deviation(-1000.0, 0.0, 67.70, NOMINAL) == pytest.approx(0.0, abs=0.05)


def test_ten_metres_above_and_the_clip():
    assert glide_slope_deviation(-1000.0, 0.0, 77.70, NOMINAL) == pytest.approx(92.1, abs=0.05)
    assert glide_slope_deviation(-5000.0, 0.0, 200.0, NOMINAL) == -150.0
    assert glide_slope_deviation(-5000.0, 0.0, 200.0, NOMINAL, clip=False) == pytest.approx(-173.7, abs=0.05)
    assert glide_slope_deviation(-1000.0, 0.0, 300.0, NOMINAL) == 150.0


def test_localiser_point_and_sign():
    assert localiser_deviation(-1000.0, 20.0, NOMINAL) == pytest.approx(21.9, abs=0.05)
    assert localiser_deviation(-1000.0, -20.0, NOMINAL) == pytest.approx(-21.9, abs=0.05)
    # 150 uA at 105 m off the centreline at the threshold, clipped beyond
    assert localiser_deviation(0.0, 105.0, NOMINAL) == pytest.approx(150.0, rel=1e-12)
    assert localiser_deviation(0.0, 400.0, NOMINAL) == 150.0


def test_radio_height_over_sloped_runway():
    p = dict(NOMINAL, runway_slope=0.008)
    assert radio_height(500.0, 10.0, p) == pytest.approx(6.0, abs=1e-12)
    # before the threshold the terrain (flat at threshold elevation by default) is below the antenna
    assert radio_height(-300.0, 10.0, p) == pytest.approx(10.0, abs=1e-12)
    assert radio_height(-300.0, 10.0, dict(p, terrain_offset=-4.0)) == pytest.approx(14.0, abs=1e-12)


def test_drawn_glide_path_angle_and_beam_bias():
    # a 2.5 deg beam: the aircraft on the 3 deg line is above it, with 75 uA at 0.12 theta_GS
    p = dict(NOMINAL, glide_path_angle=2.5 * DEG)
    elev = np.degrees(np.arctan2(67.70, np.hypot(1286.2, 120.0)))
    assert glide_slope_deviation(-1000.0, 0.0, 67.70, p, clip=False) == pytest.approx(
        75.0 / (0.12 * 2.5) * (elev - 2.5), rel=1e-9)
    # a beam biased steeper by 4 % puts the same aircraft below it
    biased = dict(NOMINAL, gs_beam_bias_ratio=0.04)
    assert glide_slope_deviation(-1000.0, 0.0, 67.70, biased) == pytest.approx(-0.04 * 3 * 75 / 0.36, abs=0.05)


def test_symbolic_and_numeric_agree():
    names = ENVIRONMENT_PARAMETERS.names
    psym, pd = ENVIRONMENT_PARAMETERS.symbols()
    x, y, h = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("h")
    f = ca.Function("ils", [x, y, h, psym], [glide_slope_deviation(x, y, h, pd), localiser_deviation(x, y, pd),
                                             radio_height(x, h, pd), surface_height(x, pd)])
    vec = ENVIRONMENT_PARAMETERS.vector({"runway_slope": 0.008})
    gs, loc, ra, sh = (float(v) for v in f(500.0, 3.0, 10.0, vec))
    p = dict(zip(names, vec))
    assert (gs, loc, ra, sh) == (glide_slope_deviation(500.0, 3.0, 10.0, p), localiser_deviation(500.0, 3.0, p),
                                 radio_height(500.0, 10.0, p), surface_height(500.0, p))
