"""The automatic moment inversion (models/ndi.py) against the plant and an independent numpy RCAM."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from models.ndi import NotControlAffine, engagement_offset, incremental_command, moment_inversion
from models.rcam.interface import rcam_moment_inversion
from models.rcam import aircraft
from models.rcam.operating_point import trim_flight
from models.rigid_body import dcm_body_to_runway
import rcam_moments_numpy as ref

NAMES = aircraft.STATE_NAMES
RATES = [NAMES.index(n) for n in ("p", "q", "r")]
SURF = [NAMES.index(n) for n in ("dA", "dT", "dR")]
PLANT = aircraft.aircraft_function(ground_effect=False, backlash=False, limits=False)


def _random_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
    """A state in the envelope of the issue, a wind [m/s] and parameters by name (tolerances random)."""
    params = {p.name: rng.uniform(p.lower, p.upper) for p in aircraft.PARAMETERS if p.name.startswith("tol_")}
    params.update(mass=rng.uniform(100_000, 150_000), x_cg=rng.uniform(0.15, 0.31), z_cg=rng.uniform(0.0, 0.21),
                  airport_elevation=rng.uniform(0, 1800), isa_dT=rng.uniform(-15, 30))
    Va, alpha, beta = rng.uniform(55, 100), np.radians(rng.uniform(-14, 14)), np.radians(rng.uniform(-10, 10))
    V_a = Va * np.array([np.cos(alpha) * np.cos(beta), np.sin(beta), np.sin(alpha) * np.cos(beta)])
    phi, theta, psi = np.radians(rng.uniform(-30, 30)), np.radians(rng.uniform(-15, 15)), rng.uniform(-np.pi, np.pi)
    wind = rng.uniform(-10, 10, 3)
    C = np.array(dcm_body_to_runway(phi, theta, psi))
    x = np.zeros(len(NAMES))
    x[0:3] = V_a + C.T @ wind
    x[3:6] = rng.uniform(-0.3, 0.3, 3)
    x[6:9] = phi, theta, psi
    x[9:12] = rng.uniform(-1000, 1000), rng.uniform(-100, 100), rng.uniform(50, 2000)
    x[12:15] = np.radians(rng.uniform(-20, 10, 3))  # ignored by the inverse
    x[15:19] = rng.uniform(0.01, 0.17, 4)
    return x, wind, params


def _omega_dot(x, surfaces, wind, p_vec) -> np.ndarray:
    x = x.copy()
    x[SURF] = surfaces
    return np.array(PLANT(x, np.zeros(5), wind, p_vec, 0.0)[0]).ravel()[RATES]


def _air_velocity(x, wind):
    return x[0:3] - np.array(dcm_body_to_runway(*x[6:9])).T @ wind


def test_inverse_gives_commanded_rate_derivatives_over_the_envelope():
    inv = rcam_moment_inversion()
    rng = np.random.default_rng(13)
    worst = 0.0
    for _ in range(200):
        x, wind, params = _random_state(rng)
        p = aircraft.PARAMETERS.vector(params)
        nu = rng.uniform(-0.5, 0.5, 3)
        u_c = np.array(inv.inverse(nu, x, wind, p, 0.0)).ravel()
        worst = max(worst, np.max(np.abs(_omega_dot(x, u_c, wind, p) - nu)))
    assert worst < 1e-9


def test_incremental_engagement_at_trim():
    model, point = trim_flight(70.0, altitude=300.0, ground_effect=False)
    inv = rcam_moment_inversion()
    x, wind, p = point.x, point.d[0:3], point.p
    offset = np.array(engagement_offset(inv, x, wind, p)).ravel()
    zero = np.array(incremental_command(inv, np.zeros(3), x, wind, p, offset)).ravel()
    assert np.allclose(zero, x[SURF], rtol=0, atol=1e-14)  # no command change at engagement
    trim_residual = np.max(np.abs(point.xdot[RATES]))
    assert trim_residual < 1e-9
    rng = np.random.default_rng(5)
    for _ in range(20):
        x1 = x.copy()
        x1[3:6] += rng.uniform(-0.3, 0.3, 3)
        x1[0:3] += rng.uniform(-3, 3, 3)
        nu = rng.uniform(-0.5, 0.5, 3)
        u_c = np.array(incremental_command(inv, nu, x1, wind, p, offset)).ravel()
        err = np.max(np.abs(_omega_dot(x1, u_c, wind, p) - nu))
        assert err <= 2 * trim_residual + 1e-12


def test_mismatch_error_equals_numpy_moment_difference():
    inv = rcam_moment_inversion()
    rng = np.random.default_rng(7)
    for _ in range(50):
        x, wind, params = _random_state(rng)
        params = {**params, **{n: 1.0 for n in params if n.startswith("tol_")}}
        plant_params = {**params, "tol_Cl_dA": 1.2}
        p_star, p_plant = aircraft.PARAMETERS.vector(params), aircraft.PARAMETERS.vector(plant_params)
        nu = rng.uniform(-0.5, 0.5, 3)
        u_c = np.array(inv.inverse(nu, x, wind, p_star, 0.0)).ravel()
        error = _omega_dot(x, u_c, wind, p_plant) - nu
        full = {**dict(zip(aircraft.PARAMETERS.names, p_plant))}
        onboard = {**dict(zip(aircraft.PARAMETERS.names, p_star))}
        V_a, omega, dth, h = _air_velocity(x, wind), x[3:6], x[17:19], x[11]
        dM = ref.moments(V_a, omega, u_c, dth, h, full) - ref.moments(V_a, omega, u_c, dth, h, onboard)
        expected = np.linalg.solve(ref.inertia_matrix(full), dM)
        assert np.max(np.abs(error - expected)) < 1e-9
        assert abs(expected[0]) > 1e-3 or abs(u_c[0]) < 1e-3  # the mismatch shows where the aileron moves


def test_numpy_reference_matches_the_casadi_rates():
    rng = np.random.default_rng(11)
    for _ in range(50):
        x, wind, params = _random_state(rng)
        p = aircraft.PARAMETERS.vector(params)
        casadi = _omega_dot(x, x[SURF], wind, p)
        numpy = ref.body_rate_derivatives(_air_velocity(x, wind), x[3:6], x[SURF], x[17:19], x[11],
                                          dict(zip(aircraft.PARAMETERS.names, p)))
        assert np.allclose(casadi, numpy, rtol=1e-10, atol=1e-12)


def test_a_model_not_affine_in_the_controls_is_refused():
    x, u, w, p, h = ca.SX.sym("x", 2), ca.SX.sym("u", 1), ca.SX.sym("w", 1), ca.SX.sym("p", 1), ca.SX.sym("h")
    rhs = ca.Function("toy", [x, u, w, p, h], [ca.vertcat(x[1] ** 2 + x[0], u)])
    with pytest.raises(NotControlAffine):
        moment_inversion(rhs, ("omega", "delta"), ("omega",), ("delta",))
    linear = ca.Function("toy", [x, u, w, p, h], [ca.vertcat(p * x[1] + x[0], u)])
    inv = moment_inversion(linear, ("omega", "delta"), ("omega",), ("delta",))
    assert float(inv.inverse(3.0, [1.0, 0.0], 0.0, 2.0, 0.0)) == pytest.approx(1.0)
