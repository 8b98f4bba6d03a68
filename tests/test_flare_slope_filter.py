"""The flare's runway-relative sink-rate filter (thesis Fig. 6.8) against the runway geometry."""

import numpy as np
import pytest

from models.scenarios.landing import autoland_landing_model

SLOPE = 0.008  # the largest drawn runway slope (models/scenarios/landing.py AUTOLAND_MONTE_CARLO)
WINDOW = 3.0  # s before touchdown over which the estimate is compared (the filter settles in about 2 s)


def test_slope_estimate_converges_to_the_runway_rise_rate_before_touchdown():
    """b^ = h'_rwy - h' (the law's estimate) against the true rate of the radio height less the true
    vertical speed (from the model's geometry: runway slope and the antenna's lever arm), averaged over
    the last :data:`WINDOW` before touchdown, on an up-, a level and a down-sloping runway; the
    difference between up- and down-slope is the runway's rise rate under the aircraft, 2 s V_gnd.
    Filter poles at -2 1/s and a flare of about 15 s from 25 m radio height (tau_h' 8 s), which
    starts over the level terrain before the threshold, the filter from its reset."""
    design = {"fl_K_H1": 4.0, "fl_K_H2": 4.0, "fl_H_flare": 25.0, "fl_tau_h": 8.0, "fl_H_bias": 0.0}
    log = ("t", "ctrl_flare", "ctrl_h_dot_rwy", "meas_h_dot", "true_Vgnd", "x", "true_h_radio", "true_h_dot")
    slopes = (SLOPE, 0.0, -SLOPE)
    res = autoland_landing_model().simulate([{**design, "runway_slope": s} for s in slopes], 70.0,
                                            x_start=-3500.0, log=log)
    assert not res.failed.any()
    b_hat, v_gnd = [], []
    for j in range(len(slopes)):
        L = {k: v[j] for k, v in res.logs.items()}
        t_td = res.touchdown["t_td"][j]
        last = (L["t"] < t_td) & (L["t"] > t_td - WINDOW)
        i_flare, i_threshold = int(np.argmax(L["ctrl_flare"] > 0.5)), int(np.argmax(L["x"] >= 0.0))
        assert i_flare < i_threshold and L["t"][i_threshold] < t_td - WINDOW - 2.0  # settled on the runway
        b_true = np.gradient(L["true_h_radio"], L["t"]) - L["true_h_dot"]
        b_hat.append(np.mean((L["ctrl_h_dot_rwy"] - L["meas_h_dot"])[last]))
        assert b_hat[-1] == pytest.approx(np.mean(b_true[last]), abs=0.05)
        v_gnd.append(np.mean(L["true_Vgnd"][last]))
    assert b_hat[2] - b_hat[0] == pytest.approx(SLOPE * (v_gnd[0] + v_gnd[2]), rel=0.1)
