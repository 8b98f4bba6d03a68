"""The landing as a composition equals the landing wired by hand from its pieces (touchdowns to 1e-12).

The reference frame below connects the parts as the landing's documentation describes them, without
:mod:`models.scenarios.composition`: runway surface and mean wind at the CG height above it, Dryden
gusts scaled by the airspeed in the mean wind, the RCAM's outputs, the true channels, the sensors and
their delay, the controller, the touchdown latches (the scenario's own, tested in
tests/test_landing_touchdown.py) and the plant frozen once touched. Both frames fly a seeded
short final per controller on the same reference path.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from models import sensors
from models.environment.ils import glide_slope_deviation, localiser_deviation
from models.environment.radio_altimeter import radio_height
from models.environment.runway import surface_height
from models.environment.turbulence import N_NOISE, N_STATES, dryden_step
from models.environment.wind import mean_wind
from models.laws import autoland
from models.montecarlo import draw
from models.rcam import aircraft, autopilot_standin
from models.rigid_body import dcm_body_to_runway
from models.scenarios.landing import AUTOLAND_MONTE_CARLO, LandingModel
from models.simulation import FrameModel, simulate_reference

START, DURATION, SEED = -700.0, 12.0, 2  # m, s: a short final, touchdown after about 10.5 s
_OUT = ("Vcas", "Vtas", "Vgnd", "nx", "ny", "nz", "gamma", "chi", "alpha", "h_dot", "thrust1", "thrust2")


def hand_wired(model: LandingModel) -> FrameModel:
    """The landing frame of ``model``'s controller, wired directly (module doc)."""
    nx, law = len(aircraft.STATE_NAMES), model.law
    meas = tuple(law.MEASUREMENTS)
    n_buf, n_law, n_td = sensors.MAX_DELAY_FRAMES * len(meas), len(law.STATE_NAMES), 13
    xc, xd = ca.SX.sym("xc", nx), ca.SX.sym("xd", N_STATES + n_buf + n_law + 1 + n_td)
    d = ca.SX.sym("d", N_NOISE + len(sensors.NOISY_CHANNELS))
    p_vec, p = model.parameters.symbols()
    s = dict(zip(aircraft.STATE_NAMES, ca.vertsplit(xc)))
    p_ac = ca.vertcat(*[p[n] for n in aircraft.PARAMETERS.names])
    ac = aircraft.aircraft_function(ground_effect=True)
    t = xd[N_STATES + n_buf + n_law]
    h_ground = surface_height(s["x"], p)
    wx, wy = mean_wind(s["h"] - h_ground, p, t)
    v_air = ca.norm_2(dcm_body_to_runway(s["phi"], s["theta"], s["psi"]) @ xc[0:3] - ca.vertcat(wx, wy, 0.0))
    z_next, (ug, vg, wg) = dryden_step(xd[:N_STATES], d[:N_NOISE], s["h"] - h_ground, v_air, p, model.dt)
    wind = ca.vertcat(wx + ug, wy + vg, -wg)
    out = dict(zip(aircraft.OUTPUT_NAMES, ca.vertsplit(ac(xc, ca.DM.zeros(5), wind, p_ac, h_ground)[1])))
    true = {**{n: out[n] for n in _OUT}, **{n: s[n] for n in ("p", "q", "r", "phi", "theta", "psi")},
            "gs_dev": glide_slope_deviation(out["x_ils"], out["y_ils"], out["h_ils"], p),
            "loc_dev": localiser_deviation(out["x_ils"], out["y_ils"], p),
            "h_radio": radio_height(out["x_ra"], out["h_ra"], p), "h_baro": s["h"]}
    seen, buf_next = sensors.delay(sensors.sample(true, d[N_NOISE:], p, meas), xd[N_STATES:N_STATES + n_buf],
                                   p["fcc_delay_frames"])
    xa = xd[N_STATES + n_buf:N_STATES + n_buf + n_law]
    cmd, xa_next, _ = law.step(dict(zip(meas, ca.vertsplit(seen))), xa, p, model.dt)
    td = dict(zip(("touched", "x_td", "y_td", "vz_td", "t_td", "phi_td", "vgnd_td", "htp60", "htp60_set",
                   "gear_clearance_prev", "x_gear_prev", "y_gear_prev", "phi_prev"), ca.vertsplit(xd[-n_td:])))
    td_next, _ = model._touchdown(s, td, out, t, p)
    discrete = ca.Function("hand_wired", [xc, xd, d, p_vec],
                           [ca.vertcat(z_next, buf_next, xa_next, t + model.dt, td_next),
                            ca.vertcat(cmd, wind, h_ground, 1.0 - td_next[0]), s["h"]])
    u = ca.SX.sym("u", 10)
    plant = ca.Function("plant", [xc, u, p_vec], [u[9] * ac(xc, u[:5], u[5:8], p_ac, u[8])[0]])
    return FrameModel(plant, discrete, ("h",), dt=model.dt, n_sub=2, frozen_state=N_STATES + n_buf + n_law + 1)


@pytest.mark.parametrize("controller", [autopilot_standin, autoland], ids=["standin", "autoland"])
def test_composed_landing_equals_the_hand_wired_one(controller):
    model = LandingModel(controller=controller)
    samples = draw(AUTOLAND_MONTE_CARLO, 1, seed=SEED, parameters=model.parameters)
    b = model.prepare(samples, DURATION, seed=SEED, x_start=START)
    composed = simulate_reference(model.frame_model, ("h",), b.n_frames, b.x0, b.params, b.disturbances)
    wired = simulate_reference(hand_wired(model), ("h",), b.n_frames, b.x0, b.params, b.disturbances)
    got, want = model.result(composed, b.trim_failed), model.result(wired, b.trim_failed)
    assert not want.failed.any()
    for name, v in want.touchdown.items():
        np.testing.assert_allclose(got.touchdown[name], v, rtol=1e-12, atol=1e-12, err_msg=name)
    np.testing.assert_allclose(composed.x_final, wired.x_final, rtol=1e-12, atol=1e-12)
