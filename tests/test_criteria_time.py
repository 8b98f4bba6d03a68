"""Time-domain criteria against closed forms and dense numerical references."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from criteria import time as tm
from criteria.types import TimeResponse

T_CMD = 1.0


def second_order(tau: np.ndarray, zeta: float, wn: float) -> np.ndarray:
    """Unit step response of wn^2 / (s^2 + 2 zeta wn s + wn^2), zero for tau < 0 (closed form)."""
    tau = np.clip(tau, 0.0, None)
    wd = wn * np.sqrt(1.0 - zeta**2)
    return 1.0 - np.exp(-zeta * wn * tau) * (np.cos(wd * tau) + zeta / np.sqrt(1.0 - zeta**2) * np.sin(wd * tau))


def response(zeta: float, wn: float, *, n: int = 2000, t_end: float = 20.0, size: float = 1.0) -> TimeResponse:
    t = np.arange(n) * (t_end / n)  # fixed step; the command instant T_CMD is a sample
    return TimeResponse(t, {"y": size * second_order(t - T_CMD, zeta, wn)}, {"t_cmd": T_CMD, "command_y": size})


def crossing(f, level: float, t_lo: float, t_hi: float, n: int = 200_001) -> float:
    """First crossing of ``level`` by ``f`` in [t_lo, t_hi]: dense grid, then brentq."""
    t = np.linspace(t_lo, t_hi, n)
    k = int(np.argmax(f(t) >= level))
    return brentq(lambda s: f(s) - level, t[k - 1], t[k], xtol=1e-13)


CASES = [(0.2, 1.0), (0.5, 2.0), (0.7, 3.0), (0.35, 0.8)]


@pytest.mark.parametrize("zeta,wn", CASES)
def test_overshoot_matches_closed_form(zeta: float, wn: float) -> None:
    expected = np.exp(-zeta * np.pi / np.sqrt(1.0 - zeta**2))
    assert tm.overshoot(response(zeta, wn), "y") / 100.0 == pytest.approx(expected, abs=1e-6)


@pytest.mark.parametrize("zeta,wn", CASES)
def test_rise_and_peak_time_match_dense_reference(zeta: float, wn: float) -> None:
    f = lambda t: second_order(t - T_CMD, zeta, wn)  # noqa: E731
    ref = crossing(f, 0.9, T_CMD, 20.0) - crossing(f, 0.1, T_CMD, 20.0)
    resp = response(zeta, wn)
    assert tm.rise_time(resp, "y") == pytest.approx(ref, abs=1e-4)
    wd = wn * np.sqrt(1.0 - zeta**2)
    assert tm.peak_time(resp, "y") == pytest.approx(np.pi / wd, abs=1e-4)


def last_exit(f, y_end: float, band: float, t_lo: float, t_hi: float, n: int = 400_001) -> float:
    """Dense reference of the settling instant: last time |f - y_end| = band, refined by brentq."""
    t = np.linspace(t_lo, t_hi, n)
    e = f(t) - y_end
    k = np.nonzero(np.abs(e) > band)[0][-1]
    edge = band if e[k] > 0 else -band
    return brentq(lambda s: f(s) - y_end - edge, t[k], t[k + 1], xtol=1e-13)


@pytest.mark.parametrize("zeta,wn", CASES)
def test_settling_time_matches_dense_reference(zeta: float, wn: float) -> None:
    f = lambda t: second_order(t - T_CMD, zeta, wn)  # noqa: E731
    resp = response(zeta, wn)
    t_end = float(resp.t[-1])
    y_end = float(f(t_end))
    for threshold in (0.02, 0.05):
        ref = last_exit(f, y_end, threshold * y_end, T_CMD, t_end) - T_CMD
        assert tm.settling_time(resp, "y", threshold=threshold) == pytest.approx(ref, abs=1e-4)


def test_settling_time_peak_uses_peak_error_for_undershooting_response() -> None:
    # (1 - s) / (s + 1)^2 step: y = 1 - (1 + 2 tau) e^-tau, undershoot to 1 - 2 e^-0.5 at tau = 0.5
    f = lambda t: 1.0 - (1.0 + 2.0 * np.clip(t - T_CMD, 0, None)) * np.exp(-np.clip(t - T_CMD, 0, None))  # noqa: E731
    t = np.arange(2000) * 0.0125  # the command instant is a sample, as in a fixed-step simulation
    resp = TimeResponse(t, {"y": f(t)}, {"t_cmd": T_CMD})
    y_end = float(f(t[-1]))
    tt = np.linspace(T_CMD, t[-1], 400_001)
    peak_err = np.abs(f(tt) - y_end).max()
    ref_peak = last_exit(f, y_end, 0.02 * peak_err, T_CMD, t[-1]) - T_CMD
    ref_final = last_exit(f, y_end, 0.02 * abs(y_end - 0.0), T_CMD, t[-1]) - T_CMD
    assert peak_err > 1.1  # the undershoot makes the two definitions differ
    assert tm.settling_time_peak(resp, "y") == pytest.approx(ref_peak, abs=1e-4)
    assert tm.settling_time(resp, "y") == pytest.approx(ref_final, abs=1e-4)
    assert tm.settling_time_peak(resp, "y") < tm.settling_time(resp, "y")  # wider band, settles earlier
    assert tm.undershoot(resp, "y", command=1.0) == pytest.approx(100 * (2 * np.exp(-0.5) - 1), abs=1e-4)


def test_command_and_step_time_come_from_meta_or_arguments() -> None:
    resp = response(0.5, 2.0, size=0.2)
    bare = TimeResponse(resp.t, resp.signals, {})
    assert tm.rise_time(resp, "y") == pytest.approx(tm.rise_time(bare, "y", command=0.2, t_cmd=T_CMD), abs=1e-12)
    # a larger command than reached: overshoot measured against it
    assert tm.overshoot(resp, "y", command=0.4) == 0.0


def test_negative_commands_are_normalised() -> None:
    up, down = response(0.4, 1.5, size=2.0), response(0.4, 1.5, size=-2.0)
    for fn in (tm.rise_time, tm.overshoot, tm.settling_time, tm.peak_time):
        assert fn(down, "y") == pytest.approx(fn(up, "y"), abs=1e-12)


def test_never_responding_design_gets_documented_bad_values() -> None:
    t = np.linspace(0.0, 10.0, 500)
    resp = TimeResponse(t, {"y": np.zeros_like(t)}, {"t_cmd": 1.0, "command_y": 0.5})
    assert tm.rise_time(resp, "y") == pytest.approx(9.0)
    assert tm.overshoot(resp, "y") == 0.0
    assert tm.settling_time(resp, "y") == pytest.approx(9.0)
    assert tm.max_error_after(resp, "y", after=5.0) == pytest.approx(0.5)
    assert tm.steady_state_error(resp, "y") == pytest.approx(0.5)


def test_default_target_is_y0_plus_command_of_the_step() -> None:
    # y0 = y(1.5 s) = 1 (interpolated); command: the argument, meta, else y[-1] - y0 = 2.5
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    resp = TimeResponse(t, {"y": np.array([0.0, 0.0, 2.0, 3.0, 3.5])}, {"t_cmd": 1.5})
    assert tm.steady_state_error(resp, "y") == pytest.approx(0.0, abs=1e-15)  # target 3.5
    assert tm.max_error_after(resp, "y", after=2.5) == pytest.approx(1.0)  # |y(2.5) - 3.5|
    assert tm.max_error_after(resp, "y", after=2.5, command=1.0) == pytest.approx(1.5)  # target 2
    assert tm.steady_state_error(resp, "y", command=1.0, last=1.0) == pytest.approx(1.25)  # mean 3.25
    assert tm.steady_state_error(resp, "y", t_cmd=0.5) == pytest.approx(0.0, abs=1e-15)  # y0 0, command 3.5
    with_meta = TimeResponse(t, resp.signals, {"t_cmd": 1.5, "command_y": 0.5})
    assert tm.max_error_after(with_meta, "y", after=3.0) == pytest.approx(2.0)  # target 1.5
    with pytest.raises(ValueError, match="zero"):
        tm.steady_state_error(resp, "y", t_cmd=4.0)  # y0 = y[-1]: no command to derive


def test_diverging_design_is_finite_and_bad() -> None:
    t = np.linspace(0.0, 10.0, 1000)
    y = np.where(t > 1.0, np.exp(0.8 * (t - 1.0)) * np.sin(3 * (t - 1.0)), 0.0)
    resp = TimeResponse(t, {"y": y}, {"t_cmd": 1.0, "command_y": 1.0})
    values = [tm.rise_time(resp, "y"), tm.overshoot(resp, "y"), tm.settling_time(resp, "y"),
              tm.max_error_after(resp, "y", after=5.0)]
    assert np.all(np.isfinite(values))
    assert values[1] > 100.0 and values[2] > 8.0


def test_response_still_moving_at_the_end_settles_near_the_duration() -> None:
    t = np.linspace(0.0, 10.0, 1001)
    period = 2.0 * np.pi / 3.0
    y = np.where(t > 1.0, np.sin(3.0 * (t - 1.0)), 0.0)  # undamped: never settles
    resp = TimeResponse(t, {"y": y}, {"t_cmd": 1.0, "command_y": 1.0})
    for fn in (tm.settling_time, tm.settling_time_peak):
        assert 9.0 - period / 2.0 < fn(resp, "y") < 9.0  # the band is centred on the last sample


def test_peak_time_of_a_response_moving_the_wrong_way_is_zero() -> None:
    t = np.linspace(0.0, 10.0, 501)
    resp = TimeResponse(t, {"y": -np.clip(t - 1.0, 0.0, None)}, {"t_cmd": 1.0, "command_y": 1.0})
    assert tm.peak_time(resp, "y") == 0.0
    assert tm.overshoot(resp, "y") == 0.0


def test_non_finite_samples_raise() -> None:
    t = np.linspace(0.0, 1.0, 11)
    y = np.ones_like(t)
    y[5] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        tm.peak(TimeResponse(t, {"y": y}), "y")


def test_window_criteria_on_known_signals() -> None:
    t = np.linspace(0.0, 4.0 * np.pi, 4001)
    resp = TimeResponse(t, {"s": 2.0 * np.sin(t), "r": np.full_like(t, 0.5)})
    assert tm.mean_abs_error(resp, "s") == pytest.approx(4.0 / np.pi, rel=1e-6)
    assert tm.mean_abs_error(resp, "s", target="r", after=0.0, before=2 * np.pi) == pytest.approx(
        np.mean(np.abs(2 * np.sin(np.linspace(0, 2 * np.pi, 2_000_001)) - 0.5)), rel=1e-5)
    assert tm.window_mean(resp, "s", after=0.0, before=np.pi) == pytest.approx(4.0 / np.pi, rel=1e-6)
    # the maximum sits on the window bound, read from the linear interpolant (error <= dt^2 max|y''| / 8)
    assert tm.peak(resp, "s", after=2.0, before=3.0) == pytest.approx(2.0 * np.sin(2.0), abs=2.0 * (t[1] - t[0]) ** 2 / 8)
    assert tm.peak_abs(resp, "s", after=4.0, before=6.0) == pytest.approx(2.0, abs=1e-7)
    # the slope of the interpolant: a chord, within dt max|y''| of the derivative
    assert tm.max_rate_after(resp, "s", after=1.0, before=2.0) == pytest.approx(2.0 * np.cos(1.0), abs=2.0 * (t[1] - t[0]))
    assert tm.max_deviation(resp, "s", about=1.0) == pytest.approx(3.0, abs=1e-6)
    assert tm.max_deviation(resp, "s", about="mean", after=0.0, before=2 * np.pi) == pytest.approx(2.0, abs=1e-6)
    assert tm.max_error_after(resp, "s", after=np.pi, target="r") == pytest.approx(2.5, abs=1e-6)


def test_interpolated_window_bounds_and_crossings() -> None:
    t = np.array([0.0, 1.0, 2.0, 3.0])
    resp = TimeResponse(t, {"y": np.array([0.0, 0.0, 1.0, 1.0])}, {"t_cmd": 1.0, "command_y": 1.0})
    assert tm.rise_time(resp, "y") == pytest.approx(0.8)
    assert tm.window_mean(resp, "y", after=1.5, before=2.5) == pytest.approx((0.5 * 0.75 + 0.5 * 1.0) / 1.0)
    assert tm.max_rate_after(resp, "y", after=2.5) == 0.0


def test_coupling_is_peak_deviation_per_unit_command() -> None:
    t = np.linspace(0.0, 10.0, 1001)
    v = np.where(t > 1.0, 0.3 * np.sin(t - 1.0) * np.exp(-(t - 1.0) / 3), 0.0) + 70.0
    resp = TimeResponse(t, {"V": v}, {"t_cmd": 1.0, "command_gamma": 0.05})
    tt = np.linspace(1.0, 10.0, 1_000_001)
    ref = np.max(np.abs(0.3 * np.sin(tt - 1.0) * np.exp(-(tt - 1.0) / 3))) / 0.05
    assert tm.coupling(resp, "V", reference="gamma") == pytest.approx(ref, rel=1e-4)
    with pytest.raises(ValueError, match="command"):
        tm.coupling(resp, "V", reference="speed")


def test_declared_units() -> None:
    assert tm.rise_time.unit == "s" and tm.settling_time_peak.unit == "s"
    assert tm.overshoot.unit == "%" and tm.undershoot.unit == "%"
    for fn in (tm.peak, tm.peak_abs, tm.max_error_after, tm.max_rate_after, tm.coupling, tm.window_mean):
        assert getattr(fn, "unit", None) is None
