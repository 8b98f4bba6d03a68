"""Peaks at the ends of the window are the end samples (no refinement past the data)."""

import numpy as np
import pytest

from criteria import time as tm
from criteria.types import TimeResponse


@pytest.mark.parametrize("y, expected", [(lambda t: 2.0 - t, 2.0), (lambda t: 0.5 * t, 1.5), (lambda t: -(t - 1.3) ** 2, 0.0)])
def test_peak_at_the_first_last_and_an_inner_sample(y, expected):
    t = np.linspace(0.0, 3.0, 31)
    resp = TimeResponse(t, {"y": y(t)}, {})
    assert tm.peak(resp, "y") == pytest.approx(expected, abs=1e-12)
