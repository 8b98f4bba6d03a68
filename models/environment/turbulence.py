"""Dryden turbulence, MIL-F-8785C low altitude, as exactly discretised shaping filters (docs/models/autoland.md sec. 4).

Scales (h in ft, h < 1000 ft): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4.
Filters for white noise of unit intensity, T = L / V:
H_u = sigma_u sqrt(2 T) / (1 + T s); H_v, H_w = sigma sqrt(T) (1 + sqrt(3) T s) / (1 + T s)^2,
each giving exactly sigma^2 of variance.

Discretisation: over one frame dt the filter is linear with constant T (h and V are frozen at the
frame start), so its exact discrete form is z+ = Ad z + Ld e with e ~ N(0, I) and Ld Ld' the
integrated noise covariance (Van Loan). The states are scaled by sqrt(T) so that their stationary
covariance does not depend on T: a change of h or V between frames keeps the process stationary, and
tiny time constants near the ground cannot make the step unstable (what plain RK4 at 100 Hz does
below about 0.25 m). The height is also floored at 10 ft and held at 1000 ft (top of the low-altitude
model; an approach starts below it).
State per sample: 5 numbers [u; v1, v2; w1, w2]; noise per frame: 5 unit normal samples.
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca
import numpy as np

from models.environment.units import FT, KT
from models.parameters import Parameter, ParameterSet

__all__ = ["TURBULENCE_PARAMETERS", "N_STATES", "N_NOISE", "dryden_scales", "dryden_psd",
           "second_order_transition", "dryden_step", "stationary_state"]

N_STATES = 5
N_NOISE = 5
_H_FLOOR_FT = 10.0  # ft, docs/models/autoland.md sec. 4: height floor of the turbulence model
_H_TOP_FT = 1000.0  # ft, top of the MIL-F-8785C low-altitude model
_SQ3 = 3.0 ** 0.5

TURBULENCE_PARAMETERS = ParameterSet([
    Parameter("turbulence_w20_floor", 5.0 * KT, "m/s", "environment",
              "docs/models/autoland.md sec. 5: W20 is the mean wind magnitude at 20 ft, at least 5 kt", lower=0.0, upper=25.0),
    Parameter("turbulence_gain", 1.0, "1", "environment",
              "assumption: 1 gives the docs/models/autoland.md sec. 5 intensity, 0 switches turbulence off", lower=0.0, upper=5.0,
              description="factor on W20 (15 kt light, 30 kt moderate, 45 kt severe)"),
])


def dryden_scales(h: ca.SX | float, w20: ca.SX | float) -> tuple:
    """Length scales (L_u, L_v, L_w) [m] and intensities (sigma_u, sigma_v, sigma_w) [m/s] at height h [m]
    above ground for the wind speed W20 [m/s] at 20 ft."""
    h_ft = ca.fmin(ca.fmax(h / FT, _H_FLOOR_FT), _H_TOP_FT)
    base = 0.177 + 0.000823 * h_ft
    l_uv = h_ft / base**1.2 * FT
    sigma_w = 0.1 * w20
    sigma_uv = sigma_w / base**0.4
    return (l_uv, l_uv, h_ft * FT), (sigma_uv, sigma_uv, sigma_w)


def dryden_psd(omega: np.ndarray, sigma: float, length: float, v: float, component: str) -> np.ndarray:
    """Dryden PSD Phi(omega) [(m/s)^2 / (rad/s)], one-sided: its integral over omega from 0 to inf is sigma^2.

    docs/models/autoland.md sec. 4 form with Omega = omega / V; ``component`` "u" (first order) or "v"/"w"
    (second order); omega [rad/s], length [m], V [m/s]."""
    t = length / v
    if component == "u":
        return sigma**2 * (2 * t / np.pi) / (1 + (t * omega) ** 2)
    return sigma**2 * (t / np.pi) * (1 + 3 * (t * omega) ** 2) / (1 + (t * omega) ** 2) ** 2


def second_order_transition(r: ca.SX | float) -> tuple:
    """Exact transition (Ad, Ld) over r = dt / T of the scaled double-pole filter (4 entries each, row-major).

    Continuous form: zeta' = (1/T) [[-1, 0], [1, -1]] zeta + (1/sqrt(T)) [1, 0]' n, n unit-intensity noise.
    """
    e = ca.exp(-r)
    e2 = e * e
    q11 = (1.0 - e2) / 2.0
    q12 = (1.0 - e2 * (1.0 + 2.0 * r)) / 4.0
    q22 = (1.0 - e2 * (1.0 + 2.0 * r + 2.0 * r * r)) / 4.0
    l11 = ca.sqrt(q11)
    l21 = q12 / l11
    l22 = ca.sqrt(ca.fmax(q22 - l21 * l21, 0.0))
    return (e, 0.0, r * e, e), (l11, 0.0, l21, l22)


def _second_order(z1, z2, e1, e2, r):
    (a11, _, a21, a22), (l11, _, l21, l22) = second_order_transition(r)
    return a11 * z1 + l11 * e1, a21 * z1 + a22 * z2 + l21 * e1 + l22 * e2


def dryden_step(z, noise, h, v, p: Mapping[str, ca.SX | float], dt: float) -> tuple:
    """Advance the turbulence filters by dt [s]; returns (z_next (5,), gust (u_g, v_g, w_g) [m/s] at the frame start).

    ``z`` the 5 scaled states, ``noise`` 5 unit normal samples, h [m] height above ground, v [m/s]
    true airspeed (floored at 1 m/s). W20 = turbulence_gain * max(|mean wind at 20 ft|, floor).
    Gusts are air-mass velocities along the runway x, y and up (assumption: the aircraft flies
    along the runway, so the longitudinal component is taken along x).
    """
    w20 = p["turbulence_gain"] * ca.fmax(ca.sqrt(p["wind_head_20ft"] ** 2 + p["wind_cross_20ft"] ** 2),
                                         p["turbulence_w20_floor"])
    (l_u, l_v, l_w), (s_u, s_v, s_w) = dryden_scales(h, w20)
    v = ca.fmax(v, 1.0)
    gust = (s_u * z[0], s_v * (_SQ3 * z[1] + (1.0 - _SQ3) * z[2]), s_w * (_SQ3 * z[3] + (1.0 - _SQ3) * z[4]))
    a_u = ca.exp(-dt * v / l_u)
    u_next = a_u * z[0] + ca.sqrt(1.0 - a_u * a_u) * noise[0]
    v_next = _second_order(z[1], z[2], noise[1], noise[2], dt * v / l_v)
    w_next = _second_order(z[3], z[4], noise[3], noise[4], dt * v / l_w)
    return ca.vertcat(u_next, *v_next, *w_next), gust


def stationary_state(rng: np.random.Generator) -> np.ndarray:
    """A draw of the 5 scaled states from their stationary distribution (start a run in steady turbulence)."""
    cov2 = np.array([[0.5, 0.25], [0.25, 0.25]])
    l2 = np.linalg.cholesky(cov2)
    e = rng.standard_normal(5)
    return np.concatenate([[e[0]], l2 @ e[1:3], l2 @ e[3:5]])
