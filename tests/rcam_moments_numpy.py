"""Independent numpy implementation of the RCAM moments and body-rate derivatives (tests' reference).

Written from docs/models/rcam.md sec. 1 to 4 (published RCAM) with the project's multiplicative
tolerances and the ISA density (sec. 6); no code shared with models/rcam. Ground effect is left out.
Angles in rad, SI units. ``p`` is a dict of the model's parameter values by name.
"""

from __future__ import annotations

import numpy as np

CBAR, S, S_T, L_T, G, M_REF = 6.6, 260.0, 64.0, 24.8, 9.81, 120_000.0
X_AC = 0.12
ENGINES = (np.array([0.0, -7.94, -1.9]), np.array([0.0, 7.94, -1.9]))  # F_m [m]
INERTIA = np.array([40.07, 64.0, 99.92, 2.0923])  # per unit mass [m^2]
ALPHA_L0 = np.radians(-11.5)


def isa_density(z: float, dT: float) -> float:
    """ISA troposphere density [kg/m^3] at geometric altitude z [m] with temperature offset dT [K]."""
    H = 6_356_766.0 * z / (6_356_766.0 + z)
    T_std = 288.15 - 0.0065 * H
    p = 101_325.0 * (T_std / 288.15) ** (9.80665 / (0.0065 * 287.05287))
    return p / (287.05287 * (T_std + dT))


def inertia_matrix(p: dict) -> np.ndarray:
    ixx, iyy, izz, ixz = INERTIA * p["mass"] * np.array([p["tol_Ixx"], p["tol_Iyy"], p["tol_Izz"], p["tol_Ixz"]])
    return np.array([[ixx, 0.0, -ixz], [0.0, iyy, 0.0], [-ixz, 0.0, izz]])


def moments(V_a: np.ndarray, omega: np.ndarray, surfaces: np.ndarray, dth: np.ndarray, h: float,
            p: dict) -> np.ndarray:
    """Aerodynamic plus engine moment about the CG [N m], body axes, for the air-relative body velocity
    V_a [m/s], rates omega [rad/s], surfaces (dA, dT, dR) [rad], engine states dth [rad], CG height h [m]."""
    dA, dT, dR = surfaces
    Va = np.linalg.norm(V_a)
    alpha, beta = np.arctan2(V_a[2], V_a[0]), np.arcsin(V_a[1] / Va)
    Q = 0.5 * isa_density(p["airport_elevation"] + h, p["isa_dT"]) * Va**2
    eps = 0.25 * (alpha - ALPHA_L0)
    CL_wb = 5.5 * (alpha - ALPHA_L0) if alpha <= np.radians(14.5) else (
        -768.5 * alpha**3 + 609.2 * alpha**2 - 155.2 * alpha + 15.212)
    CL_t = 3.1 * S_T / S * (alpha - eps + dT + 1.3 * omega[1] * L_T / Va)
    CL = p["tol_CL_wb"] * CL_wb + p["tol_CL_t"] * CL_t
    CD = p["tol_CD"] * (0.13 + 0.07 * (5.5 * alpha + 0.654) ** 2)
    CY = p["tol_CY_beta"] * (-1.6 * beta) + p["tol_CY_dR"] * 0.24 * dR
    F_s = Q * S * np.array([-CD, CY, -CL])
    ca_, sa = np.cos(alpha), np.sin(alpha)
    F_A = np.array([ca_ * F_s[0] - sa * F_s[2], F_s[1], sa * F_s[0] + ca_ * F_s[2]])
    c_v = CBAR / Va
    k = S_T * L_T / (S * CBAR)
    Cl = (p["tol_Cl_beta"] * -1.4 * beta + c_v * (p["tol_Cl_p"] * -11.0 * omega[0] + p["tol_Cl_r"] * 5.0 * omega[2])
          + p["tol_Cl_dA"] * -0.6 * dA + p["tol_Cl_dR"] * 0.22 * dR)
    Cm = (p["tol_Cm0"] * -0.59 + p["tol_Cm_alpha"] * -3.1 * k * (alpha - eps)
          + p["tol_Cm_q"] * c_v * -4.03 * S_T * L_T**2 / (S * CBAR**2) * omega[1] + p["tol_Cm_dT"] * -3.1 * k * dT)
    Cn = (p["tol_Cn_beta"] * (1.0 - alpha * 180.0 / (15.0 * np.pi)) * beta
          + c_v * (p["tol_Cn_p"] * 1.7 * omega[0] + p["tol_Cn_r"] * -11.5 * omega[2]) + p["tol_Cn_dR"] * -0.63 * dR)
    M_ac = np.array([Cl, Cm, Cn]) * Q * S * CBAR
    r_cg_m = np.array([p["x_cg"] * CBAR, 0.0, p["z_cg"] * CBAR])
    M = M_ac + np.cross(F_A, r_cg_m - np.array([X_AC * CBAR, 0.0, 0.0]))
    for eng, d in zip(ENGINES, dth):
        arm = np.array([r_cg_m[0] - eng[0], eng[1] - r_cg_m[1], r_cg_m[2] - eng[2]])
        M += np.cross(arm, np.array([d * M_REF * G, 0.0, 0.0]))
    return M


def body_rate_derivatives(V_a, omega, surfaces, dth, h, p) -> np.ndarray:
    """omega' = I^-1 (M - omega x I omega) [rad/s^2] (rcam.md sec. 4)."""
    inertia = inertia_matrix(p)
    return np.linalg.solve(inertia, moments(V_a, omega, surfaces, dth, h, p) - np.cross(omega, inertia @ omega))
