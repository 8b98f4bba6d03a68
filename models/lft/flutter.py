"""The flutter section's closed loop as an LFT in its airspeed and fuel mass (:mod:`models.flutter`).

The section's equations are linear in the states; their matrices are polynomial in the equivalent
airspeed ``eas`` and rational in ``mass_factor`` (through the inverse of the 2x2 wing mass matrix), so
:func:`models.lft.graph.lft_of` gives the exact LFT. The wing-state feedback (gains ``gains``, in
``models.flutter.WING_STATES`` order, on the aileron command ``zeta_c``) closes the loop, as
``setups.flutter.closed_loop`` does at one case. The LFT covers every speed and fuel mass of the box,
not only the gridded cases.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np

from models.flutter import ACTUATORS, INPUTS, OUTPUTS, PARAMETERS, STATES, WING_STATES
from models.flutter.section import symbolic_model
from models.lft.graph import lft_of
from models.lft.scenario import UncertainClosedLoop

__all__ = ["section_loop"]


def section_loop(gains: Sequence[float], box: Mapping[str, tuple[float, float]], actuator: str = "robust_12hz",
                 **params: float) -> UncertainClosedLoop:
    """The closed loop x' = (A + b_zeta_c k C_wing) x over ``box`` (``eas`` [m/s EAS], ``mass_factor`` [-] or
    any other model parameter -> (low, high)), ``gains`` k [rad/m, rad/rad, rad s/m, rad s/rad]; ``params``
    override further parameters (SI)."""
    act = ACTUATORS[actuator]
    names = list(box)
    centre = np.array([0.5 * (lo + hi) for lo, hi in box.values()])
    half = np.array([0.5 * (hi - lo) for lo, hi in box.values()])
    fixed = {**act.overrides(), **params, **dict(zip(names, centre, strict=True))}
    p = ca.SX(ca.DM(PARAMETERS.vector(fixed)))
    delta = ca.SX.sym("delta", len(names))
    for k, n in enumerate(names):
        p[list(PARAMETERS.names).index(n)] = delta[k]
    x, u = ca.SX.sym("x", len(STATES)), ca.SX.sym("u", len(INPUTS))
    xdot, y = symbolic_model(act.kind)(x, u, p)
    zero = ca.DM.zeros(len(STATES) + len(INPUTS))
    A, B, C = (ca.substitute(ca.jacobian(e, v), ca.vertcat(x, u), zero)
               for e, v in ((xdot, x), (xdot, u), (y, x)))
    wing = [OUTPUTS.index(n) for n in WING_STATES]
    k = ca.DM(np.asarray(gains, dtype=float)).T
    closed = A + ca.mtimes(B[:, INPUTS.index("zeta_c")], ca.mtimes(k, C[wing, :]))
    lft = lft_of(ca.Function("section_closed_loop", [delta], [closed]).expand(), centre, half)
    order = np.argsort(lft.channels, kind="stable")
    sizes = tuple(lft.block_sizes(len(names)))
    return UncertainClosedLoop(lft.D, lft.C[:, order], lft.B[order], lft.A[np.ix_(order, order)], sizes,
                               tuple(names), tuple(STATES), dict(zip(names, map(float, centre), strict=True)),
                               dict(zip(names, map(float, half), strict=True)))
