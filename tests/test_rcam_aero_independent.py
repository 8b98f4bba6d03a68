"""RCAM aerodynamics against an independent numpy transcription of rcam.md sec. 2 and sec. 6.

Covers the cubic lift branch above the 14.5 deg switch, every tolerance factor moved on its own
(so a factor on the wrong term is seen) and the ground-effect increments. Nothing of
``models.rcam`` is used for the expected values: the constants are typed in from rcam.md.
"""

from functools import lru_cache

import casadi as ca
import numpy as np
import pytest

from models.rcam.aerodynamics import AERO_PARAMETERS, coefficients, forces_moments

# rcam.md sec. 1 and 2, typed in
CBAR, S, ST, LT = 6.6, 260.0, 64.0, 24.8
X_AC = 0.12  # cbar
A0 = np.radians(-11.5)
LON = ("CL_wb", "CL_t", "CD", "Cm0", "Cm_alpha", "Cm_q", "Cm_dT")
LAT = ("CY_beta", "CY_dR", "Cl_beta", "Cl_p", "Cl_r", "Cl_dA", "Cl_dR", "Cn_beta", "Cn_p", "Cn_r", "Cn_dR")


def rcam_reference(alpha, beta, rates, va, surfaces, tol, h_agl=None, ge=None, x_cg=0.23, z_cg=0.10):
    """(CL, CD, CY, Cl, Cm, Cn), body force [N] and moment about the CG [N m] at unit dynamic pressure."""
    p, q, r = rates
    d_a, d_t, d_r = surfaces
    t = {n: 1.0 for n in LON + LAT} | tol
    if alpha <= np.radians(14.5):
        cl_wb = 5.5 * (alpha - A0)
    else:
        cl_wb = -768.5 * alpha**3 + 609.2 * alpha**2 - 155.2 * alpha + 15.212
    eps = 0.25 * (alpha - A0)
    alpha_t = alpha - eps + d_t + 1.3 * q * LT / va
    cl_t = 3.1 * (ST / S) * alpha_t
    cl = t["CL_wb"] * cl_wb + t["CL_t"] * cl_t
    cd = t["CD"] * (0.13 + 0.07 * (5.5 * alpha + 0.654) ** 2)
    cy = t["CY_beta"] * -1.6 * beta + t["CY_dR"] * 0.24 * d_r
    eta = np.array([t["Cl_beta"] * -1.4 * beta,
                    t["Cm0"] * -0.59 + t["Cm_alpha"] * -3.1 * (ST * LT / (S * CBAR)) * (alpha - eps),
                    t["Cn_beta"] * (1 - alpha * 180 / (15 * np.pi)) * beta])
    dcmdx = (CBAR / va) * np.array([[-11.0 * t["Cl_p"], 0.0, 5.0 * t["Cl_r"]],
                                    [0.0, -4.03 * ST * LT**2 / (S * CBAR**2) * t["Cm_q"], 0.0],
                                    [1.7 * t["Cn_p"], 0.0, -11.5 * t["Cn_r"]]])
    dcmdu = np.array([[-0.6 * t["Cl_dA"], 0.0, 0.22 * t["Cl_dR"]],
                      [0.0, -3.1 * ST * LT / (S * CBAR) * t["Cm_dT"], 0.0],
                      [0.0, 0.0, -0.63 * t["Cn_dR"]]])
    cm = eta + dcmdx @ np.array([p, q, r]) + dcmdu @ np.array([d_a, d_t, d_r])
    if h_agl is not None:  # rcam.md sec. 6: increments decaying as exp(-k h / b)
        hb = max(h_agl, 0.0) / ge["span"]
        cl += ge["dCL"] * np.exp(-ge["k_force"] * hb)
        cd += ge["dCD"] * np.exp(-ge["k_force"] * hb)
        cm[1] += ge["dCm"] * np.exp(-ge["k_moment"] * hb)
    f_s = S * np.array([-cd, cy, -cl])  # stability axes, Q = 1 Pa
    f_b = np.array([np.cos(alpha) * f_s[0] - np.sin(alpha) * f_s[2], f_s[1],
                    np.sin(alpha) * f_s[0] + np.cos(alpha) * f_s[2]])
    m_ac = cm * S * CBAR
    r_cg_minus_ac = np.array([(x_cg - X_AC) * CBAR, 0.0, z_cg * CBAR])  # F_m coordinates as they stand
    m_cg = m_ac + np.cross(f_b, r_cg_minus_ac)
    return np.array([cl, cd, cy, cm[0], cm[1], cm[2]]), f_b, m_cg


@lru_cache(maxsize=None)
def model_function(ground: bool) -> ca.Function:
    """The module's coefficients and forces as one CasADi Function (built on first use, not at import)."""
    alpha, beta, va, h = ca.SX.sym("alpha"), ca.SX.sym("beta"), ca.SX.sym("va"), ca.SX.sym("h")
    omega, surf = ca.SX.sym("omega", 3), ca.SX.sym("surf", 3)
    pv, pd = AERO_PARAMETERS.symbols()
    x_cg, z_cg = ca.SX.sym("x_cg"), ca.SX.sym("z_cg")
    p = {**pd, "x_cg": x_cg, "z_cg": z_cg}
    c = coefficients(alpha, beta, omega, va, surf, h if ground else None, p)
    f, m = forces_moments(c, 1.0, ca.cos(alpha), ca.sin(alpha), p)
    return ca.Function("aero", [alpha, beta, omega, va, surf, h, pv, x_cg, z_cg], [ca.vertcat(*c), f, m])


GE_NOMINAL = {"span": 44.84, "dCL": 0.12, "dCD": -0.025, "dCm": -0.05, "k_force": 8.0, "k_moment": 4.0}
# a state with every term non-zero: sideslip, all three rates and surfaces
STATE = dict(beta=np.radians(4.0), rates=(0.05, -0.03, 0.04), va=72.0, surfaces=np.radians([3.0, -8.0, 5.0]))


def _compare(alpha, tol=None, h=None, ge=None, x_cg=0.23, z_cg=0.10, state=STATE):
    tol = tol or {}
    ge_params = {f"ge_{k}" if k != "span" else k: v for k, v in (ge or GE_NOMINAL).items()}
    pv = AERO_PARAMETERS.vector({**{f"tol_{k}": v for k, v in tol.items()}, **ge_params})
    got = [np.array(v).ravel() for v in model_function(h is not None)(
        alpha, state["beta"], state["rates"], state["va"], state["surfaces"], 0.0 if h is None else h, pv, x_cg, z_cg)]
    exp = rcam_reference(alpha, state["beta"], state["rates"], state["va"], state["surfaces"], tol, h,
                         ge or GE_NOMINAL, x_cg, z_cg)
    for g, e, what in zip(got, exp, ("coefficients", "force", "moment")):
        np.testing.assert_allclose(g, e, rtol=1e-12, atol=1e-12 * np.max(np.abs(e)), err_msg=what)
    return exp


@pytest.mark.parametrize("alpha_deg", [-4.0, 5.9, 14.0, 14.5, 15.5, 18.0, 21.0])
def test_linear_and_cubic_lift_branches(alpha_deg):
    _compare(np.radians(alpha_deg))


def test_cubic_branch_values_from_the_published_polynomial():
    """rcam.md: the branches meet at 14.5 deg; the cubic peaks near CL_wb 2.75 at 18 deg."""
    state = dict(STATE, beta=0.0, rates=(0.0, 0.0, 0.0), surfaces=np.zeros(3))
    cl_wb = {}
    for a in (14.5, 17.0, 18.0, 19.0):
        alpha = np.radians(a)
        cl_tail = 3.1 * ST / S * (alpha - 0.25 * (alpha - A0))  # no tailplane deflection, no pitch rate
        cl_wb[a] = _compare(alpha, state=state)[0][0] - cl_tail
    assert cl_wb[14.5] == pytest.approx(5.5 * np.radians(26.0), abs=2e-3)  # continuous at the switch
    assert cl_wb[18.0] == pytest.approx(2.75, abs=0.02) and cl_wb[18.0] > max(cl_wb[17.0], cl_wb[19.0])


@pytest.mark.parametrize("name", LON + LAT)
@pytest.mark.parametrize("alpha_deg", [6.0, 16.0])
def test_each_tolerance_factor_on_its_own(name, alpha_deg):
    factor = 1.1 if name in LON else 1.3
    moved = _compare(np.radians(alpha_deg), {name: factor})
    nominal = rcam_reference(np.radians(alpha_deg), STATE["beta"], STATE["rates"], STATE["va"], STATE["surfaces"], {})
    assert not np.allclose(moved[0], nominal[0], rtol=1e-6, atol=0.0), "the factor must change a coefficient"


@pytest.mark.parametrize("h", [0.0, 5.0, 20.0, -1.0])
def test_ground_effect_increments(h):
    _compare(np.radians(6.0), h=h)
    _compare(np.radians(6.0), h=h, ge={"span": 40.0, "dCL": 0.15, "dCD": -0.02, "dCm": -0.06,
                                       "k_force": 6.0, "k_moment": 3.0})


@pytest.mark.parametrize("x_cg, z_cg", [(0.15, 0.0), (0.31, 0.21)])
def test_moment_transfer_to_the_cg(x_cg, z_cg):
    _compare(np.radians(8.0), x_cg=x_cg, z_cg=z_cg)


def test_tolerance_parameters_are_uncertain_within_the_thesis_ranges():
    """thesis Table 2.5: longitudinal factors within 10 %, lateral within 30 %, nominal 1, kind uncertain."""
    rows = {r["name"]: r for r in AERO_PARAMETERS.table()}
    for names, width in ((LON, 0.1), (LAT, 0.3)):
        for n in names:
            r = rows[f"tol_{n}"]
            assert (r["nominal"], r["kind"], r["unit"]) == (1.0, "uncertain", "1"), n
            assert (r["lower"], r["upper"]) == pytest.approx((1.0 - width, 1.0 + width), abs=1e-15), n
