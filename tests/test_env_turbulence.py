"""Dryden turbulence: intensities, spectra and the exact discretisation (docs/models/autoland.md sec. 4)."""

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import expm
from scipy.signal import welch

from models.environment import ENVIRONMENT_PARAMETERS
from models.environment.turbulence import (
    N_NOISE,
    N_STATES,
    dryden_psd,
    dryden_scales,
    dryden_step,
    second_order_transition,
    stationary_state,
)
from models.environment.units import FT, KT

DT = 0.02  # s, the flight control computer's frame


def step_function() -> ca.Function:
    z, e = ca.SX.sym("z", N_STATES), ca.SX.sym("e", N_NOISE)
    h, v = ca.SX.sym("h"), ca.SX.sym("v")
    psym, pd = ENVIRONMENT_PARAMETERS.symbols()
    z_next, gust = dryden_step(z, e, h, v, pd, DT)
    return ca.Function("dryden", [z, e, h, v, psym], [z_next, ca.vertcat(*gust)])


def simulate(h: float, v: float, params: dict, n_real: int, n_frames: int, seed: int = 0):
    """Gust histories (3, n_real, n_frames) from the model's own step, started in steady state."""
    f = step_function().map(n_real)
    p = ENVIRONMENT_PARAMETERS.vector(params)
    rng = np.random.default_rng(seed)
    z = np.column_stack([stationary_state(rng) for _ in range(n_real)])
    out = np.empty((3, n_real, n_frames))
    for k in range(n_frames):
        z, g = f(z, rng.standard_normal((N_NOISE, n_real)), h, v, p)
        out[:, :, k] = np.asarray(g)
    return out


def test_low_altitude_scales_meet_the_isotropic_model_at_1000_ft():
    (lu, lv, lw), (su, sv, sw) = dryden_scales(1000 * FT, 30 * KT)
    assert lu == pytest.approx(1000 * FT, rel=1e-3) and lw == pytest.approx(1000 * FT)
    assert su == pytest.approx(sw, rel=1e-3) and sw == pytest.approx(3 * KT)
    # floored at 10 ft near the ground, so the filters keep a finite time constant
    assert dryden_scales(0.0, 30 * KT)[0][2] == pytest.approx(10 * FT)


def test_second_order_transition_is_van_loan():
    for r in (1e-3, 0.05, 0.46, 3.0):
        t = 1.7  # s, any time constant: the scaled form depends on r = dt / T only
        a = np.array([[-1.0, 0.0], [1.0, -1.0]]) / t
        b = np.array([[1.0], [0.0]]) / np.sqrt(t)
        big = expm(np.block([[-a, b @ b.T], [np.zeros((2, 2)), a.T]]) * r * t)
        ad = big[2:, 2:].T
        qd = ad @ big[:2, 2:]
        (a11, a12, a21, a22), (l11, l12, l21, l22) = (np.array(v, dtype=float) for v in second_order_transition(r))
        np.testing.assert_allclose([[a11, a12], [a21, a22]], ad, rtol=1e-12, atol=1e-13)
        ld = np.array([[l11, l12], [l21, l22]])
        np.testing.assert_allclose(ld @ ld.T, qd, rtol=1e-6, atol=1e-15)


@pytest.fixture(scope="module")
def record():
    """40 landings' worth of gusts at 300 ft and 70 m/s in moderate turbulence: 4000 L_u / V in all."""
    h, v = 300 * FT, 70.0
    params = {"wind_head_20ft": 10 * KT, "turbulence_gain": 3.0}  # W20 = 30 kt
    (lu, lv, lw), sig = dryden_scales(h, 30 * KT)
    n_frames = int(np.ceil(100 * lu / v / DT))
    return simulate(h, v, params, 40, n_frames), (lu, lv, lw), sig, v


def test_sigma_within_5_percent(record):
    gust, _, sigma, _ = record
    for i in range(3):
        assert np.std(gust[i]) == pytest.approx(sigma[i], rel=0.05)


def test_psd_within_20_percent_of_dryden_in_three_bands(record):
    gust, lengths, sigma, v = record
    for i, comp in enumerate("uvw"):
        f, pxx = welch(gust[i], fs=1 / DT, nperseg=4096, axis=-1)
        pxx = pxx.mean(axis=0)
        model = 2 * np.pi * dryden_psd(2 * np.pi * f, sigma[i], lengths[i], v, comp)  # per Hz
        for lo, hi in ((0.02, 0.08), (0.2, 0.8), (2.0, 5.0)):
            band = (f >= lo) & (f <= hi)
            assert pxx[band].mean() == pytest.approx(model[band].mean(), rel=0.2), (comp, lo)


def test_no_turbulence_when_switched_off_and_finite_at_the_ground():
    gust = simulate(0.0, 60.0, {"turbulence_gain": 0.0}, 2, 50)
    assert np.all(gust == 0.0)
    ground = simulate(0.05, 60.0, {"wind_head_20ft": 10 * KT}, 4, 2000)
    _, sig = dryden_scales(0.05, 10 * KT)
    assert np.all(np.isfinite(ground)) and np.std(ground[2]) == pytest.approx(sig[2], rel=0.1)
