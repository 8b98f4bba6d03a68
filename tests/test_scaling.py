import numpy as np
import pytest

from mops.core.scaling import Scaling


def test_gain_margin_example():
    s = Scaling(good_low=6.0, bad_low=4.0)
    assert abs(s(3.0) - 1.5) < 1e-3
    assert abs(s(4.0) - 1.0) < 1e-3          # the bad value scales to 1
    assert s(6.0) == pytest.approx(0.05 * np.log(2.0))  # softplus at the corner: eps ln 2
    assert s(10.0) < 1e-10                   # near zero well on the good side


def test_high_side_and_both_sides():
    s = Scaling(good_high=5.0, bad_high=10.0)
    assert s(10.0) == pytest.approx(1.0, abs=1e-3)
    assert s(15.0) == pytest.approx(2.0, abs=1e-3)
    both = Scaling(good_low=1.0, bad_low=0.0, good_high=3.0, bad_high=4.0)
    assert both(-1.0) == pytest.approx(2.0, abs=1e-3)
    assert both(5.0) == pytest.approx(2.0, abs=1e-3)
    assert both(2.0) < 1e-6
    # the two sides are summed
    assert both(2.0) == pytest.approx(Scaling(1.0, 0.0)(2.0) + Scaling(None, None, 3.0, 4.0)(2.0))


@pytest.mark.parametrize("s", [Scaling(good_low=6.0, bad_low=4.0), Scaling(good_high=5.0, bad_high=10.0),
                               Scaling(good_low=6.0, bad_low=4.0, eps=0.2)])
def test_continuous_derivative(s):
    x = np.linspace(-5, 20, 20001)
    c = np.array([s(v) for v in x])
    d = np.gradient(c, x)
    assert np.all(np.isfinite(d))
    assert np.max(np.abs(np.diff(d))) < 0.02  # no jump in the derivative anywhere (corner included)
    # the slope tends to the linear pieces' slopes far from the corner
    good = s.good_low if s.good_low is not None else s.good_high
    bad = s.bad_low if s.bad_low is not None else s.bad_high
    slope = 1.0 / (bad - good)
    far = good + 8 * (bad - good)
    assert np.interp(far, x, d) == pytest.approx(slope, rel=1e-3)


def test_validation():
    with pytest.raises(ValueError, match="bad_low"):
        Scaling(good_low=4.0, bad_low=6.0)
    with pytest.raises(ValueError, match="good_high"):
        Scaling(good_high=10.0, bad_high=5.0)
    with pytest.raises(ValueError, match="together"):
        Scaling(good_low=1.0)
    assert Scaling()(3.25) == 3.25
