"""The full 7-state flutter plant (hinge moment, actuator compliance, aileron inertia on) against an
independent numpy transcription of the data sheet (reference flutter.md; paper eqs. 3 to 13).

Data sheet, written out: wing M q'' + B q' + K q = [-L, M_E] with the aileron's inertia coupling
J_f zeta'' in the pitch row (mass-balanced aileron, S_f = 0); the actuator loop
zeta = G_c(s) (zeta_c + d F) with the load F = M_H - J_f theta'' (paper eq. 11 with S_f = 0).
Two expectations: the matrices (A, B) assembled here, and the static equilibrium of an alpha0 step
solved directly from the static equations (no dynamics involved).
"""

import numpy as np
import pytest

from models.flutter import ACTUATORS, linear_matrices, plant

# flutter.md, the project's equivalent section (typed in)
RHO, B, A_EA, X_T, R2, MU = 1.225, 1.5, -0.45, 0.03, 0.25, 340.0
F_H, F_T, ZETA_S = 1.4, 3.0, 0.02
C_HINGE, C_H_ALPHA, C_H_ZETA, J_F_REL = 0.5, -0.25, -0.55, 0.002
# the data sheet's closed forms for the hinge at c = 0.5 semichords (printed: 3.826 and -0.2165)
C_L_ZETA = 2 * (np.sqrt(1 - C_HINGE**2) + np.arccos(C_HINGE))
C_M_ZETA = -0.5 * (1 - C_HINGE) * np.sqrt(1 - C_HINGE**2)
TOL = 1e-9  # relative to each row's largest entry


def section(mass_factor: float = 1.0, aileron_inertia: float = J_F_REL) -> dict[str, float]:
    m0 = MU * np.pi * RHO * B**2
    i0 = m0 * R2 * B**2
    w_h, w_t = 2 * np.pi * F_H, 2 * np.pi * F_T
    return {"M": mass_factor * np.array([[m0, m0 * X_T * B], [m0 * X_T * B, i0]]),
            "K": np.diag([m0 * w_h**2, i0 * w_t**2]), "C": np.diag([2 * ZETA_S * m0 * w_h, 2 * ZETA_S * i0 * w_t]),
            "J": aileron_inertia * m0 * B**2}


def actuator_denominator(kind: str, f_b: float, f_lag: float = 10.0) -> np.ndarray:
    """Monic denominator [1, a2, a1, a0] of G_c (its numerator is a0: unit static gain)."""
    w = 2 * np.pi * f_b
    if kind == "robust":
        return np.polymul([1.0, w], [1.0, 1.4 * w, w**2])
    wl = 2 * np.pi * f_lag
    return np.polymul([1.0, 2 * 0.5 * w, w**2], [1.0, wl])


def reference_ab(u: float, mass_factor: float = 1.0, kind: str = "robust", f_b: float = 12.0, d: float = 6e-8,
                 c_h: tuple[float, float] = (C_H_ALPHA, C_H_ZETA), aileron_inertia: float = J_F_REL):
    """A (7x7), B (7x2) for x = [h, theta, zeta, h', theta', zeta', zeta''], inputs [zeta_c, alpha0]."""
    s = section(mass_factor, aileron_inertia)
    n = 9  # columns: the 7 states, then zeta_c, alpha0
    e = np.eye(n)
    h, th, ze, hd, thd, zed, zedd, zc, a0 = e
    # effective angle times U^2: alpha = alpha0 + theta + h'/U + (1/2 - a) b theta'/U
    u2_alpha = u**2 * (a0 + th) + u * (hd + (0.5 - A_EA) * B * thd)
    lift = RHO * B * (2 * np.pi * u2_alpha + C_L_ZETA * u**2 * ze)
    moment = (0.5 + A_EA) * B * lift + 2 * RHO * u**2 * B**2 * C_M_ZETA * ze
    hinge = 2 * RHO * B**2 * (c_h[0] * u2_alpha + c_h[1] * u**2 * ze)
    q, qd = np.vstack([h, th]), np.vstack([hd, thd])
    generalised = np.vstack([-lift, moment]) - s["C"] @ qd - s["K"] @ q - np.outer([0.0, s["J"]], zedd)
    acc = np.linalg.solve(s["M"], generalised)  # rows: h'', theta'' as linear forms of (x, u)
    load = hinge - s["J"] * acc[1]
    _, a2, a1, a0_coef = actuator_denominator(kind, f_b)
    jerk = a0_coef * (zc + d * load - ze) - a1 * zed - a2 * zedd
    rows = np.vstack([hd, thd, zed, acc[0], acc[1], zedd, jerk])
    return rows[:, :7], rows[:, 7:]


def test_flap_coefficients_are_the_data_sheet_values():
    """The closed forms against the data sheet's printed digits."""
    assert (round(C_L_ZETA, 3), round(C_M_ZETA, 4)) == (3.826, -0.2165)


def _close(model_ab, ref_ab):
    """Entries agree to TOL relative to each row's largest entry."""
    for got, exp, what in zip(model_ab, ref_ab, "AB"):
        np.testing.assert_array_less(_row_relative(got, exp), TOL, err_msg=what)


def _row_relative(got: np.ndarray, exp: np.ndarray) -> np.ndarray:
    return np.abs(got - exp) / np.maximum(np.abs(exp).max(axis=1, keepdims=True), 1e-30)


@pytest.mark.parametrize("u, mass_factor", [(0.0, 1.0), (200.0, 0.85), (272.6, 1.0), (330.0, 1.15)])
@pytest.mark.parametrize("actuator", ["robust_12hz", "robust_5hz", "conventional_3hz"])
def test_full_plant_matches_the_data_sheet(u, mass_factor, actuator):
    act = ACTUATORS[actuator]
    p = plant(u, mass_factor, actuator)
    _close((p.A, p.B), reference_ab(u, mass_factor, act.kind, act.bandwidth_hz, act.compliance))


@pytest.mark.parametrize("switch", ["compliance", "hinge", "inertia"])
def test_each_coupling_path_on_its_own(switch):
    """Each of the three paths switched off alone, at 300 m/s: the model follows the data sheet and the
    path visibly changes the plant (so a path wired to the wrong term cannot hide)."""
    model_kw = {"compliance": {"actuator_compliance": 0.0}, "hinge": {"c_h_alpha": 0.0, "c_h_zeta": 0.0},
                "inertia": {"aileron_inertia": 0.0}}[switch]
    ref_kw = {"compliance": {"d": 0.0}, "hinge": {"c_h": (0.0, 0.0)}, "inertia": {"aileron_inertia": 0.0}}[switch]
    a, b, _, _ = linear_matrices("robust", eas=300.0, **model_kw)
    ref = reference_ab(300.0, **ref_kw)
    _close((a, b), ref)
    full = reference_ab(300.0)
    assert _row_relative(full[0], ref[0]).max() > 1e4 * TOL


def test_static_response_to_alpha0_with_compliance():
    """Steady state of a unit alpha0 step at 150 m/s, zero command: K q = [-L, M_E], zeta = d M_H.

    Solved here as a 3x3 static system in (h, theta, zeta): no dynamics, no actuator polynomial."""
    u, d = 150.0, 6e-8
    s = section()
    qd = RHO * u**2 * B  # lift per rad
    # unknowns (h, theta, zeta); alpha = 1 + theta at rest
    lift_row = qd * np.array([0.0, 2 * np.pi, C_L_ZETA])
    moment_row = (0.5 + A_EA) * B * lift_row + np.array([0.0, 0.0, 2 * RHO * u**2 * B**2 * C_M_ZETA])
    hinge_row = 2 * RHO * u**2 * B**2 * np.array([0.0, C_H_ALPHA, C_H_ZETA])
    lhs = np.vstack([s["K"][0] @ np.eye(2, 3) + lift_row,
                     s["K"][1] @ np.eye(2, 3) - moment_row,
                     np.array([0.0, 0.0, 1.0]) - d * hinge_row])
    rhs = np.array([-qd * 2 * np.pi, (0.5 + A_EA) * B * qd * 2 * np.pi, d * 2 * RHO * u**2 * B**2 * C_H_ALPHA])
    static = np.linalg.solve(lhs, rhs)
    a, b, _, _ = linear_matrices("robust", eas=u)
    x_ss = -np.linalg.solve(a, b[:, 1])
    np.testing.assert_allclose(x_ss[:3], static, rtol=1e-9)
    assert x_ss[2] < 0.0  # the hinge moment of a nose-up alpha pushes the trailing edge up: the surface yields
