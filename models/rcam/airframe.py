"""RCAM airframe data: published constants (docs/models/rcam.md sec. 1 and 3) and the airframe parameters.

Frames. The published data give positions in the aircraft frame F_m (x aft, y right, z up). The
body frame F_b has its origin at the CG, x forward, y right, z down; a point r_m of F_m sits at
``(x_cg - x_m, y_m - y_cg, z_cg - z_m)`` in F_b (the engine arm of docs/models/rcam.md sec. 3). The CG is given
in fractions of the mean chord (``x_cg``, ``z_cg``), as published.

Published values stay module constants (they define the RCAM); the project extensions of docs/models/rcam.md
sec. 6 and everything a model case varies are :class:`~models.parameters.Parameter` entries.

**The published model inverts the effect of x_cg.** The moment transfer
``M_cg = M_ac + F_A x (r_cg - r_ac)`` with F_m coordinates inserted as they stand (docs/models/rcam.md sec. 2,
needed for the published trim) makes the static margin grow with x_cg (about 0.40, 0.48 and
0.57 cbar at x_cg = 0.15, 0.23 and 0.31): x_cg = 0.31 is the most nose-heavy case (least flare
authority) and x_cg = 0.15 the least stable one, the reverse of a real aircraft.
"""

from __future__ import annotations

import casadi as ca

from models.parameters import Parameter, ParameterSet

__all__ = [
    "G", "CBAR", "S", "S_T", "L_T", "X_AC", "M_REF", "ENGINE_Y", "ENGINE_X", "ENGINE_Z",
    "INERTIA_PER_MASS", "AIRFRAME_PARAMETERS", "body_point", "inertia",
]

# docs/models/rcam.md sec. 1 (GARTEUR RCAM, TP-088-3, as published by C. Lum)
G = 9.81  # m/s^2, gravity of the RCAM dynamics
CBAR = 6.6  # m, mean aerodynamic chord
S = 260.0  # m^2, wing area
S_T = 64.0  # m^2, tailplane area
L_T = 24.8  # m, tail arm
X_AC = 0.12  # fraction of CBAR, wing-body aerodynamic centre in F_m (y = z = 0)
ENGINE_X, ENGINE_Y, ENGINE_Z = 0.0, 7.94, -1.9  # m in F_m; engine 1 at -ENGINE_Y, engine 2 at +ENGINE_Y
M_REF = 120_000.0  # kg, thrust reference mass: F_i = dth_i M_REF G (docs/models/rcam.md sec. 3)
INERTIA_PER_MASS = (40.07, 64.0, 99.92, 2.0923)  # m^2: Ixx/m, Iyy/m, Izz/m, Ixz/m (docs/models/rcam.md sec. 1)

_SIX = "assumption: docs/models/rcam.md sec. 6"
_TOL_I = "assumption: inertia tolerance, range as the thesis's longitudinal 10 % (Table 2.5)"


def _point(name: str, xyz: tuple[float, float, float], what: str) -> list[Parameter]:
    return [Parameter(f"{name}_{c}", v, "m", "known", _SIX, v - 20.0, v + 20.0, f"{what}, F_m {c}")
            for c, v in zip("xyz", xyz)]


AIRFRAME_PARAMETERS = ParameterSet([
    Parameter("mass", 120_000.0, "kg", "known", "docs/models/rcam.md sec. 1; range sec. 6", 100_000.0, 150_000.0,
              "aircraft mass (inertia scales with it, thrust does not)"),
    Parameter("x_cg", 0.23, "cbar", "known", "docs/models/rcam.md sec. 1; range sec. 6", 0.15, 0.31,
              "CG in F_m x (aft), fraction of cbar; see the inverted x_cg effect in the module doc"),
    Parameter("z_cg", 0.10, "cbar", "known", "docs/models/rcam.md sec. 1; range sec. 6", 0.0, 0.21,
              "CG in F_m z (up), fraction of cbar"),
    Parameter("tol_Ixx", 1.0, "1", "uncertain", _TOL_I, 0.9, 1.1, "factor on Ixx"),
    Parameter("tol_Iyy", 1.0, "1", "uncertain", _TOL_I, 0.9, 1.1, "factor on Iyy"),
    Parameter("tol_Izz", 1.0, "1", "uncertain", _TOL_I, 0.9, 1.1, "factor on Izz"),
    Parameter("tol_Ixz", 1.0, "1", "uncertain", _TOL_I, 0.7, 1.3, "factor on Ixz"),
    *_point("gear", (4.018, 0.0, -4.34), "main-gear contact point (2.5 m aft, 5.0 m below the nominal CG)"),
    *_point("ils", (-13.482, 0.0, -1.34), "ILS antenna (15 m ahead, 2 m below the nominal CG)"),
    *_point("ra", (-13.482, 0.0, -1.34), "radio-altimeter antenna (15 m ahead, 2 m below the nominal CG)"),
])


def body_point(p: dict[str, ca.SX], x_m: ca.SX, y_m: ca.SX, z_m: ca.SX) -> ca.SX:
    """Body-axes position [m] relative to the CG of the F_m point (x_m, y_m, z_m) [m]."""
    return ca.vertcat(p["x_cg"] * CBAR - x_m, y_m, p["z_cg"] * CBAR - z_m)


def inertia(p: dict[str, ca.SX]) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """Ixx, Iyy, Izz, Ixz [kg m^2] of I_b = m [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]] / m."""
    ixx, iyy, izz, ixz = INERTIA_PER_MASS
    m = p["mass"]
    return (m * ixx * p["tol_Ixx"], m * iyy * p["tol_Iyy"], m * izz * p["tol_Izz"], m * ixz * p["tol_Ixz"])
