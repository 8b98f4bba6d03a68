"""MIMO loop gain cut at several points at once, against frequency-response products (no loop algebra)."""

import control
import numpy as np
import pytest

from criteria import linear as lin
from criteria.loops import loop_gain
from criteria.types import LinearLoop


def test_loop_gain_cut_at_both_actuators_is_minus_c_times_p():
    """Negative-feedback convention: cut at the controller outputs, L(jw) = -C(jw) P(jw) (2 x 2)."""
    plant = control.ss(control.tf([[[1.0], [0.5, 1.0]], [[0.3], [2.0]]],
                                  [[[1.0, 1.0], [1.0, 2.0, 2.0]], [[1.0, 3.0], [1.0, 1.0, 0.0]]]),
                       inputs=["u1", "u2"], outputs=["y1", "y2"])
    k_static = -np.array([[1.5, 0.2], [0.1, 0.8]])
    controller = control.ss([[-5.0]], [[1.0, 0.0]], [[0.0], [2.0]], k_static, inputs=["y1", "y2"],
                            outputs=["u1", "u2"])
    loop = LinearLoop(plant, controller)
    cut = loop_gain(loop, ["u1", "u2"])
    assert list(cut.input_labels) == list(cut.output_labels) == ["u1", "u2"]
    for w in (0.01, 0.7, 3.0, 40.0):
        expected = -controller(1j * w) @ plant(1j * w)
        np.testing.assert_allclose(cut(1j * w), expected, rtol=1e-10, atol=1e-12)
    # cut at the two sensors: L = -P C; one name gives the SISO loop named after it
    sensors = loop_gain(loop, ("y1", "y2"))
    np.testing.assert_allclose(sensors(2j), -plant(2j) @ controller(2j), rtol=1e-10, atol=1e-12)
    single = loop_gain(loop, "y2")
    assert list(single.input_labels) == list(single.output_labels) == ["y2"]


def test_a_loop_without_a_break_point_is_a_clear_error():
    plant = control.ss(control.tf([1.0], [1.0, 1.0]), inputs=["u"], outputs=["y"])
    loop = LinearLoop(plant, control.ss([], [], [], [[-1.0]], inputs=["y"], outputs=["u"]))
    with pytest.raises(ValueError, match=r"give break_at= \(an actuator or sensor name\) for a LinearLoop"):
        lin.gain_margin_db(loop)
