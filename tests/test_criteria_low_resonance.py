"""Margins of a loop whose lightly damped resonance sits below 1 rad/s (the frequency grid must find it)."""

import control
import numpy as np
import pytest

from criteria import linear as lin
from criteria.types import LinearLoop


@pytest.mark.parametrize("zeta", [0.005, 0.0005])
def test_lightly_damped_resonance_below_one_rad_per_second(zeta):
    # k / (s + 1) (s^2 + 2 zeta 0.4 s + 0.16) / (s + 0.2), |L| = 0.5 at the resonance (0.4 rad/s),
    # whose phase swing decides the gain margin
    den = list(np.polymul(np.polymul([1.0, 0.8 * zeta, 0.16], [1.0, 1.0]), [1.0, 0.2]))
    num = [0.5 * abs(np.polyval(den, 0.4j))]
    plant = control.ss(control.tf(num, den), inputs=["u"], outputs=["y"])
    loop = LinearLoop(plant, control.ss([], [], [], [[-1.0]], inputs=["y"], outputs=["u"]))
    gm, pm, *_ = control.stability_margins(control.tf(num, den))
    assert lin.eigenvalues(loop).real.max() < 0.0
    assert lin.gain_margin_db(loop, break_at="u") == pytest.approx(abs(20 * np.log10(gm)), abs=1e-6)
    if np.isfinite(pm):
        assert lin.phase_margin_deg(loop, break_at="u") == pytest.approx(abs(pm), abs=1e-6)
