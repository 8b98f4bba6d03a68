"""RCAM right-hand side: against an independent numpy transcription of docs/models/rcam.md sec. 1-4, and physics."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from models.rcam import aerodynamics
from models.rcam.aircraft import (OUTPUT_NAMES, PARAMETERS, STATE_NAMES, aircraft_function)
from models.rcam.airframe import CBAR, S
from models.rigid_body import dcm_body_to_runway, euler_rates, rigid_body_rates

IX = {n: i for i, n in enumerate(STATE_NAMES)}
IY = {n: i for i, n in enumerate(OUTPUT_NAMES)}


def reference_rcam(x9: np.ndarray, controls: np.ndarray) -> np.ndarray:
    """Published RCAM (docs/models/rcam.md sec. 1-4, Lum's matrix form): derivatives of u..psi, rho = 1.225."""
    u, v, w, p, q, r, phi, theta, psi = x9
    dA, dT, dR, th1, th2 = controls
    m, g, cbar, S_, St, lt = 120000.0, 9.81, 6.6, 260.0, 64.0, 24.8
    Xcg, Ycg, Zcg, Xac, Yac, Zac = 0.23 * cbar, 0.0, 0.10 * cbar, 0.12 * cbar, 0.0, 0.0
    Va = np.sqrt(u * u + v * v + w * w)
    alpha, beta = np.arctan2(w, u), np.arcsin(v / Va)
    Q = 0.5 * 1.225 * Va**2
    wbe = np.array([p, q, r])
    a0 = -11.5 * np.pi / 180
    CLwb = 5.5 * (alpha - a0) if alpha <= 14.5 * np.pi / 180 else (
        -768.5 * alpha**3 + 609.2 * alpha**2 - 155.2 * alpha + 15.212)
    eps = 0.25 * (alpha - a0)
    alpha_t = alpha - eps + dT + 1.3 * q * lt / Va
    CL = CLwb + 3.1 * (St / S_) * alpha_t
    CD = 0.13 + 0.07 * (5.5 * alpha + 0.654) ** 2
    CY = -1.6 * beta + 0.24 * dR
    FA_s = np.array([-CD * Q * S_, CY * Q * S_, -CL * Q * S_])
    C_bs = np.array([[np.cos(alpha), 0, -np.sin(alpha)], [0, 1, 0], [np.sin(alpha), 0, np.cos(alpha)]])
    FA_b = C_bs @ FA_s
    eta = np.array([-1.4 * beta, -0.59 - 3.1 * (St * lt) / (S_ * cbar) * (alpha - eps),
                    (1 - alpha * (180 / (15 * np.pi))) * beta])
    dCMdx = (cbar / Va) * np.array([[-11, 0, 5], [0, -4.03 * (St * lt**2) / (S_ * cbar**2), 0], [1.7, 0, -11.5]])
    dCMdu = np.array([[-0.6, 0, 0.22], [0, -3.1 * (St * lt) / (S_ * cbar), 0], [0, 0, -0.63]])
    MAcg_b = (eta + dCMdx @ wbe + dCMdu @ np.array([dA, dT, dR])) * Q * S_ * cbar + np.cross(
        FA_b, np.array([Xcg, Ycg, Zcg]) - np.array([Xac, Yac, Zac]))
    F1, F2 = th1 * m * g, th2 * m * g
    FE_b = np.array([F1 + F2, 0, 0])
    arm1 = np.array([Xcg - 0, -7.94 - Ycg, Zcg + 1.9])
    arm2 = np.array([Xcg - 0, 7.94 - Ycg, Zcg + 1.9])
    ME_b = np.cross(arm1, [F1, 0, 0]) + np.cross(arm2, [F2, 0, 0])
    Ib = m * np.array([[40.07, 0, -2.0923], [0, 64, 0], [-2.0923, 0, 99.92]])
    g_b = g * np.array([-np.sin(theta), np.cos(theta) * np.sin(phi), np.cos(theta) * np.cos(phi)])
    V_dot = (FA_b + FE_b) / m + g_b - np.cross(wbe, [u, v, w])
    w_dot = np.linalg.solve(Ib, MAcg_b + ME_b - np.cross(wbe, Ib @ wbe))
    H = np.array([[1, np.sin(phi) * np.tan(theta), np.cos(phi) * np.tan(theta)],
                  [0, np.cos(phi), -np.sin(phi)],
                  [0, np.sin(phi) / np.cos(theta), np.cos(phi) / np.cos(theta)]])
    return np.concatenate([V_dot, w_dot, H @ wbe])


@pytest.fixture(scope="module")
def rcam() -> ca.Function:
    return aircraft_function(ground_effect=False, const_density=True)


def _random_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    x = np.zeros(len(STATE_NAMES))
    x[0:9] = [rng.uniform(60, 100), rng.uniform(-5, 5), rng.uniform(-3, 15), *rng.uniform(-0.3, 0.3, 3),
              *rng.uniform(-0.5, 0.5, 2), rng.uniform(-np.pi, np.pi)]
    x[11] = rng.uniform(10, 500)
    x[12:15] = rng.uniform(-0.3, 0.1, 3)
    x[15:19] = rng.uniform(0.01, 0.17, 4)
    return x, rng.uniform(-0.4, 0.2, 5)


def test_rigid_body_derivatives_match_numpy_reference(rcam):
    rng = np.random.default_rng(3)
    for _ in range(30):
        x, u = _random_state(rng)
        xdot = np.array(rcam(x, u, np.zeros(3), PARAMETERS.vector(), 0.0)[0]).ravel()
        controls = np.concatenate([x[12:15], x[17:19]])  # actual surface and engine states
        np.testing.assert_allclose(xdot[:9], reference_rcam(x[:9], controls), rtol=1e-10, atol=1e-10)


def test_wind_enters_through_the_air_relative_velocity(rcam):
    rng = np.random.default_rng(4)
    x, u = _random_state(rng)
    wind = np.array([-8.0, 3.0, 1.5])
    xdot, y = (np.array(v).ravel() for v in rcam(x, u, wind, PARAMETERS.vector(), 0.0))
    C = np.array(dcm_body_to_runway(*x[6:9]))
    air = x.copy()
    air[0:3] = x[0:3] - C.T @ wind
    ref = reference_rcam(air[:9], np.concatenate([x[12:15], x[17:19]]))
    # forces and moments see the air velocity; the transport terms -omega x V see the ground velocity
    transport = np.cross(x[3:6], x[0:3] - air[0:3])
    np.testing.assert_allclose(xdot[:3], ref[:3] - transport, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(xdot[3:9], ref[3:9], rtol=1e-10, atol=1e-10)
    assert y[IY["Vtas"]] == pytest.approx(np.linalg.norm(air[0:3]), rel=1e-12)
    np.testing.assert_allclose(xdot[9:12] * [1, 1, -1], C @ x[0:3], rtol=1e-12)  # position over ground


def test_total_energy_is_constant_without_aerodynamics_and_thrust():
    """Gravity only, tumbling with all rates: 1/2 m V^2 + 1/2 w'Iw + m g h conserved over 60 s (RK4)."""
    s = ca.SX.sym("s", 12)
    V, omega, (phi, theta, psi) = s[0:3], s[3:6], ca.vertsplit(s[6:9])
    C = dcm_body_to_runway(phi, theta, psi)
    Ixx, Iyy, Izz, Ixz = (120000.0 * k for k in (40.07, 64.0, 99.92, 2.0923))
    V_dot, w_dot = rigid_body_rates(V, omega, C, ca.DM.zeros(3), ca.DM.zeros(3), 120000.0, Ixx, Iyy, Izz, Ixz, 9.81)
    V_r = C @ V
    f = ca.Function("f", [s], [ca.vertcat(V_dot, w_dot, euler_rates(omega, phi, theta), V_r[0], V_r[1], -V_r[2])])
    dt = 0.002
    k1 = f(s)
    k2 = f(s + dt / 2 * k1)
    k3 = f(s + dt / 2 * k2)
    k4 = f(s + dt * k3)
    step = ca.Function("step", [s], [s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
    run = step.mapaccum(30_000)  # 60 s
    I = np.array([[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]])

    def energy(z: np.ndarray) -> float:
        return 0.5 * 120000.0 * z[0:3] @ z[0:3] + 0.5 * z[3:6] @ I @ z[3:6] + 120000.0 * 9.81 * z[11]

    s0 = np.array([80.0, 5.0, 4.0, 0.4, -0.3, 0.5, 0.2, 0.1, 0.0, 0.0, 0.0, 3000.0])
    traj = np.array(run(s0))
    end = traj[:, -1]
    assert abs(end[11] - s0[11]) > 1000.0  # it did fall a long way
    assert abs(energy(end) - energy(s0)) / energy(s0) < 1e-8


def test_ground_effect_increments_and_decay():
    f = aircraft_function(ground_effect=True, const_density=True)
    f_off = aircraft_function(ground_effect=False, const_density=True)
    x = np.zeros(len(STATE_NAMES))
    x[[0, 2, 7, 13]] = [70.0, 5.0, 0.07, -0.2]
    p = PARAMETERS.vector()
    for h_agl, factor_force in ((0.0, 1.0), (44.84 / 8, np.exp(-1.0))):
        x[11] = 20.0 + h_agl
        y = np.array(f(x, np.zeros(5), np.zeros(3), p, 20.0)[1]).ravel()
        y0 = np.array(f_off(x, np.zeros(5), np.zeros(3), p, 20.0)[1]).ravel()
        assert y[IY["CL"]] - y0[IY["CL"]] == pytest.approx(0.12 * factor_force, rel=1e-12)
        assert y[IY["CD"]] - y0[IY["CD"]] == pytest.approx(-0.025 * factor_force, rel=1e-12)


def test_gear_and_antenna_points_at_level_attitude(rcam):
    x = np.zeros(len(STATE_NAMES))
    x[[0, 9, 10, 11]] = [70.0, -500.0, 3.0, 40.0]
    y = np.array(rcam(x, np.zeros(5), np.zeros(3), PARAMETERS.vector(), 0.0)[1]).ravel()
    # docs/models/rcam.md sec. 6: gear 2.5 m aft of and 5.0 m below the nominal CG; antennas 15 m ahead, 2 m below
    assert (y[IY["x_gear"]], y[IY["y_gear"]], y[IY["h_gear"]]) == pytest.approx((-502.5, 3.0, 35.0), abs=1e-9)
    assert (y[IY["x_ils"]], y[IY["h_ils"]], y[IY["x_ra"]], y[IY["h_ra"]]) == pytest.approx(
        (-485.0, 38.0, -485.0, 38.0), abs=1e-9)
    x[IX["q"]] = 0.1  # pitching up: the gear aft of the CG moves down at q * 2.5 m
    y = np.array(rcam(x, np.zeros(5), np.zeros(3), PARAMETERS.vector(), 0.0)[1]).ravel()
    assert y[IY["h_dot_gear"]] == pytest.approx(-0.25, abs=1e-12)


def test_published_cg_transfer_inverts_the_x_cg_effect():
    """docs/models/rcam.md notes: static margin about 0.40, 0.48, 0.57 cbar at x_cg = 0.15, 0.23, 0.31 (grows aft)."""
    pv, p = PARAMETERS.symbols()
    a = ca.SX.sym("alpha")
    c = aerodynamics.coefficients(a, 0.0, ca.DM.zeros(3), 85.0, ca.vertcat(0, -0.178, 0), None, p)
    _, M = aerodynamics.forces_moments(c, 1.0, ca.cos(a), ca.sin(a), p)
    margin = ca.Function("margin", [a, pv], [-ca.jacobian(M[1] / (S * CBAR), a) / ca.jacobian(c.CL, a)])
    values = [float(margin(0.015, PARAMETERS.vector({"x_cg": xcg}))) for xcg in (0.15, 0.23, 0.31)]
    assert values == pytest.approx([0.40, 0.48, 0.57], abs=0.015)
    assert values[0] < values[1] < values[2]


def test_actuator_limits_and_rates(rcam):
    x = np.zeros(len(STATE_NAMES))
    x[0], x[11] = 80.0, 100.0
    x[15:19] = 0.05
    u = np.array([1.0, -1.0, 0.001, 1.0, 0.05 + 0.001])  # dA and dT far beyond limits, small others
    xdot = np.array(rcam(x, u, np.zeros(3), PARAMETERS.vector(), 0.0)[0]).ravel()
    deg = np.pi / 180
    assert xdot[IX["dA"]] == pytest.approx(25 * deg)  # rate limited
    assert xdot[IX["dT"]] == pytest.approx(-15 * deg)
    assert xdot[IX["dR"]] == pytest.approx(0.001 / 0.15)  # linear lag
    assert xdot[IX["thr1"]] == pytest.approx(1.6 * deg)  # throttle rate limit
    assert xdot[IX["thr2"]] == 0.0  # inside the 0.3 deg backlash band
    f_nb = aircraft_function(ground_effect=False, const_density=True, backlash=False)
    xdot = np.array(f_nb(x, u, np.zeros(3), PARAMETERS.vector(), 0.0)[0]).ravel()
    assert xdot[IX["thr2"]] == pytest.approx(0.001 / 0.1)
    x[12] = 24.5 * deg
    xdot = np.array(rcam(x, u, np.zeros(3), PARAMETERS.vector(), 0.0)[0]).ravel()
    assert xdot[IX["dA"]] == pytest.approx(0.5 * deg / 0.15)  # towards the 25 deg limit, not the command
