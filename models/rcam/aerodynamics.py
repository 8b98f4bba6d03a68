"""RCAM aerodynamics (docs/models/rcam.md sec. 2) with multiplicative tolerances and ground effect (sec. 6).

Each published term of a coefficient is multiplied by a tolerance factor ``tol_<term>`` (nominal 1):
longitudinal terms within 10 %, lateral ones within 30 %, as the thesis's Table 2.5 (Sec. 5.2).
Ground effect adds dCL, dCD and dCm (about the aerodynamic centre) times exp(-k h / b), h the CG
height above the runway surface (floored at 0), b the wing span. All angles in rad.
"""

from __future__ import annotations

from typing import NamedTuple

import casadi as ca
import numpy as np

from models.parameters import Parameter, ParameterSet
from models.rcam.airframe import CBAR, L_T, S, S_T, X_AC

__all__ = ["AERO_PARAMETERS", "Coefficients", "coefficients", "forces_moments"]

ALPHA_L0 = -11.5 * np.pi / 180  # rad, zero-lift angle of the wing-body (docs/models/rcam.md sec. 2)
ALPHA_SWITCH = 14.5 * np.pi / 180  # rad, start of the cubic lift branch (docs/models/rcam.md sec. 2)

_LON = "assumption: longitudinal tolerance up to 10 % (thesis Table 2.5)"
_LAT = "assumption: lateral tolerance up to 30 % (thesis Table 2.5)"
_GE = "assumption: docs/models/rcam.md sec. 6 (ground-effect increments; 30 % tolerance as thesis Table 2.5)"
_GE_K = "docs/models/rcam.md sec. 6 (decay matched to NASA flight measurements of a large transport)"


def _tol(name: str, source: str, width: float, what: str) -> Parameter:
    return Parameter(f"tol_{name}", 1.0, "1", "uncertain", source, 1.0 - width, 1.0 + width, f"factor on {what}")


AERO_PARAMETERS = ParameterSet([
    _tol("CL_wb", _LON, 0.1, "wing-body lift CL_wb"),
    _tol("CL_t", _LON, 0.1, "tail lift CL_t"),
    _tol("CD", _LON, 0.1, "drag CD"),
    _tol("Cm0", _LON, 0.1, "pitching moment offset (-0.59)"),
    _tol("Cm_alpha", _LON, 0.1, "pitching moment from alpha - eps"),
    _tol("Cm_q", _LON, 0.1, "pitch damping"),
    _tol("Cm_dT", _LON, 0.1, "tailplane pitch effectiveness"),
    _tol("CY_beta", _LAT, 0.3, "side force from beta"),
    _tol("CY_dR", _LAT, 0.3, "side force from rudder"),
    _tol("Cl_beta", _LAT, 0.3, "dihedral effect"),
    _tol("Cl_p", _LAT, 0.3, "roll damping"),
    _tol("Cl_r", _LAT, 0.3, "roll due to yaw rate"),
    _tol("Cl_dA", _LAT, 0.3, "aileron roll effectiveness"),
    _tol("Cl_dR", _LAT, 0.3, "roll due to rudder"),
    _tol("Cn_beta", _LAT, 0.3, "directional stability"),
    _tol("Cn_p", _LAT, 0.3, "yaw due to roll rate"),
    _tol("Cn_r", _LAT, 0.3, "yaw damping"),
    _tol("Cn_dR", _LAT, 0.3, "rudder yaw effectiveness"),
    Parameter("span", 44.84, "m", "known", "assumption: docs/models/rcam.md sec. 6 (A300-size wing)", 30.0, 60.0,
              "wing span, scales the ground-effect height"),
    Parameter("ge_dCL", 0.12, "1", "uncertain", _GE, 0.084, 0.156, "lift increment at h = 0"),
    Parameter("ge_dCD", -0.025, "1", "uncertain", _GE, -0.0325, -0.0175, "drag increment at h = 0"),
    Parameter("ge_dCm", -0.05, "1", "uncertain", _GE, -0.065, -0.035, "pitching moment increment at h = 0"),
    Parameter("ge_k_force", 8.0, "1", "known", _GE_K, 1.0, 20.0, "decay factor of dCL and dCD"),
    Parameter("ge_k_moment", 4.0, "1", "known", _GE_K, 1.0, 20.0, "decay factor of dCm"),
])


class Coefficients(NamedTuple):
    """Non-dimensional force (stability axes) and moment (body axes, about the a.c.) coefficients."""

    CL: ca.SX
    CD: ca.SX
    CY: ca.SX
    Cl: ca.SX
    Cm: ca.SX
    Cn: ca.SX


def coefficients(alpha: ca.SX, beta: ca.SX, omega: ca.SX, Va: ca.SX, surfaces: ca.SX, h_agl: ca.SX | None,
                 p: dict[str, ca.SX]) -> Coefficients:
    """Coefficients at alpha, beta [rad], body rates [rad/s], airspeed Va [m/s], surfaces (dA, dT, dR)
    [rad]; ``h_agl`` is the CG height above the surface [m] for ground effect, or None for none."""
    dA, dT, dR = surfaces[0], surfaces[1], surfaces[2]
    c_v = CBAR / Va
    # lift: wing-body (linear, then the published cubic above 14.5 deg) plus tail
    CL_wb = ca.if_else(alpha <= ALPHA_SWITCH, 5.5 * (alpha - ALPHA_L0),
                       ((-768.5 * alpha + 609.2) * alpha - 155.2) * alpha + 15.212)
    eps = 0.25 * (alpha - ALPHA_L0)  # downwash
    alpha_t = alpha - eps + dT + 1.3 * omega[1] * L_T / Va
    CL_t = 3.1 * (S_T / S) * alpha_t
    CL = p["tol_CL_wb"] * CL_wb + p["tol_CL_t"] * CL_t
    CD = p["tol_CD"] * (0.13 + 0.07 * (5.5 * alpha + 0.654) ** 2)
    CY = p["tol_CY_beta"] * (-1.6 * beta) + p["tol_CY_dR"] * (0.24 * dR)
    vol = S_T * L_T / (S * CBAR)  # tail volume
    Cl = (p["tol_Cl_beta"] * (-1.4 * beta) + c_v * (p["tol_Cl_p"] * (-11.0) * omega[0] + p["tol_Cl_r"] * 5.0 * omega[2])
          + p["tol_Cl_dA"] * (-0.6 * dA) + p["tol_Cl_dR"] * (0.22 * dR))
    Cm = (p["tol_Cm0"] * (-0.59) + p["tol_Cm_alpha"] * (-3.1 * vol * (alpha - eps))
          + p["tol_Cm_q"] * c_v * (-4.03 * vol * L_T / CBAR) * omega[1] + p["tol_Cm_dT"] * (-3.1 * vol * dT))
    Cn = (p["tol_Cn_beta"] * (1.0 - alpha * 180.0 / (15.0 * np.pi)) * beta
          + c_v * (p["tol_Cn_p"] * 1.7 * omega[0] + p["tol_Cn_r"] * (-11.5) * omega[2]) + p["tol_Cn_dR"] * (-0.63 * dR))
    if h_agl is not None:
        h_b = ca.fmax(h_agl, 0.0) / p["span"]
        decay_force = ca.exp(-p["ge_k_force"] * h_b)
        CL = CL + p["ge_dCL"] * decay_force
        CD = CD + p["ge_dCD"] * decay_force
        Cm = Cm + p["ge_dCm"] * ca.exp(-p["ge_k_moment"] * h_b)
    return Coefficients(CL, CD, CY, Cl, Cm, Cn)


def forces_moments(c: Coefficients, q_bar: ca.SX, cos_a: ca.SX, sin_a: ca.SX,
                   p: dict[str, ca.SX]) -> tuple[ca.SX, ca.SX]:
    """Aerodynamic force [N] and moment about the CG [N m] in body axes for dynamic pressure [Pa].

    The moment transfer is the published one (see :mod:`models.rcam.airframe` on the inverted x_cg
    effect): M_cg = M_ac + F_A x (r_cg - r_ac), both positions in F_m coordinates as they stand.
    """
    qS = q_bar * S
    fx_s, fz_s = -c.CD * qS, -c.CL * qS
    F = ca.vertcat(cos_a * fx_s - sin_a * fz_s, c.CY * qS, sin_a * fx_s + cos_a * fz_s)
    M_ac = ca.vertcat(c.Cl, c.Cm, c.Cn) * (qS * CBAR)
    r = ca.vertcat((p["x_cg"] - X_AC) * CBAR, 0.0, p["z_cg"] * CBAR)
    return F, M_ac + ca.cross(F, r)
