"""The level-flight scenario with the SCA law: engagement, linear loop with named breaks, linear vs nonlinear."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from criteria import linear
from criteria.loops import break_points, closed_loop, loop_gain_matrices
from criteria.types import LinearLoop
from models.scenarios.level_flight import COMMANDS, MEASUREMENTS, LevelFlight

N_FRAMES = 500  # 10 s
GAINS = {}  # the law's start values


@pytest.fixture(scope="module")
def ideal() -> LevelFlight:
    return LevelFlight(limits=False, ideal_sensors=True)


def _simulate(lf: LevelFlight, scenario: dict, log: list[str], case: dict | None = None):
    case = case or {}
    trim = lf.trim(case)
    p = lf.parameter_vector(case, GAINS, scenario)
    res = lf.simulator(log, N_FRAMES).run(lf.initial_state(trim, p)[:, None], p[:, None])
    return trim, p, {k: v[0] for k, v in res.logs.items()}


def test_engaged_at_trim_the_aircraft_stays_there(ideal):
    trim, _, logs = _simulate(ideal, {}, ["phi", "theta", "psi", "Vcas", "dA_c", "dT_c", "dR_c"])
    v = trim.point.values()
    for name in ("phi", "theta", "psi", "Vcas"):
        assert np.max(np.abs(logs[name] - v[name])) < 1e-7, name
    for name, state in (("dA_c", "dA"), ("dT_c", "dT"), ("dR_c", "dR")):
        assert np.max(np.abs(logs[name] - v[state])) < 1e-9, name  # no command change at engagement


def test_loop_breaks_at_every_actuator_command_and_sensor_output(ideal):
    loop = LinearLoop(*ideal.linear_loop({}, GAINS))
    assert break_points(loop) == [*COMMANDS, *MEASUREMENTS]
    w = np.logspace(-2, 2, 200)
    for name in break_points(loop):
        A, b, c, d = loop_gain_matrices(loop, name)
        gain = [abs(c @ np.linalg.solve(1j * wk * np.eye(len(A)) - A, b) + d) for wk in w]
        assert max(gain) > 1e-6, name  # quantisation or limits in the linearisation would open a loop
    assert np.isfinite(linear.gain_margin_db(loop, break_at="dA_c"))
    assert 0.0 < linear.phase_margin_deg(loop, break_at="dR_c") <= 180.0


@pytest.mark.parametrize("name, command", [("phi", "cmd_phi"), ("theta", "cmd_theta"), ("psi", "cmd_psi")])
def test_linear_closed_loop_matches_the_nonlinear_step(ideal, name, command):
    amplitude = np.radians(0.5)
    trim, p, logs = _simulate(ideal, {command: amplitude}, [name, "phi_ref", "theta_ref", "psi_ref"])
    cl = closed_loop(LinearLoop(*ideal.linear_loop({}, GAINS)))
    inputs = list(cl.input_labels)
    u = np.zeros((N_FRAMES, len(inputs)))
    theta0 = dict(zip(ideal.parameters.names, p))["trim_theta"]
    for ref, offset in (("phi_ref", 0.0), ("theta_ref", theta0), ("psi_ref", 0.0)):
        u[:, inputs.index(ref)] = logs[ref] - offset  # references held over each frame, as in the FCC
    Ad, Bd, *_ = scipy.signal.cont2discrete((cl.A, cl.B, cl.C, cl.D), ideal.dt, method="zoh")
    x, linear_response = np.zeros(cl.nstates), np.empty(N_FRAMES)
    k_state = list(cl.state_labels).index(name)
    for k in range(N_FRAMES):
        linear_response[k] = x[k_state]
        x = Ad @ x + Bd @ u[k]
    nonlinear = logs[name] - trim.point.values()[name]
    peak = np.max(np.abs(nonlinear))
    assert peak > 0.8 * amplitude
    assert np.max(np.abs(linear_response - nonlinear)) < 2e-2 * peak
