"""``mops bench sim``'s vector-path figures: the comparison rule on constructed results (a tiny run's keys:
tests/test_sim_bench.py)."""

import numpy as np
import pytest

from models.bench_sim import MAX_DEV, _per_landing, deviation
from models.simulation import SimulationResult


def _result(h: np.ndarray, meas: np.ndarray) -> SimulationResult:
    return SimulationResult({"h": h, "meas_h": meas}, np.zeros((2, h.shape[0])))


def test_a_flipped_landing_is_counted_and_left_out_of_max_dev():
    """Landing 1's sensor reading jumps by one quantisation step (a flip) and its height then moves by 1e-3;
    landing 0 deviates by 1e-12 of the height's magnitude; landing 2 is bit for bit the same."""
    h = np.tile(np.linspace(100.0, 0.0, 50), (3, 1))
    meas = np.round(h, 1)
    h2, meas2 = h.copy(), meas.copy()
    h2[0] += 1e-10  # 1e-12 of 100 m
    meas2[1, 30:] += 0.1
    h2[1, 30:] += 1e-3
    td = {"x_td": np.array([500.0, 600.0, np.nan])}
    td2 = {"x_td": np.array([500.0 + 5e-10, 600.0, np.nan])}  # landing 2 failed on both sides
    chunks = [_per_landing(_result(h2[:2], meas2[:2]), _result(h[:2], meas[:2]), {"x_td": td2["x_td"][:2]},
                           {"x_td": td["x_td"][:2]}, ("meas_h",)),
              _per_landing(_result(h2[2:], meas2[2:]), _result(h[2:], meas[2:]), {"x_td": td2["x_td"][2:]},
                           {"x_td": td["x_td"][2:]}, ("meas_h",))]
    d = deviation(chunks, ("meas_h",))
    assert d["flipped"] == [1] and d["identical"] == 1
    assert d["by_signal"]["h"] == pytest.approx(1e-12, rel=1e-3)
    assert d["by_signal"]["td_x_td"] == pytest.approx(5e-10 / 600.0, rel=1e-3)
    assert d["max_dev"] <= MAX_DEV < d["max_dev_all"] == pytest.approx(1e-5, rel=1e-3)


def test_nan_on_one_side_only_is_an_infinite_deviation():
    h = np.ones((1, 5))
    got = _per_landing(_result(h, h), _result(h, h), {"x_td": np.array([np.nan])}, {"x_td": np.array([3.0])}, ())
    assert deviation([got], ())["max_dev"] == np.inf
