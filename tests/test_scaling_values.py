"""Scaling of scalars and arrays: the DESIGN formula evaluated by hand, and the types handed back."""

import numpy as np
import pytest

from mops.core.scaling import Scaling, ScalingVector


def _design(x, good, bad, eps=0.05):
    """c^ = eps ln(1 + exp(z / eps)), z = (good - x) / (good - bad) for a low side (docs/architecture.md)."""
    z = (good - x) / (good - bad)
    return eps * np.log1p(np.exp(z / eps))


def test_scalar_in_float_out_array_in_array_out():
    s = Scaling(good_low=6.0, bad_low=4.0)
    one = s(3.0)
    assert type(one) is float and one == _design(3.0, 6.0, 4.0)
    assert type(s(np.float64(5.0))) is float and type(s(np.array(5.0))) is float
    many = s(np.array([3.0, 5.0, 7.0]))
    assert isinstance(many, np.ndarray) and many.shape == (3,)
    np.testing.assert_allclose(many, _design(np.array([3.0, 5.0, 7.0]), 6.0, 4.0), rtol=1e-12)
    grid = s(np.array([[3.0], [5.0]]))
    assert grid.shape == (2, 1)


def test_vector_matches_each_scaling_and_keeps_nan():
    scalings = [Scaling(good_low=6.0, bad_low=4.0), Scaling(good_high=5.0, bad_high=10.0, eps=0.1), Scaling()]
    vec = ScalingVector(scalings)
    x = np.array([3.0, 12.0, -7.5])
    np.testing.assert_allclose(vec(x), [_design(3.0, 6.0, 4.0), _design(-12.0, -5.0, -10.0, eps=0.1), -7.5],
                               rtol=1e-12)
    out = vec(np.array([np.nan, 5.0, np.nan]))
    assert np.isnan(out[0]) and np.isnan(out[2]) and out[1] == _design(-5.0, -5.0, -10.0, eps=0.1)


def test_good_and_bad_may_not_coincide():
    """good = bad would divide by zero in z: refused on either side (and the wrong order too)."""
    for kwargs in ({"good_low": 4.0, "bad_low": 4.0}, {"good_low": 4.0, "bad_low": 5.0}):
        with pytest.raises(ValueError, match="must be below good_low"):
            Scaling(**kwargs)
    for kwargs in ({"good_high": 4.0, "bad_high": 4.0}, {"good_high": 5.0, "bad_high": 4.0}):
        with pytest.raises(ValueError, match="must be below bad_high"):
            Scaling(**kwargs)
    with pytest.raises(ValueError, match="eps must be positive, got 0.0"):
        Scaling(good_low=6.0, bad_low=4.0, eps=0.0)
