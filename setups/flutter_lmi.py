"""LMI regional pole placement for the flutter family: the comparison design (docs/flutter.md).

Static state feedback u = K x with K restricted to the four wing states, one common Lyapunov matrix
for all model cases (Chilali & Gahinet, "H-infinity design with pole placement constraints: an LMI
approach", IEEE TAC 41(3), 1996): with M_i = A_i P + B_i Y,

* alpha-stability (Re <= -sigma):  M_i + M_i' + 2 sigma P < 0;
* damping sector (zeta >= zeta_min, theta = acos zeta_min):
  [[sin(theta) (M_i + M_i'), cos(theta) (M_i - M_i')], [cos(theta) (M_i' - M_i), sin(theta) (M_i + M_i')]] < 0;
* P = blkdiag(P_wing, P_actuator) > I and Y = [Y_wing, 0], so K = Y P^-1 = [Y_wing P_wing^-1, 0]
  (the 7-state plant), or the paper's simplified design model (eq. 16: ideal actuator) with a full
  4x4 P, whose gains are then verified on the 7-state plant.

The circle |s| <= omega_max is not imposed: as an LMI region it would hold every pole, and the
12 Hz actuator poles lie near 75 to 100 rad/s. Solved with cvxpy and CLARABEL (SCS is unreliable
here, docs/stack.md); the closed-loop poles are then verified by the caller.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import control
import cvxpy as cp
import numpy as np
import scipy.linalg

from models.flutter import INPUTS, STATES, WING_STATES

__all__ = ["LmiDesign", "regional_pole_placement"]

_WING = [STATES.index(n) for n in WING_STATES]
_ACT = [i for i in range(len(STATES)) if i not in _WING]
_ORDER = _WING + _ACT
_MARGIN = 1e-6  # strictness of the matrix inequalities


@dataclass(frozen=True)
class LmiDesign:
    """Result: ``gains`` on (h, theta, h_dot, theta_dot) [SI] or None, solver ``status``, ``seconds``."""

    gains: np.ndarray | None
    status: str
    seconds: float


def _vertices(systems: Sequence[control.StateSpace], plant: str) -> tuple[list, list, np.ndarray]:
    """Balanced (A, b) per system, in the order wing states then actuator states, and the scale D."""
    iu = INPUTS.index("zeta_c")
    if plant == "full":
        pairs = [(s.A[np.ix_(_ORDER, _ORDER)], s.B[_ORDER, iu]) for s in systems]
    elif plant == "simplified":  # paper eq. 16: ideal actuator zeta = zeta_c, no inertia coupling
        z = STATES.index("zeta")
        pairs = [(s.A[np.ix_(_WING, _WING)], s.A[_WING, z]) for s in systems]
    else:
        raise ValueError(f"plant must be 'full' or 'simplified', got {plant!r}")
    # one diagonal similarity (balancing of a mid-range plant) conditions all vertices alike; it is
    # diagonal, so the block structure of P and Y is preserved: x = D x~, K = K~ D^-1
    _, (scale, _) = scipy.linalg.matrix_balance(pairs[len(pairs) // 2][0], permute=False, separate=True)
    return ([a * scale[None, :] / scale[:, None] for a, _ in pairs], [b / scale for _, b in pairs], scale)


def regional_pole_placement(systems: Sequence[control.StateSpace], *, plant: str = "full",
                            sigma_max: float = -1.13, zeta_min: float = 0.10,
                            gain_bound: float | None = None) -> LmiDesign:
    """Common-Lyapunov state feedback on the wing states placing every system's poles in the region.

    ``plant="full"``: the 7-state plants with P = blkdiag(P_wing, P_actuator), Y = [Y_wing, 0].
    ``plant="simplified"``: the paper's design model (eq. 16), the 4 wing states with the aileron
    as the input and a full P; verify the gains on the full plant. ``sigma_max`` [rad/s] (negative)
    and ``zeta_min`` [-] define the region; the objective is min ||Y_wing||_2 (sane gains), and
    ``gain_bound`` optionally caps it (in balanced coordinates, where P > I makes it bound K).
    """
    start = time.perf_counter()
    a_list, b_list, scale = _vertices(systems, plant)
    nw = len(_WING)
    n = a_list[0].shape[0]
    na = n - nw
    pw, yw = cp.Variable((nw, nw), symmetric=True), cp.Variable((1, nw))
    cons = [pw >> np.eye(nw)]
    if na:
        pa = cp.Variable((na, na), symmetric=True)
        cons.append(pa >> np.eye(na))
        p = cp.bmat([[pw, np.zeros((nw, na))], [np.zeros((na, nw)), pa]])
        y = cp.hstack([yw, np.zeros((1, na))])
    else:
        p, y = pw, yw
    s_t, c_t = np.sqrt(1.0 - zeta_min**2), zeta_min  # sin and cos of the sector half-angle
    for a, b in zip(a_list, b_list):
        m = a @ p + b.reshape(-1, 1) @ y
        cons.append(m + m.T - 2 * sigma_max * p << -_MARGIN * np.eye(n))
        cons.append(cp.bmat([[s_t * (m + m.T), c_t * (m - m.T)],
                             [c_t * (m.T - m), s_t * (m + m.T)]]) << -_MARGIN * np.eye(2 * n))
    if gain_bound is not None:
        cons.append(cp.norm(yw, 2) <= gain_bound)
    prob = cp.Problem(cp.Minimize(cp.norm(yw, 2)), cons)
    try:
        with warnings.catch_warnings():  # "may be inaccurate": the status below says so
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        return LmiDesign(None, f"solver error: {exc}", time.perf_counter() - start)
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return LmiDesign(None, str(prob.status), time.perf_counter() - start)
    k_balanced = np.linalg.solve(pw.value.T, yw.value.ravel())  # Y_w P_w^-1 (P_w symmetric)
    return LmiDesign(k_balanced / scale[:nw], str(prob.status), time.perf_counter() - start)
