"""The autoland laws: TECS algebra, and the controller flying the RCAM to touchdown in the landing model."""

import casadi as ca
import numpy as np
import pytest

from models.laws import tecs
from models.scenarios.landing import autoland_landing_model
from models.rcam.airframe import G


def _tecs(gamma_e, vcas, limits=(-1.0, 1.0), **over):
    p = {q.name: q.nominal for q in tecs.PARAMETERS} | over
    m = {"Vcas": vcas, "nx": 0.0, "nz": 1.0, "gamma": 0.0}
    s = ca.DM([0.0, 0.0, vcas, 0.0])  # filter settled on the measured speed
    s_dot, thrust_f, theta, sig = tecs.law(gamma_e, 70.0, m, 0.0, s, p, limits)
    s_dot = np.array(s_dot).ravel()
    thrust = float(sig["thrust_cmd"])  # the thrust command before its filter (whose state is zero here)
    assert float(thrust_f) == 0.0 and s_dot[3] == pytest.approx(thrust / p["tecs_tau_T"])
    return s_dot, thrust, float(theta), {k: float(v) for k, v in sig.items()}


def test_tecs_splits_energy_rate_and_distribution():
    p = {q.name: q.nominal for q in tecs.PARAMETERS}
    # at the command (no errors) nothing moves
    s_dot, thrust, theta, _ = _tecs(0.0, 70.0)
    assert thrust == 0.0 and theta == 0.0 and np.all(s_dot == 0.0)
    # a path error asks for thrust and pitch with the same sign; a speed error (too slow) for thrust and
    # nose down: the distribution channel trades them (K_F = 1: equal weights)
    _, thrust, theta, sig = _tecs(0.01, 70.0)
    assert thrust == pytest.approx(p["tecs_K_TP"] * 0.01) and theta == pytest.approx(p["tecs_K_EP"] * 0.01)
    _, thrust, theta, sig = _tecs(0.0, 69.0)
    vdot_e = p["tecs_K_V"] * 1.0 / G
    assert sig["Vdot_e"] == pytest.approx(vdot_e)
    assert thrust == pytest.approx(p["tecs_K_TP"] * vdot_e) and theta == pytest.approx(-p["tecs_K_EP"] * vdot_e)
    # path priority: K_F = 2 removes the speed from the pitch channel
    _, _, theta, _ = _tecs(0.0, 69.0, tecs_K_F=2.0)
    assert theta == 0.0


def test_tecs_opens_the_speed_loop_and_holds_the_integrator_when_thrust_saturates():
    s_dot, thrust, theta, sig = _tecs(0.0, 60.0, limits=(-0.01, 0.01))  # 10 m/s slow: thrust at its limit
    assert thrust == pytest.approx(0.01) and sig["speed_loop"] == 0.0
    assert theta == 0.0 and s_dot[0] == 0.0  # no nose-down for speed, integrator held


def test_acceleration_is_the_kinematics_of_eq_6_3():
    # steady climb at gamma: nx cos(a) - nz sin(a) = sin(gamma) for a body along (cos a, 0, sin a)
    alpha, gamma = 0.1, 0.05
    theta = alpha + gamma
    nx, nz = np.sin(theta), np.cos(theta)  # specific force balancing gravity, body axes (nz up)
    assert float(tecs.acceleration({"nx": nx, "nz": nz, "gamma": gamma}, alpha)) == pytest.approx(0.0, abs=1e-12)


def test_throttle_command_inverts_the_thrust_map_and_compensates_backlash():
    p = {q.name: q.nominal for q in tecs.PARAMETERS} | {"mass": 120_000.0}
    tw = tecs.thrust_per_weight(0.05, 120_000.0)
    half_play, push = 0.5 * p["tecs_bl_hyst"], 0.5 * p["tecs_bl_width"]
    cmd, rate, sig = tecs.throttle_command(tw, 0.05, p)
    assert float(sig["thr_demand"]) == pytest.approx(0.05) and float(cmd) == pytest.approx(0.05)  # at rest
    assert float(rate) == 0.0
    # the demand has risen past the play: push through half the dead band upward, the play follows
    cmd, rate, sig = tecs.throttle_command(tw, 0.05 - 3 * half_play, p)
    assert float(cmd) == pytest.approx(0.05 + push) and float(sig["bl_sigma"]) == 1.0
    assert float(rate) == pytest.approx(2 * half_play / p["tecs_bl_tau"])
    # pushed up (lever at 0.05, play at 0.05 - half), the demand falls a little: the command moves back
    # into the dead band by less than its width (the lever stays), the play holds; a large fall flips it
    cmd, rate, _ = tecs.throttle_command(tecs.thrust_per_weight(0.05 - 0.2 * half_play, 120_000.0),
                                         0.05 - half_play, p)
    assert 0.05 + push - 2 * push < float(cmd) < 0.05 + push and abs(float(rate)) < 1e-12
    cmd, _, _ = tecs.throttle_command(tw, 0.05 + 3 * half_play, p)
    assert float(cmd) == pytest.approx(0.05 - push)
    cmd, _, _ = tecs.throttle_command(tw, 0.05 - 3 * half_play, p | {"tecs_bl_comp": 0.0})
    assert float(cmd) == pytest.approx(0.05)


def test_nominal_autoland_tracks_the_beam_flares_and_touches_down():
    model = autoland_landing_model()
    log = ("t", "ctrl_flare", "ctrl_retard", "true_h_radio", "ctrl_gs_dh", "theta", "y")
    res = model.simulate([{}], 70.0, x_start=-3500.0, log=log)
    assert not res.failed[0]
    td = {k: float(v[0]) for k, v in res.touchdown.items()}
    assert 150.0 < td["x_td"] < 600.0 and 0.3 < td["vz_td"] < 3.05 and td["htp60"] > 0.0
    assert abs(td["y_td"]) < 2.0
    L = {k: v[0] for k, v in res.logs.items()}
    before = L["t"] < td["t_td"]
    i_flare, i_retard = np.argmax(L["ctrl_flare"] > 0.5), np.argmax(L["ctrl_retard"] > 0.5)
    assert 0 < i_flare < i_retard  # flare, then retard, both latched to touchdown
    assert np.all(L["ctrl_flare"][i_flare:][before[i_flare:]] == 1.0)
    assert 10.0 < L["true_h_radio"][i_flare] < 13.5  # flare at H_flare = 12.1 m (the sensor delay: a little below)
    approach = (L["t"] > 10.0) & (L["t"] < L["t"][i_flare])
    assert np.max(np.abs(L["ctrl_gs_dh"][approach])) < 3.0  # within 3 m of the beam (calm air, sensor noise)
    # no nose drop in the flare
    assert np.min(L["theta"][i_flare:][before[i_flare:]]) > L["theta"][i_flare] - 0.02
