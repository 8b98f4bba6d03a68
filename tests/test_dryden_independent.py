"""Dryden turbulence against MIL-F-8785C / MIL-HDBK-1797 low-altitude formulas written out here.

The expected scales, intensities, correlations and spectra come from the standard's formulas
(autoland.md sec. 4), evaluated by the few lines below and, at three heights, by hand; the model's
own ``dryden_scales`` and ``dryden_psd`` are never used as the expectation.
"""

from functools import lru_cache

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov
from scipy.signal import welch

from models.environment import ENVIRONMENT_PARAMETERS
from models.environment.turbulence import N_NOISE, N_STATES, dryden_psd, dryden_scales, dryden_step, stationary_state

FT_M = 0.3048  # m per international foot
KT_MS = 1852.0 / 3600.0  # m/s per knot
DT = 0.02  # s, the flight control computer's frame


def mil_f_8785c(h_ft: float, w20_kt: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Low-altitude Dryden scales [ft] and intensities [kt] (MIL-F-8785C sec. 3.7.3.3), h in ft.

    The model floors h at 10 ft and holds it at 1000 ft (top of the low-altitude model)."""
    h = min(max(h_ft, 10.0), 1000.0)
    l_uv = h / (0.177 + 0.000823 * h) ** 1.2
    s_w = 0.1 * w20_kt
    s_uv = s_w / (0.177 + 0.000823 * h) ** 0.4
    return (l_uv, l_uv, h), (s_uv, s_uv, s_w)


def dryden_psd_per_hz(f: np.ndarray, sigma: float, length: float, v: float, component: str) -> np.ndarray:
    """One-sided Dryden PSD [(m/s)^2/Hz] at f [Hz] (MIL-HDBK-1797 form, temporal frequency)."""
    x = 2 * np.pi * f * length / v  # L Omega
    if component == "u":
        return 4 * sigma**2 * length / v / (1 + x**2)
    return 2 * sigma**2 * length / v * (1 + 3 * x**2) / (1 + x**2) ** 2


# hand-evaluated values (calculator, 5 digits) of the formulas above at W20 = 30 kt (sigma_w = 3 kt)
HAND = [  # h [ft], 0.177 + 0.000823 h, L_u [ft], sigma_u [kt]
    (50.0, 0.21815, 310.79, 5.516),
    (200.0, 0.3416, 725.79, 4.610),
    (500.0, 0.5885, 944.66, 3.709),
]


@pytest.mark.parametrize("h_ft, base, l_u_ft, sigma_u_kt", HAND)
def test_hand_values_of_the_standard(h_ft, base, l_u_ft, sigma_u_kt):
    """The model at three heights against numbers worked out by hand (not by any code)."""
    assert 0.177 + 0.000823 * h_ft == pytest.approx(base, rel=1e-12)
    (l_u, l_v, l_w), (s_u, s_v, s_w) = (np.array([float(x) for x in g])
                                        for g in dryden_scales(h_ft * FT_M, 30.0 * KT_MS))
    assert (l_u / FT_M, l_v / FT_M, l_w / FT_M) == pytest.approx((l_u_ft, l_u_ft, h_ft), rel=2e-5)
    assert (s_u / KT_MS, s_v / KT_MS, s_w / KT_MS) == pytest.approx((sigma_u_kt, sigma_u_kt, 3.0), rel=2e-4)


@pytest.mark.parametrize("h_ft", [3.0, 10.0, 30.0, 50.0, 120.0, 200.0, 500.0, 800.0, 1500.0])
@pytest.mark.parametrize("w20_kt", [15.0, 45.0])
def test_scales_and_intensities_at_several_heights(h_ft, w20_kt):
    (lu, lv, lw), (su, sv, sw) = (np.array([float(x) for x in g]) for g in dryden_scales(h_ft * FT_M, w20_kt * KT_MS))
    (elu, elv, elw), (esu, esv, esw) = mil_f_8785c(h_ft, w20_kt)
    np.testing.assert_allclose([lu, lv, lw], np.array([elu, elv, elw]) * FT_M, rtol=1e-12)
    np.testing.assert_allclose([su, sv, sw], np.array([esu, esv, esw]) * KT_MS, rtol=1e-12)


@lru_cache(maxsize=None)
def step_function() -> ca.Function:
    """The module's dryden_step as one CasADi Function (built on first use, not at import)."""
    z, e, h, v = ca.SX.sym("z", N_STATES), ca.SX.sym("e", N_NOISE), ca.SX.sym("h"), ca.SX.sym("v")
    psym, pd = ENVIRONMENT_PARAMETERS.symbols()
    z_next, gust = dryden_step(z, e, h, v, pd, DT)
    return ca.Function("dryden", [z, e, h, v, psym], [z_next, ca.vertcat(*gust)])


@pytest.mark.parametrize("h_ft, v, head_kt, cross_kt, gain, w20_kt", [
    (50.0, 65.0, 12.0, 9.0, 1.0, 15.0),   # W20 = |(12, 9)| kt = 15 kt
    (300.0, 75.0, 3.0, 0.0, 2.0, 10.0),   # below the 5 kt floor: W20 = 2 x 5 kt
    (700.0, 80.0, -8.0, 6.0, 3.0, 30.0),  # tailwind counts by magnitude: 3 x 10 kt
])
def test_one_step_shows_the_scales_and_intensities(h_ft, v, head_kt, cross_kt, gain, w20_kt):
    """Unit states read out the intensities, zero noise reads out exp(-dt V / L) per component."""
    p = ENVIRONMENT_PARAMETERS.vector({"wind_head_20ft": head_kt * KT_MS, "wind_cross_20ft": cross_kt * KT_MS,
                                       "turbulence_gain": gain})
    (lu, lv, lw), (su, sv, sw) = mil_f_8785c(h_ft, w20_kt)
    zeros = np.zeros(N_NOISE)
    # gust readout: u_g = sigma_u z0, v_g = sigma_v (sqrt3 z1 + (1 - sqrt3) z2), w_g likewise from z3, z4
    readout = np.array([np.array(step_function()(col, zeros, h_ft * FT_M, v, p)[1]).ravel() for col in np.eye(N_STATES)])
    s3 = np.sqrt(3.0)
    expected = np.zeros((5, 3))
    expected[0, 0] = su
    expected[1:3, 1] = sv * np.array([s3, 1 - s3])
    expected[3:5, 2] = sw * np.array([s3, 1 - s3])
    np.testing.assert_allclose(readout, expected * KT_MS, rtol=1e-12, atol=1e-15)
    # transition with zero noise: the first-order u filter and the double pole of v and w decay with exp(-r)
    nxt = np.array([np.array(step_function()(col, zeros, h_ft * FT_M, v, p)[0]).ravel() for col in np.eye(N_STATES)])
    r_u, r_v, r_w = (DT * v / (length * FT_M) for length in (lu, lv, lw))
    assert nxt[0, 0] == pytest.approx(np.exp(-r_u), rel=1e-12)
    assert (nxt[1, 1], nxt[1, 2], nxt[2, 2]) == pytest.approx((np.exp(-r_v), r_v * np.exp(-r_v), np.exp(-r_v)), rel=1e-12)
    assert (nxt[3, 3], nxt[3, 4], nxt[4, 4]) == pytest.approx((np.exp(-r_w), r_w * np.exp(-r_w), np.exp(-r_w)), rel=1e-12)
    # and the driving noise keeps the scaled states at their stationary variance (1 for u, 1/2 for v1)
    noise_gain = np.array([np.array(step_function()(zeros[:N_STATES], col, h_ft * FT_M, v, p)[0]).ravel() for col in np.eye(N_NOISE)])
    assert noise_gain[0, 0] ** 2 + np.exp(-2 * r_u) == pytest.approx(1.0, rel=1e-12)
    assert noise_gain[1, 1] ** 2 + np.exp(-2 * r_v) / 2 == pytest.approx(0.5, rel=1e-9)


H_SIM_FT, V_SIM = 100.0, 60.0  # a height where the altitude factor is far from 1 (L_u / L_w = 5.0)


@pytest.fixture(scope="module")
def gusts():
    """24 realisations over 80 L_u / V each, at 100 ft and 60 m/s in W20 = 30 kt, from steady state."""
    (lu, _, _), _ = mil_f_8785c(H_SIM_FT, 30.0)
    n_real, n_frames = 24, int(80 * lu * FT_M / V_SIM / DT)
    f = step_function().map(n_real)
    p = ENVIRONMENT_PARAMETERS.vector({"wind_head_20ft": 10 * KT_MS, "turbulence_gain": 3.0})
    rng = np.random.default_rng(17)
    z = np.column_stack([stationary_state(rng) for _ in range(n_real)])
    out = np.empty((3, n_real, n_frames))
    for k in range(n_frames):
        z, g = f(z, rng.standard_normal((N_NOISE, n_real)), H_SIM_FT * FT_M, V_SIM, p)
        out[:, :, k] = np.asarray(g)
    return out


def test_simulated_sigma_matches_the_standard(gusts):
    _, sigma_kt = mil_f_8785c(H_SIM_FT, 30.0)
    for i in range(3):
        assert np.std(gusts[i]) == pytest.approx(sigma_kt[i] * KT_MS, rel=0.06), "uvw"[i]


def test_simulated_correlation_at_one_length_scale(gusts):
    """R_u(tau) = sigma^2 exp(-V tau / L_u); R_w(tau) = sigma^2 (1 - V tau / (2 L_w)) exp(-V tau / L_w)."""
    (lu, _, lw), _ = mil_f_8785c(H_SIM_FT, 30.0)
    for i, length, expected in ((0, lu, np.exp(-1.0)), (2, lw, 0.5 * np.exp(-1.0))):
        lag = int(round(length * FT_M / V_SIM / DT))
        g = gusts[i]
        rho = np.mean(g[:, :-lag] * g[:, lag:]) / np.mean(g * g)
        assert rho == pytest.approx(expected, abs=0.06), "uvw"[i]


def test_simulated_psd_matches_the_standard_in_three_bands(gusts):
    lengths, sigma_kt = mil_f_8785c(H_SIM_FT, 30.0)
    for i, comp in enumerate("uvw"):
        f, pxx = welch(gusts[i], fs=1 / DT, nperseg=2048, axis=-1)
        pxx = pxx.mean(axis=0)
        model = dryden_psd_per_hz(f, sigma_kt[i] * KT_MS, lengths[i] * FT_M, V_SIM, comp)
        for lo, hi in ((0.05, 0.15), (0.3, 1.0), (2.0, 5.0)):
            band = (f >= lo) & (f <= hi)
            assert pxx[band].mean() == pytest.approx(model[band].mean(), rel=0.2), (comp, lo)


def _lyapunov_scaled_double_pole() -> np.ndarray:
    """Stationary covariance of zeta' = [[-1, 0], [1, -1]] zeta + [1, 0]' n (time in units of T)."""
    a = np.array([[-1.0, 0.0], [1.0, -1.0]])
    return solve_continuous_lyapunov(a, -np.array([[1.0, 0.0], [0.0, 0.0]]))


def test_noise_enters_each_filter_alone_and_keeps_it_stationary():
    """Deterministic, from the one-step map z+ = Ad z + Ld e: Ld is block diagonal (u, v and w driven
    by their own noise samples, lower-triangular Cholesky factors with positive diagonal), and the
    stationary covariance diag(1, P, P) of the scaled filters is a fixed point: P = Ad P Ad' + Ld Ld'."""
    h, v = 80 * FT_M, 70.0
    p = ENVIRONMENT_PARAMETERS.vector({"wind_head_20ft": 15 * KT_MS})
    zeros = np.zeros(N_STATES)
    ad = np.column_stack([np.array(step_function()(col, np.zeros(N_NOISE), h, v, p)[0]).ravel() for col in np.eye(N_STATES)])
    ld = np.column_stack([np.array(step_function()(zeros, col, h, v, p)[0]).ravel() for col in np.eye(N_NOISE)])
    blocks = np.zeros((5, 5), dtype=bool)
    blocks[0, 0] = True
    blocks[1:3, 1:3] = blocks[3:5, 3:5] = np.tril(np.ones((2, 2), dtype=bool))
    assert np.all(ld[~blocks] == 0.0) and np.all(np.diag(ld) > 0.0)
    assert np.all(ad[~blocks] == 0.0)
    p2 = _lyapunov_scaled_double_pole()
    np.testing.assert_allclose(p2, [[0.5, 0.25], [0.25, 0.25]], atol=1e-12)  # the closed form
    stationary = np.zeros((5, 5))
    stationary[0, 0] = 1.0
    stationary[1:3, 1:3] = stationary[3:5, 3:5] = p2
    np.testing.assert_allclose(ad @ stationary @ ad.T + ld @ ld.T, stationary, atol=1e-12)


def test_stationary_start_has_the_stationary_covariance():
    """20000 draws of the start state: covariance diag(1, P, P) (P from the Lyapunov equation), no
    correlation between the u, v and w filters."""
    rng = np.random.default_rng(3)
    z = np.array([stationary_state(rng) for _ in range(20000)])
    expected = np.zeros((5, 5))
    expected[0, 0] = 1.0
    expected[1:3, 1:3] = expected[3:5, 3:5] = _lyapunov_scaled_double_pole()
    np.testing.assert_allclose(np.cov(z.T), expected, atol=0.03)


@pytest.mark.parametrize("component", ["u", "v", "w"])
def test_module_psd_is_the_standards_spectrum(component):
    """The module's dryden_psd (per rad/s) against the standard's per-Hz form: Phi(w) = S(f) / (2 pi)."""
    (lu, _, lw), (su, _, sw) = mil_f_8785c(120.0, 30.0)
    length, sigma = ((lu, su) if component != "w" else (lw, sw))
    length, sigma, v = length * FT_M, sigma * KT_MS, 65.0
    f = np.array([0.01, 0.1, 0.5, 2.0, 8.0])
    np.testing.assert_allclose(dryden_psd(2 * np.pi * f, sigma, length, v, component),
                               dryden_psd_per_hz(f, sigma, length, v, component) / (2 * np.pi), rtol=1e-12)
