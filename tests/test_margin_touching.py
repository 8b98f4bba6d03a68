"""The margins' rule for tangencies (criteria._frequency, "Crossings"): a Nyquist curve that touches the
negative real axis, or a gain curve that touches 1, counts the touching point whether rounding makes it
a pair of crossings or a near miss; a clear miss does not count."""

from __future__ import annotations

import control
import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

import criteria.linear as lin
from criteria._frequency import TOUCH

# L(s) = -G / (s + 1) ((s + A) / (s + B))^2: the phase lag of 1 / (s + 1) and the lead of the double
# (s + A) / (s + B) leave arg L + 180 deg negative but for one interior maximum, which is 0 at B = B*
A, G = 5.0, 120.0


def _phase_offset(w: float, b: float) -> float:
    """arg L(jw) + pi [rad] (closed form)."""
    return -np.arctan(w) + 2.0 * np.arctan(w / A) - 2.0 * np.arctan(w / b)


def _interior_maximum(b: float) -> tuple[float, float]:
    r = minimize_scalar(lambda w: -_phase_offset(w, b), bounds=(2.0, 1e3), method="bounded",
                        options={"xatol": 1e-13})
    return -float(r.fun), float(r.x)


B_TOUCH = brentq(lambda b: _interior_maximum(b)[0], 20.0, 100.0, xtol=1e-15)
W_TOUCH = _interior_maximum(B_TOUCH)[1]


def _lead_lag(b: float) -> control.StateSpace:
    return control.ss(control.tf([-G], [1.0, 1.0]) * control.tf([1.0, A], [1.0, b]) ** 2)


def _touching_margin_db() -> float:
    s = 1j * W_TOUCH
    return abs(20.0 * np.log10(abs(G / (s + 1.0) * ((s + A) / (s + B_TOUCH)) ** 2)))


def test_the_touching_point_is_the_nearest_crossing() -> None:
    dc_db = abs(20.0 * np.log10(G * (A / B_TOUCH) ** 2))  # L(0) is on the negative real axis too
    assert _touching_margin_db() < dc_db - 3.0


@pytest.mark.parametrize("relative", [-1e-9, 0.0, 1e-9], ids=["near-miss", "tangent", "pair"])
def test_a_phase_tangency_counts_on_both_sides_of_it(relative: float) -> None:
    b = B_TOUCH * (1.0 + relative)
    assert abs(np.sin(_interior_maximum(b)[0])) < TOUCH  # within the rule's tolerance of touching
    assert abs(lin.gain_margin_db(_lead_lag(b))) == pytest.approx(_touching_margin_db(), abs=1e-6)


def test_a_clear_miss_of_the_axis_is_no_crossing() -> None:
    b = B_TOUCH * (1.0 - 1e-3)
    assert abs(np.sin(_interior_maximum(b)[0])) > 100 * TOUCH
    dc_db = abs(20.0 * np.log10(G * (A / b) ** 2))
    assert abs(lin.gain_margin_db(_lead_lag(b))) == pytest.approx(dc_db, rel=1e-9)


# L(s) = k w0^2 / (s^2 + 2 zeta w0 s + w0^2): |L| peaks at w_r = w0 sqrt(1 - 2 zeta^2), where it touches 1
# at k* = 2 zeta sqrt(1 - zeta^2)
W0, ZETA = 2.0, 0.05
K_TOUCH = 2.0 * ZETA * np.sqrt(1.0 - ZETA**2)
W_PEAK = W0 * np.sqrt(1.0 - 2.0 * ZETA**2)


def _resonance(k: float) -> control.StateSpace:
    return control.ss(control.tf([k * W0**2], [1.0, 2.0 * ZETA * W0, W0**2]))


def _touching_phase_margin_deg() -> float:
    s = 1j * W_PEAK
    return 180.0 - abs(np.degrees(np.angle(W0**2 / (s**2 + 2 * ZETA * W0 * s + W0**2))))


@pytest.mark.parametrize("relative", [-1e-9, 0.0, 1e-9], ids=["near-miss", "tangent", "pair"])
def test_a_gain_curve_touching_one_counts_on_both_sides_of_it(relative: float) -> None:
    pm = lin.phase_margin_deg(_resonance(K_TOUCH * (1.0 + relative)))
    assert pm == pytest.approx(_touching_phase_margin_deg(), abs=0.01)


def test_a_gain_peak_clearly_below_one_is_no_crossover() -> None:
    assert lin.phase_margin_deg(_resonance(K_TOUCH * (1.0 - 1e-3))) == lin.INFINITE_PHASE_MARGIN_DEG
