"""Time-domain criteria on a :class:`~criteria.types.TimeResponse` (thesis Table 5.1, Sec. 6.4).

Conventions shared by every function here:

* Times ``t`` [s] are strictly increasing; window bounds ``after`` / ``before`` and ``t_cmd`` are
  absolute times [s]; returned *times* (rise, settling, peak time) are durations [s] counted from
  the command time ``t_cmd``.
* The signal is read as its linear interpolant between samples: crossings of levels and window
  bounds are interpolated, integrals are exact for the interpolant. Peaks (overshoot, undershoot,
  peak time, peak, peak_abs) are refined by the cubic through four samples around the sampled
  extremum; the error and deviation maxima (max_error_after, max_deviation, coupling) and
  max_rate_after are the largest over the samples and interpolated window bounds.
* Step responses: ``t_cmd`` defaults to ``resp.meta["t_cmd"]``, else ``t[0]``; the *command* (the
  size of the reference step, signed, in the signal's unit) defaults to
  ``resp.meta["command_<signal>"]``, else the change of the signal from ``t_cmd`` to the last
  sample (python-control ``step_info`` behaviour). ``y0`` is the signal at ``t_cmd``; the
  normalised response is ``(y - y0) / command`` (1 = command reached). Set-ups should give the
  command: the fallback cannot tell a design that never moves (it raises ``ValueError``, a zero
  command) and measures overshoot against where the response ended, not where it was sent.
* Signals must be finite: a NaN or inf sample means the analysis failed and raises ``ValueError``
  (the engine records a failure). Designs that are merely bad (never reaching the command,
  oscillating, diverging within finite numbers) give the finite bad values documented per function.
"""

from __future__ import annotations

import numpy as np

from ._declare import unit
from .types import TimeResponse

__all__ = [
    "rise_time",
    "overshoot",
    "undershoot",
    "settling_time",
    "settling_time_peak",
    "peak_time",
    "max_error_after",
    "steady_state_error",
    "coupling",
    "peak",
    "peak_abs",
    "max_deviation",
    "max_rate_after",
    "mean_abs_error",
    "window_mean",
]


# ---------------------------------------------------------------------------------------------
# sample access and interpolation helpers


def _samples(resp: TimeResponse, signal: str) -> tuple[np.ndarray, np.ndarray]:
    """Time [s] and samples of ``signal`` as float arrays; raises on shape or finiteness faults."""
    t = np.asarray(resp.t, dtype=float)
    y = np.asarray(resp[signal], dtype=float)
    if y.shape != t.shape or t.ndim != 1 or t.size < 2:
        raise ValueError(f"signal {signal!r} has shape {y.shape}, time has {t.shape}; need equal 1-D, >= 2")
    if not np.isfinite(y).all():
        raise ValueError(f"signal {signal!r} has non-finite samples: the analysis failed")
    return t, y


def _value_at(t: np.ndarray, y: np.ndarray, when: float) -> float:
    """Linear interpolant of ``y`` at time ``when`` (held constant outside the samples)."""
    return float(np.interp(when, t, y))


def _window(t: np.ndarray, y: np.ndarray, after: float | None, before: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Samples with ``after <= t <= before``, with the interpolated values at the bounds added."""
    lo = t[0] if after is None else max(float(after), t[0])
    hi = t[-1] if before is None else min(float(before), t[-1])
    if not lo < hi:
        raise ValueError(f"empty time window [{lo}, {hi}] s for a response over [{t[0]}, {t[-1]}] s")
    i = int(np.searchsorted(t, lo, side="left"))
    j = int(np.searchsorted(t, hi, side="right"))
    tw, yw = t[i:j], y[i:j]
    if tw[0] > lo:
        tw, yw = np.r_[lo, tw], np.r_[_value_at(t, y, lo), yw]
    if tw[-1] < hi:
        tw, yw = np.r_[tw, hi], np.r_[yw, _value_at(t, y, hi)]
    return tw, yw


def _time_mean(t: np.ndarray, y: np.ndarray) -> float:
    """Time mean of the linear interpolant of ``y`` over ``t[0]`` to ``t[-1]`` [unit of ``y``] (trapezoidal)."""
    return float(np.trapezoid(y, t) / (t[-1] - t[0]))


def _refined_max(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Time [s] and value of the maximum of ``y``, refined by the cubic through the sampled maximum,
    its larger neighbour and one sample beyond each (a parabola near the ends of the samples)."""
    k = int(np.argmax(y))
    n = y.size
    if k == 0 or k == n - 1:
        return float(t[k]), float(y[k])
    lo = k - 1 if y[k - 1] >= y[k + 1] else k  # the peak lies in [t[lo], t[lo + 1]]
    idx = np.arange(lo - 1, lo + 3) if lo >= 1 and lo + 2 <= n - 1 else np.arange(k - 1, k + 2)
    x = t[idx] - t[k]
    coef = np.linalg.solve(np.vander(x, increasing=True), y[idx])  # c0 + c1 x + c2 x^2 (+ c3 x^3)
    c1, c2 = coef[1], coef[2]
    c3 = coef[3] if coef.size == 4 else 0.0
    # stationary points: 3 c3 x^2 + 2 c2 x + c1 = 0; keep the maximum inside the bracketing interval
    if c3 != 0.0:
        disc = c2 * c2 - 3.0 * c1 * c3
        roots = [] if disc < 0.0 else [(-c2 + sgn * np.sqrt(disc)) / (3.0 * c3) for sgn in (1.0, -1.0)]
    else:
        roots = [-c1 / (2.0 * c2)] if c2 != 0.0 else []
    a, b = t[k - 1] - t[k], t[k + 1] - t[k]
    best_x, best_y = 0.0, float(y[k])
    for xr in roots:
        if a <= xr <= b:
            value = float(coef[0] + c1 * xr + c2 * xr * xr + c3 * xr**3)
            if value > best_y:
                best_x, best_y = float(xr), value
    return float(t[k] + best_x), best_y


def _first_crossing(t: np.ndarray, yn: np.ndarray, level: float) -> float | None:
    """First time [s] at which ``yn`` reaches ``level`` from below (interpolated), or None."""
    above = yn >= level
    k = int(np.argmax(above))
    if not above[k]:
        return None
    if k == 0:
        return float(t[0])
    frac = (level - yn[k - 1]) / (yn[k] - yn[k - 1])
    return float(t[k - 1] + frac * (t[k] - t[k - 1]))


def _abs_integral(t: np.ndarray, e: np.ndarray) -> float:
    """Exact integral of |e| over the linear interpolant of the samples ``e`` [unit s]."""
    a, b = e[:-1], e[1:]
    s = np.abs(a) + np.abs(b)
    mixed = a * b < 0.0
    # on a segment whose ends differ in sign the interpolant's |e| integrates to (a^2 + b^2) / (2 s) dt
    mean = np.where(mixed, np.divide(a * a + b * b, s, out=np.zeros_like(s), where=mixed), s) * 0.5
    return float(np.dot(mean, np.diff(t)))


# ---------------------------------------------------------------------------------------------
# step-response set-up


def _step_start(resp: TimeResponse, signal: str, t: np.ndarray, y: np.ndarray, command: float | None,
                t_cmd: float | None) -> tuple[float, float, float]:
    """Command time [s], ``y0`` and the non-zero command [signal unit] of the step in samples ``t, y``
    of ``signal`` (defaults in the module doc)."""
    start = float(t_cmd if t_cmd is not None else resp.meta.get("t_cmd", t[0]))
    y0 = _value_at(t, y, start)
    size = float(command if command is not None else resp.meta.get(f"command_{signal}", y[-1] - y0))
    if size == 0.0:
        raise ValueError(f"command of {signal!r} is zero: give command= or meta['command_{signal}']")
    return start, y0, size


class _Step:
    """The part of a step response from ``t_cmd`` on, normalised by the command (see module doc)."""

    __slots__ = ("t", "y", "yn", "t_cmd", "y0", "command", "duration")

    def __init__(self, resp: TimeResponse, signal: str, command: float | None, t_cmd: float | None):
        t, y = _samples(resp, signal)
        self.t_cmd, self.y0, self.command = _step_start(resp, signal, t, y, command, t_cmd)
        self.t, self.y = _window(t, y, self.t_cmd, None)
        self.yn = (self.y - self.y0) / self.command
        self.duration = float(t[-1] - self.t_cmd)


def _command_of(resp: TimeResponse, name: str, command: float | None) -> float:
    """Command size of channel ``name``: the argument, else ``resp.meta['command_<name>']``."""
    value = command if command is not None else resp.meta.get(f"command_{name}")
    if value is None or float(value) == 0.0:
        raise ValueError(f"no non-zero command for {name!r}: give command= or meta['command_{name}']")
    return float(value)


def _target(resp: TimeResponse, signal: str, t: np.ndarray, y: np.ndarray, target: float | str | None,
            command: float | None, t_cmd: float | None) -> float | np.ndarray:
    """Target value for samples ``t, y`` of ``signal``: a number, a reference signal's samples, or
    ``y0 + command`` of the step."""
    if target is None:
        _, y0, size = _step_start(resp, signal, t, y, command, t_cmd)
        return y0 + size
    if isinstance(target, str):
        return _samples(resp, target)[1]
    return float(target)


# ---------------------------------------------------------------------------------------------
# step-response criteria


@unit("s")
def rise_time(resp: TimeResponse, signal: str, *, command: float | None = None, t_cmd: float | None = None,
              low: float = 0.1, high: float = 0.9) -> float:
    """Rise time [s]: from the first reach of ``low`` to the first reach of ``high`` of the command.

    Thesis THrt, phrt, psrt, psdd, GArt, VArt, GSrt ("between 10 % and 90 % of command").
    Never reaching ``high`` (no response, too slow, wrong sign): the duration ``t[-1] - t_cmd``,
    longer than any rise time the response could show.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    command : float, optional
        Size of the commanded step, signed, in the signal's unit; default ``resp.meta["command_<signal>"]``,
        else the signal's change from ``t_cmd`` to the end (module doc).
    t_cmd : float, optional
        Time of the command step [s]; default ``resp.meta["t_cmd"]``, else ``t[0]``.
    low, high : float, default 0.1 and 0.9
        The levels, as fractions of the command [-].

    Returns
    -------
    float
        Rise time [s].
    """
    step = _Step(resp, signal, command, t_cmd)
    t_low = _first_crossing(step.t, step.yn, low)
    t_high = _first_crossing(step.t, step.yn, high)
    if t_low is None or t_high is None:
        return step.duration
    return t_high - t_low


@unit("%")
def overshoot(resp: TimeResponse, signal: str, *, command: float | None = None,
              t_cmd: float | None = None) -> float:
    """Overshoot [%]: how far the response's peak passes the command, 100 (max yn - 1), at least 0.

    Thesis THos, phos, psos, GAos, VAos, GSos. Never reaching the command: 0; an oscillating or
    diverging design: its largest excursion from the data (finite).

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    command : float, optional
        Size of the commanded step, signed, in the signal's unit; default ``resp.meta["command_<signal>"]``,
        else the signal's change from ``t_cmd`` to the end (module doc).
    t_cmd : float, optional
        Time of the command step [s]; default ``resp.meta["t_cmd"]``, else ``t[0]``.

    Returns
    -------
    float
        Overshoot [%], at least 0.
    """
    step = _Step(resp, signal, command, t_cmd)
    return 100.0 * max(0.0, _refined_max(step.t, step.yn)[1] - 1.0)


@unit("%")
def undershoot(resp: TimeResponse, signal: str, *, command: float | None = None,
               t_cmd: float | None = None) -> float:
    """Undershoot [%]: largest excursion against the command direction, 100 max(-yn), at least 0.

    For non-minimum-phase responses (e.g. altitude after an elevator step), in the spirit of the
    thesis's THgrad (no nose drop). No response: 0.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    command : float, optional
        Size of the commanded step, signed, in the signal's unit; default ``resp.meta["command_<signal>"]``,
        else the signal's change from ``t_cmd`` to the end (module doc).
    t_cmd : float, optional
        Time of the command step [s]; default ``resp.meta["t_cmd"]``, else ``t[0]``.

    Returns
    -------
    float
        Undershoot [%], at least 0.
    """
    step = _Step(resp, signal, command, t_cmd)
    return 100.0 * max(0.0, _refined_max(step.t, -step.yn)[1])


@unit("s")
def peak_time(resp: TimeResponse, signal: str, *, command: float | None = None,
              t_cmd: float | None = None) -> float:
    """Peak time [s]: from ``t_cmd`` to the largest excursion in the command direction (MATLAB PeakTime).

    A response that still rises at the end (never peaks): the duration ``t[-1] - t_cmd``; one that
    never moves in the command direction: 0.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    command : float, optional
        Size of the commanded step, signed, in the signal's unit; default ``resp.meta["command_<signal>"]``,
        else the signal's change from ``t_cmd`` to the end (module doc).
    t_cmd : float, optional
        Time of the command step [s]; default ``resp.meta["t_cmd"]``, else ``t[0]``.

    Returns
    -------
    float
        Peak time [s] after ``t_cmd``.
    """
    step = _Step(resp, signal, command, t_cmd)
    return _refined_max(step.t, step.yn)[0] - step.t_cmd


def _settling(step: _Step, band: float) -> float:
    """Time [s] from ``t_cmd`` after which ``|y - y[-1]| <= band`` holds to the end."""
    if band <= 0.0:
        return step.duration
    e = step.y - step.y[-1]
    out = np.abs(e) > band
    if not out.any():
        return 0.0
    k = out.size - 1 - int(np.argmax(out[::-1]))  # last sample outside the band (never the last one)
    edge = band if e[k] > 0.0 else -band
    frac = (edge - e[k]) / (e[k + 1] - e[k])
    return float(step.t[k] + frac * (step.t[k + 1] - step.t[k]) - step.t_cmd)


@unit("s")
def settling_time(resp: TimeResponse, signal: str, *, threshold: float = 0.02,
                  t_cmd: float | None = None) -> float:
    """Settling time [s], band relative to the final value: ``|y - y_end| <= threshold |y_end - y0|``.

    ``y_end`` is the last sample (python-control ``step_info`` convention). Thesis GAst, VAst, GSst
    where a settling *time* is wanted. No net response (``y_end == y0``): the duration
    ``t[-1] - t_cmd``. As the band is centred on the last sample, the response always ends inside
    it: one still moving at the end (slow, oscillating, diverging) settles only near its last
    samples, a value close to the duration, never above it.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    threshold : float, default 0.02
        Half-width of the settling band as a fraction [-].
    t_cmd : float, optional
        Time of the command step [s]; default ``resp.meta["t_cmd"]``, else ``t[0]``.

    Returns
    -------
    float
        Settling time [s] after ``t_cmd``.
    """
    step = _Step(resp, signal, 1.0, t_cmd)
    return _settling(step, threshold * abs(step.y[-1] - step.y0))


@unit("s")
def settling_time_peak(resp: TimeResponse, signal: str, *, threshold: float = 0.02,
                       t_cmd: float | None = None) -> float:
    """Settling time [s], MATLAB ``stepinfo`` style: band ``threshold * max |y - y_end|`` after ``t_cmd``.

    Differs from :func:`settling_time` when the response undershoots (the peak error exceeds the step
    size). A response that never moves: the duration ``t[-1] - t_cmd``; one still moving at the end:
    close to the duration (the band is centred on the last sample, as in :func:`settling_time`).

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    threshold : float, default 0.02
        Half-width of the settling band as a fraction [-].
    t_cmd : float, optional
        Time of the command step [s]; default ``resp.meta["t_cmd"]``, else ``t[0]``.

    Returns
    -------
    float
        Settling time [s] after ``t_cmd``.
    """
    step = _Step(resp, signal, 1.0, t_cmd)
    return _settling(step, threshold * float(np.max(np.abs(step.y - step.y[-1]))))


def max_error_after(resp: TimeResponse, signal: str, *, after: float, target: float | str | None = None,
                    command: float | None = None, t_cmd: float | None = None) -> float:
    """Largest |signal - target| for ``t >= after`` [signal unit] (thesis phst, phds, psst, GAst).

    ``target``: a number, the name of a reference signal, or None for ``y0 + command`` of the step
    (see module doc). A design that never follows: its (finite) error from the data.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    after : float
        Start of the window [s, absolute time].
    target : float or str, optional
        The value to follow: a number in the signal's unit, the name of a reference signal, or None for
        ``y0 + command``.
    command : float, optional
        Size of the commanded step, signed, in the signal's unit; default ``resp.meta["command_<signal>"]``,
        else the signal's change from ``t_cmd`` to the end (module doc).
    t_cmd : float, optional
        Time of the command step [s]; default ``resp.meta["t_cmd"]``, else ``t[0]``.

    Returns
    -------
    float
        Largest error [signal unit].
    """
    t, y = _samples(resp, signal)
    ref = _target(resp, signal, t, y, target, command, t_cmd)
    _, ew = _window(t, y - ref, after, None)
    return float(np.max(np.abs(ew)))


def steady_state_error(resp: TimeResponse, signal: str, *, target: float | str | None = None,
                       command: float | None = None, t_cmd: float | None = None, last: float = 0.0) -> float:
    """|target - final value| [signal unit]; the final value is the mean over the last ``last`` s.

    ``last = 0`` takes the last sample. ``target`` as in :func:`max_error_after`. No response: the
    whole command.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    target : float or str, optional
        The value to follow: a number in the signal's unit, the name of a reference signal, or None for
        ``y0 + command``.
    command : float, optional
        Size of the commanded step, signed, in the signal's unit; default ``resp.meta["command_<signal>"]``,
        else the signal's change from ``t_cmd`` to the end (module doc).
    t_cmd : float, optional
        Time of the command step [s]; default ``resp.meta["t_cmd"]``, else ``t[0]``.
    last : float, default 0.0
        Length of the averaging window at the end [s].

    Returns
    -------
    float
        Steady-state error [signal unit], at least 0.
    """
    t, y = _samples(resp, signal)
    ref = _target(resp, signal, t, y, target, command, t_cmd)
    e = y - ref
    if last <= 0.0:
        return float(abs(e[-1]))
    tw, ew = _window(t, e, t[-1] - last, None)
    return abs(_time_mean(tw, ew))


def coupling(resp: TimeResponse, signal: str, *, reference: str, command: float | None = None,
             t_cmd: float | None = None) -> float:
    """Cross-coupling: largest |signal - signal(t_cmd)| after ``t_cmd`` per unit command of ``reference``.

    Thesis GAVA (speed response to a flight-path command) and VAGA (flight-path response to a speed
    command). Unit: the signal's unit per unit of the reference command (e.g. (m/s)/rad). The command
    size of ``reference`` comes from ``command`` or ``resp.meta['command_<reference>']``. An
    uncoupled design gives 0.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    reference : str
        Name of the commanded reference signal.
    command : float, optional
        Size of the reference's command step; default ``resp.meta["command_<reference>"]``.
    t_cmd : float, optional
        Time of the command step [s]; default ``resp.meta["t_cmd"]``, else ``t[0]``.

    Returns
    -------
    float
        Largest excursion per unit command [signal unit per reference unit], at least 0.
    """
    size = _command_of(resp, reference, command)
    step = _Step(resp, signal, 1.0, t_cmd)
    return float(np.max(np.abs(step.y - step.y0)) / abs(size))


# ---------------------------------------------------------------------------------------------
# window criteria


def peak(resp: TimeResponse, signal: str, *, after: float | None = None, before: float | None = None) -> float:
    """Largest value of the signal in the window [signal unit], refined between samples.

    One-sided peaks (e.g. the highest load factor, THgrad-style checks on a signed signal); a
    diverging design gives its (large, finite) extreme sample.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    after : float, optional
        Start of the window [s, absolute time]; default the first sample.
    before : float, optional
        End of the window [s, absolute time]; default the last sample.

    Returns
    -------
    float
        Largest value [signal unit].
    """
    t, y = _samples(resp, signal)
    return _refined_max(*_window(t, y, after, before))[1]


def peak_abs(resp: TimeResponse, signal: str, *, after: float | None = None, before: float | None = None) -> float:
    """Largest |signal| in the window [signal unit] (thesis phwe, drpeak: ``max_{t<5s} |dR|``).

    Refined between samples as :func:`peak`; a diverging design gives its (large, finite) extreme sample.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    after : float, optional
        Start of the window [s, absolute time]; default the first sample.
    before : float, optional
        End of the window [s, absolute time]; default the last sample.

    Returns
    -------
    float
        Largest absolute value [signal unit].
    """
    t, y = _samples(resp, signal)
    tw, yw = _window(t, y, after, before)
    return max(_refined_max(tw, yw)[1], _refined_max(tw, -yw)[1])


def max_deviation(resp: TimeResponse, signal: str, *, about: float | str = "mean", after: float | None = None,
                  before: float | None = None) -> float:
    """Largest |signal - about| in the window [signal unit] (thesis maxGLDdev, maxTHEdev, maxVCdev).

    ``about``: ``"mean"`` (the window mean, e.g. pitch deviation from its mean), ``"start"`` (the
    value at the window start), a number, or the name of another signal. Sample values, not refined
    between samples. A signal that never moves: 0 about ``"mean"`` or ``"start"``; a diverging
    design: its (large, finite) deviation from the data.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    about : float or str, default "mean"
        ``"mean"``, ``"start"``, a number [signal unit] or the name of another signal.
    after : float, optional
        Start of the window [s, absolute time]; default the first sample.
    before : float, optional
        End of the window [s, absolute time]; default the last sample.

    Returns
    -------
    float
        Largest deviation [signal unit], at least 0.
    """
    t, y = _samples(resp, signal)
    if isinstance(about, str) and about not in ("mean", "start"):
        y = y - _samples(resp, about)[1]
        about = 0.0
    tw, yw = _window(t, y, after, before)
    if about == "mean":
        centre = _time_mean(tw, yw)
    elif about == "start":
        centre = yw[0]
    else:
        centre = float(about)
    return float(np.max(np.abs(yw - centre)))


def max_rate_after(resp: TimeResponse, signal: str, *, after: float, before: float | None = None,
                   span: float | None = None) -> float:
    """Largest |d signal / dt| in the window [signal unit / s], the slope of the interpolant.

    Thesis dda, ddr (``max_{t > t_s + 0.2 s} |d delta / dt|``), DEdot. Always finite. A command
    computed at the FCC's frame rate from quantised sensors moves in steps: one step q of the command
    in one frame reads as a rate q / frame time, whatever the response. With ``span`` [s] the rate is
    the largest mean rate over any ``span`` inside the window, |y(t + span) - y(t)| / span: a step
    reads q / span at most, a motion that keeps its rate for ``span`` reads that rate.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    after : float
        Start of the window [s, absolute time].
    before : float, optional
        End of the window [s, absolute time]; default the last sample.
    span : float, optional
        Time over which the rate is averaged [s], shorter than the window; None: between samples.

    Returns
    -------
    float
        Largest rate [signal unit / s], at least 0.
    """
    t, y = _samples(resp, signal)
    tw, yw = _window(t, y, after, before)
    if span is None:
        return float(np.max(np.abs(np.diff(yw) / np.diff(tw))))
    if not 0.0 < span < tw[-1] - tw[0]:
        raise ValueError(f"span {span} s must be > 0 and shorter than the window [{tw[0]}, {tw[-1]}] s")
    start = np.union1d(tw[tw <= tw[-1] - span], tw[tw >= tw[0] + span] - span)  # every kink of the secant
    return float(np.max(np.abs(np.interp(start + span, tw, yw) - np.interp(start, tw, yw))) / span)


def mean_abs_error(resp: TimeResponse, signal: str, *, target: float | str = 0.0, after: float | None = None,
                   before: float | None = None) -> float:
    """Time mean of |signal - target| over the window [signal unit] (thesis pher: int |phi| dt / 15 s).

    Exact for the linear interpolant (sign changes inside a sample interval included). A design
    that never follows the target: its (finite) mean error from the data.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    target : float or str, default 0.0
        A number [signal unit] or the name of a reference signal.
    after : float, optional
        Start of the window [s, absolute time]; default the first sample.
    before : float, optional
        End of the window [s, absolute time]; default the last sample.

    Returns
    -------
    float
        Mean absolute error [signal unit].
    """
    t, y = _samples(resp, signal)
    ref = _samples(resp, target)[1] if isinstance(target, str) else float(target)
    tw, ew = _window(t, y - ref, after, before)
    return _abs_integral(tw, ew) / float(tw[-1] - tw[0])


def window_mean(resp: TimeResponse, signal: str, *, after: float | None = None, before: float | None = None) -> float:
    """Time mean of the signal over the window [signal unit] (trapezoidal; thesis meanGLDdev).

    Always finite; a response that never moves gives its constant value.

    Parameters
    ----------
    resp : TimeResponse
        The analysis's time response (times in s, signals in SI units and rad).
    signal : str
        Name of the signal to measure.
    after : float, optional
        Start of the window [s, absolute time]; default the first sample.
    before : float, optional
        End of the window [s, absolute time]; default the last sample.

    Returns
    -------
    float
        Time mean [signal unit].
    """
    t, y = _samples(resp, signal)
    tw, yw = _window(t, y, after, before)
    return _time_mean(tw, yw)
