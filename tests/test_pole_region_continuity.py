"""The damping-weighted modulus (flutter OMEGA) is continuous where a pole crosses the damping line; the
hard selection it replaced as the default jumps there."""

from __future__ import annotations

import control
import numpy as np
import pytest

import criteria.linear as lin
from mops.core.scaling import Scaling

OMEGA_SCALING = Scaling(good_high=18.0, bad_high=22.0)  # setups/flutter_damping.yaml
MODULUS = 25.0  # [rad/s], beyond the bad value: the jump is large when it is counted


def _system(zeta: float) -> control.StateSpace:
    """A pole pair of modulus MODULUS and damping ``zeta``, beside a well-damped actuator pole pair."""
    pair = control.tf([MODULUS**2], [1.0, 2 * zeta * MODULUS, MODULUS**2])
    actuator = control.tf([75.0**2], [1.0, 2 * 0.7 * 75.0, 75.0**2])
    return control.ss(pair * actuator)


@pytest.mark.parametrize("line", [0.5, 0.3])
def test_the_weighted_modulus_does_not_jump_where_the_selection_does(line: float) -> None:
    below, above = _system(line - 1e-6), _system(line + 1e-6)
    old = [OMEGA_SCALING(lin.max_modulus_selected(s, max_damping=line)) for s in (below, above)]
    new = [OMEGA_SCALING(lin.max_modulus(s, max_damping=line)) for s in (below, above)]
    assert old[0] - old[1] > 1.0  # the hard selection: from the pole's scaled modulus to 0
    assert abs(new[0] - new[1]) < 0.01
    assert lin.max_modulus(below, max_damping=line) == pytest.approx(0.5 * MODULUS, rel=1e-4)  # mid-step


def test_the_weight_is_one_and_zero_outside_the_transition() -> None:
    assert lin.max_modulus(_system(0.44), max_damping=0.5) == pytest.approx(MODULUS, rel=1e-12)
    assert lin.max_modulus(_system(0.56), max_damping=0.5) == 0.0
    assert lin.max_modulus(_system(0.2)) == pytest.approx(75.0, rel=1e-12)  # no line: every pole counts
    zeta = np.linspace(0.4, 0.6, 201)
    w = lin.damping_weight(zeta, 0.5, 0.05)
    assert np.all(np.diff(w) <= 0.0) and w[0] == 1.0 and w[-1] == 0.0
    assert np.max(np.abs(np.diff(w))) < 1.5 * (zeta[1] - zeta[0]) / 0.1 + 1e-12  # slope at most 1.5 / (2 width)


def test_the_vectorised_form_agrees_with_the_criterion() -> None:
    systems = [_system(z) for z in (0.3, 0.48, 0.5, 0.52, 0.7)]
    poles = np.stack([np.linalg.eigvals(s.A) for s in systems])
    assert np.allclose(lin.poles_max_modulus(poles, 0.5), [lin.max_modulus(s, max_damping=0.5) for s in systems],
                       rtol=1e-12, atol=0.0)
    assert np.allclose(lin.poles_max_modulus_selected(poles, 0.5),
                       [lin.max_modulus_selected(s, max_damping=0.5) for s in systems], rtol=1e-12, atol=0.0)
