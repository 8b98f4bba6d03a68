"""The approach's closed loop with the autoland laws, linearised on the glide path (setups/autoland_linear.py)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from criteria import linear
from criteria.loops import break_points, closed_loop, loop_gain_matrices
from criteria.types import LinearLoop
from models.laws import autoland
from models.rcam import aircraft
from models.scenarios.landing import LandingModel
from models.simulation import simulate_reference
from mops.core.cases import Case
from setups.autoland_linear import CONTINUOUS_STATES, approach_loop, continuous_law

N_FRAMES = 400  # 8 s


@pytest.fixture(scope="module")
def loop() -> LinearLoop:
    return approach_loop([{}], [Case("nominal", {})])[0]


# channels the engaged approach reads but does not feed back: the localiser track sets the SCA's heading
# reference to the measured heading (psi_ref = psi), and the radio height only switches modes (flare, retard)
OPEN_IN_APPROACH = {"psi", "h_radio"}


def test_loop_breaks_at_every_actuator_command_and_sensor_output(loop):
    assert break_points(loop) == [*aircraft.INPUT_NAMES, *autoland.MEASUREMENTS]
    w = np.logspace(-2, 2, 120)
    for name in break_points(loop):
        A, b, c, d = loop_gain_matrices(loop, name)
        gain = max(abs(c @ np.linalg.solve(1j * wk * np.eye(len(A)) - A, b) + d) for wk in w)
        if name in OPEN_IN_APPROACH:
            assert gain == 0.0, name
        else:  # quantisation or limits in the linearisation would open a loop
            assert gain > 1e-6, name
    for name in ("Vcas", "dth1_c"):
        assert np.isfinite(linear.gain_margin_db(loop, break_at=name)), name
        assert 0.0 < linear.phase_margin_deg(loop, break_at=name) <= 180.0, name
    assert 0.0 < linear.min_damping(loop) < 1.0


def test_linear_closed_loop_matches_the_nonlinear_approach():
    """From the trim with both throttles 0.5 deg forward (ideal sensors, no limits or backlash, calm air,
    the laws' backlash compensation off: its clip is a limit), the difference to the unperturbed
    approach (which descends through the wind profile) is followed by the linear closed loop
    (first-order Pade delays) to 2e-2 of the peak. A throttle offset moves no measured channel at
    once (a step in a measurement would meet the Pade's initial inverse response)."""
    model = LandingModel(controller=autoland, limits=False, ideal_sensors=True)
    values = {"tecs_bl_comp": 0.0}
    params = model.parameter_matrix([values])
    x0, bad = model.initial_state(params)
    assert not bad[0]
    d_thr, names = np.radians(0.5), ("u", "w", "q", "theta", "h")  # throttle offset [rad]; compared states
    perturbed = x0.copy()
    for n in ("thr1", "thr2"):
        perturbed[aircraft.STATE_NAMES.index(n)] += d_thr
    calm = np.zeros((2, N_FRAMES, model.frame_model.sizes["nd"]))
    logs = simulate_reference(model.frame_model, names, N_FRAMES, np.hstack([x0, perturbed]),
                              np.hstack([params, params]), calm).logs
    cl = closed_loop(LinearLoop(*model.linear_loop(values, continuous_law, CONTINUOUS_STATES)))
    Ad, *_ = scipy.signal.cont2discrete((cl.A, cl.B, cl.C, cl.D), model.dt, method="zoh")
    states = list(cl.state_labels)
    x = np.zeros(cl.nstates)
    for n in ("thr1", "thr2"):
        x[states.index(n)] = d_thr
    linear_response = np.empty((N_FRAMES, len(names)))
    for k in range(N_FRAMES):
        linear_response[k] = [x[states.index(n)] for n in names]
        x = Ad @ x
    for j, name in enumerate(names):
        nonlinear = logs[name][1] - logs[name][0]
        peak = np.max(np.abs(nonlinear))
        assert peak > 1e-4, name
        assert np.max(np.abs(linear_response[:, j] - nonlinear)) < 2e-2 * peak, name
