"""Benchmark of the criteria library: ``mops bench criteria [--repeats N]``.

Linear set: plant ``control.rss(20, 4, 4)`` drawn under ``numpy.random.seed(0)`` (numpy's global
random state is restored afterwards) with the static controller -0.05 I; gain and phase margins at
the 4 actuator break points, minimum damping and one pole-region measure, each timed as the median
of ``--repeats`` calls. The same margins come from ``control.stability_margins`` on loop gains built
independently with ``control.feedback``, in the same run.

On that loop |L(jw)| < 1 at every break point, so no phase margin exists to compare (both give
"infinite"). The *crossover loop* is the same plant with the controller scaled up 4 times, -0.2 I:
its closed loop is checked stable (and said so; about 4.7 x the issue's gain makes it unstable), and
it has gain crossovers at u0, u2 and u3 (four at u3) and the matching sensors, so that the phase
margins are compared as well (``max_phase_margin_deviation``).

The Nyquist distances are compared with ``stability_margins``' and with a dense sweep of the
reference loop gain (:func:`dense_nyquist_distance`); the first differs by up to 6e-4 near 28 rad/s
(python-control's polynomial route), the second agrees with the library.

Step metrics: each time-domain criterion on a 2000-sample second-order step response.
Progress and tables go to stderr; :func:`main` returns the figures.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

import control
import numpy as np
from scipy.optimize import minimize_scalar

from . import linear
from . import time as tm
from .loops import break_points
from .types import LinearLoop, TimeResponse

TARGET_LINEAR_SET_MS = 5.0
TARGET_STEP_METRIC_MS = 0.1
ISSUE_CONTROLLER_GAIN = -0.05  # the issue's static controller K = -0.05 I [-]
CROSSOVER_CONTROLLER_GAIN = -0.2  # 4 x the issue's: gain crossovers exist, closed loop still stable [-]


def _median_ms(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``fn()`` over ``repeats`` calls [ms] (one warm-up call first)."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def bench_loop(controller_gain: float = ISSUE_CONTROLLER_GAIN) -> LinearLoop:
    """The issue's benchmark loop: rss(20, 4, 4) under seed 0 with the static controller
    ``controller_gain`` I [-], signals u0.., y0... numpy's global random state is left as it was."""
    state = np.random.get_state()
    try:
        np.random.seed(0)  # the issue fixes control.rss under the legacy global seed
        p = control.rss(20, 4, 4)
    finally:
        np.random.set_state(state)
    plant = control.ss(p.A, p.B, p.C, p.D, inputs=[f"u{i}" for i in range(4)],
                       outputs=[f"y{i}" for i in range(4)], name="plant")
    controller = control.ss([], [], [], controller_gain * np.eye(4), inputs=plant.output_labels,
                            outputs=plant.input_labels, name="controller")
    return LinearLoop(plant, controller)


def reference_loop_gain(loop: LinearLoop, break_at: str) -> control.StateSpace:
    """Loop gain at ``break_at`` by ``control.feedback`` and series products (independent of
    :mod:`criteria.loops`): the controller with the cut channel zeroed closes the other loops."""
    p, k = loop.plant, loop.controller
    cut_row = break_at in p.input_labels
    i = (k.output_labels if cut_row else k.input_labels).index(break_at)
    keep = np.ones(k.noutputs if cut_row else k.ninputs)
    keep[i] = 0.0
    if cut_row:
        k_cut = control.ss(k.A, k.B, keep[:, None] * k.C, keep[:, None] * k.D)
    else:
        k_cut = control.ss(k.A, keep[None, :] * k.B, k.C, keep[None, :] * k.D)
    p_cl = control.feedback(control.ss(p.A, p.B, p.C, p.D), k_cut, sign=1)  # y = P (w + K_cut y)
    k_ss = control.ss(k.A, k.B, k.C, k.D)
    if cut_row:
        return -(k_ss[i, :] * p_cl[:, p.input_labels.index(break_at)])
    return -(p_cl[p.output_labels.index(break_at), :] * k_ss[:, i])


def dense_nyquist_distance(L: control.StateSpace) -> float:
    """min |1 + L(jw)| [-] by python-control's frequency response on 1000 points per decade over
    1e-2 to 1e4 rad/s (the benchmark plant's poles lie within 0.8 to 30 rad/s, damping >= 0.04),
    refined by a bounded scalar search between the grid neighbours of the minimum."""
    w = np.logspace(-2.0, 4.0, 6001)
    dist = np.abs(1.0 + control.frequency_response(L, w).complex.ravel())
    k = int(np.argmin(dist))
    res = minimize_scalar(lambda x: abs(1.0 + complex(L(1j * x))), bounds=(w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]),
                          method="bounded", options={"xatol": 1e-12})
    return float(min(dist[k], res.fun))


def _step_response() -> TimeResponse:
    """2000 samples of a zeta = 0.5, 2 rad/s second-order step of 0.1 at t = 1 s, over 0 to 20 s."""
    t = np.linspace(0.0, 20.0, 2000)
    zeta, wn, t_cmd, size = 0.5, 2.0, 1.0, 0.1
    tau = np.clip(t - t_cmd, 0.0, None)
    wd = wn * np.sqrt(1 - zeta**2)
    y = size * (1 - np.exp(-zeta * wn * tau) * (np.cos(wd * tau) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * tau)))
    return TimeResponse(t, {"y": y, "x": 0.3 * y}, {"t_cmd": t_cmd, "command_y": size})


def _step_metrics(resp: TimeResponse) -> dict[str, Callable[[], float]]:
    """Every time-domain criterion of :mod:`criteria.time` as a call on ``resp``, by name."""
    return {
        "rise_time": lambda: tm.rise_time(resp, "y"),
        "overshoot": lambda: tm.overshoot(resp, "y"),
        "undershoot": lambda: tm.undershoot(resp, "y"),
        "settling_time": lambda: tm.settling_time(resp, "y"),
        "settling_time_peak": lambda: tm.settling_time_peak(resp, "y"),
        "peak_time": lambda: tm.peak_time(resp, "y"),
        "max_error_after": lambda: tm.max_error_after(resp, "y", after=15.0),
        "steady_state_error": lambda: tm.steady_state_error(resp, "y", last=1.0),
        "coupling": lambda: tm.coupling(resp, "x", reference="y"),
        "peak": lambda: tm.peak(resp, "y"),
        "peak_abs": lambda: tm.peak_abs(resp, "y", before=5.0),
        "max_deviation": lambda: tm.max_deviation(resp, "y", after=2.0),
        "max_rate_after": lambda: tm.max_rate_after(resp, "y", after=1.2),
        "mean_abs_error": lambda: tm.mean_abs_error(resp, "y", after=1.0, before=16.0),
        "window_mean": lambda: tm.window_mean(resp, "y", after=10.0),
    }


def _deviation(lib: float, ref: float, infinite: float) -> float | None:
    """|lib - ref| [dB or deg] where both margins are finite; None where both are infinite (the
    library's ``infinite`` value, ``ref`` inf or beyond it); inf where only one of them is."""
    lib_inf, ref_inf = abs(lib) == infinite, not ref < infinite
    if lib_inf and ref_inf:
        return None
    if lib_inf or ref_inf:
        return np.inf
    return abs(lib - ref)


def compare_margins(loop: LinearLoop, label: str) -> dict:
    """Library margins against ``control.stability_margins`` at every break point of ``loop``.

    Returns the closed loop's largest eigenvalue real part [rad/s] and stability, the gain [dB] and
    phase [deg] margin deviations per break point (finite in both), the count of margins finite in
    only one of the two (``margin_disagreements``), and the Nyquist distance deviations [-] from
    ``stability_margins`` and from :func:`dense_nyquist_distance`. Prints the table to stderr under
    ``label``.
    """
    err = sys.stderr
    linear.clear_cache()
    max_re = float(linear.eigenvalues(loop).real.max())
    stable = max_re < 0.0
    print(f"{label}: closed loop {'stable' if stable else 'UNSTABLE'} (largest real part {max_re:.4f} rad/s)",
          file=err)
    print(f"{'break':>6} {'gm lib dB':>12} {'gm ctrl dB':>12} {'pm lib deg':>11} {'pm ctrl deg':>11}", file=err)
    dev: dict[str, list[tuple[str, float]]] = {"gm": [], "pm": []}
    disagreements, sm_dev, dense_dev = 0, [], []
    for b in break_points(loop):
        ref = reference_loop_gain(loop, b)
        gm, pm, sm, *_ = control.stability_margins(ref)
        gm_ref_db = abs(20.0 * np.log10(gm)) if np.isfinite(gm) else np.inf
        gm_lib = linear.gain_margin_db(loop, break_at=b)
        pm_lib = linear.phase_margin_deg(loop, break_at=b)
        for kind, d in (("gm", _deviation(gm_lib, gm_ref_db, linear.INFINITE_GAIN_MARGIN_DB)),
                        ("pm", _deviation(pm_lib, abs(pm), linear.INFINITE_PHASE_MARGIN_DEG))):
            if d == np.inf:
                disagreements += 1
            elif d is not None:
                dev[kind].append((b, d))
        nyquist = linear.nyquist_distance(loop, break_at=b)
        if np.isfinite(sm):
            sm_dev.append(abs(nyquist - sm))
        dense_dev.append(abs(nyquist - dense_nyquist_distance(ref)))
        print(f"{b:>6} {gm_lib:12.6f} {gm_ref_db:12.6f} {pm_lib:11.4f} {abs(pm):11.4f}", file=err)
    return {"max_real_part": max_re, "stable": stable, "deviations": dev,
            "margin_disagreements": disagreements, "nyquist_distance_deviations": sm_dev,
            "nyquist_distance_dense_deviations": dense_dev}


def _max(values: list[float]) -> float | None:
    return max(values) if values else None


def main(argv: list[str]) -> dict:
    """Run the benchmark; returns ``linear_set_ms``, ``step_metric_ms``, ``max_margin_deviation``,
    ``max_phase_margin_deviation`` (crossover loop) and more (times in ms, deviations in dB / deg)."""
    parser = argparse.ArgumentParser(prog="mops bench criteria")
    parser.add_argument("--repeats", type=int, default=51, help="timed calls per function (median)")
    args = parser.parse_args(argv)
    err = sys.stderr

    loop = bench_loop()
    actuators = list(loop.plant.input_labels)
    region = {"zeta_min": 0.1, "sigma_max": -0.05, "omega_max": 20.0}
    calls: dict[str, Callable[[], float]] = {}
    for u in actuators:
        calls[f"gain_margin_db[{u}]"] = lambda u=u: linear.gain_margin_db(loop, break_at=u)
        calls[f"phase_margin_deg[{u}]"] = lambda u=u: linear.phase_margin_deg(loop, break_at=u)
    calls["min_damping"] = lambda: linear.min_damping(loop)
    calls["pole_region_distance"] = lambda: linear.pole_region_distance(loop, **region)

    def cold(fn: Callable[[], float]) -> Callable[[], float]:
        return lambda: (linear.clear_cache(), fn())[1]

    def whole_set() -> None:  # as the engine evaluates one linear analysis result: shared work kept
        linear.clear_cache()
        for fn in calls.values():
            fn()

    linear_ms = {name: _median_ms(cold(fn), args.repeats) for name, fn in calls.items()}
    set_ms = _median_ms(whole_set, args.repeats)
    refs = [reference_loop_gain(loop, u) for u in actuators]
    ref_ms = [_median_ms(lambda ref=ref: control.stability_margins(ref), args.repeats) for ref in refs]

    issue = compare_margins(loop, f"rss(20,4,4), K = {ISSUE_CONTROLLER_GAIN} I")
    crossover = compare_margins(bench_loop(CROSSOVER_CONTROLLER_GAIN),
                                f"rss(20,4,4), K = {CROSSOVER_CONTROLLER_GAIN} I (crossover loop)")

    resp = _step_response()
    step_ms = {name: _median_ms(fn, max(args.repeats, 201)) for name, fn in _step_metrics(resp).items()}

    print(f"\n{'linear criterion (cold call)':<28} {'median ms':>10}", file=err)
    for name, ms in linear_ms.items():
        print(f"{name:<28} {ms:10.4f}", file=err)
    print(f"\n{'step metric (2000 samples)':<28} {'median ms':>10}", file=err)
    for name, ms in step_ms.items():
        print(f"{name:<28} {ms:10.4f}", file=err)

    linear_set = sum(linear_ms.values())  # every call on its own, nothing shared
    lib_margin_ms = np.median([v for k, v in linear_ms.items() if k.startswith(("gain_", "phase_"))])
    worst_step = max(step_ms.values())
    issue_dev = issue["deviations"]["gm"] + issue["deviations"]["pm"]
    cross_dev = crossover["deviations"]["gm"] + crossover["deviations"]["pm"]
    result = {
        "closed_loop_stable": issue["stable"],
        "linear_set_ms": set_ms,
        "linear_set_separate_calls_ms": linear_set,
        "linear_set_target_ms": TARGET_LINEAR_SET_MS,
        "step_metric_ms": worst_step,
        "step_metric_target_ms": TARGET_STEP_METRIC_MS,
        "step_metric_slowest": max(step_ms, key=step_ms.get),
        "max_margin_deviation": _max([d for b, d in issue_dev if b in actuators]),
        "max_margin_deviation_all_break_points": _max([d for _, d in issue_dev]),
        "margins_compared": len(issue_dev),
        "gain_margins_compared": len(issue["deviations"]["gm"]),
        "phase_margins_compared": len(issue["deviations"]["pm"]),
        "margin_disagreements": issue["margin_disagreements"],
        "max_nyquist_distance_deviation": _max(issue["nyquist_distance_deviations"]),
        "max_nyquist_distance_deviation_dense": _max(issue["nyquist_distance_dense_deviations"]),
        "crossover_controller_gain": CROSSOVER_CONTROLLER_GAIN,
        "crossover_closed_loop_stable": crossover["stable"],
        "crossover_closed_loop_max_real_part": crossover["max_real_part"],
        "crossover_gain_margins_compared": len(crossover["deviations"]["gm"]),
        "crossover_phase_margins_compared": len(crossover["deviations"]["pm"]),
        "crossover_margin_disagreements": crossover["margin_disagreements"],
        "max_phase_margin_deviation": _max([d for _, d in crossover["deviations"]["pm"]]),
        "crossover_max_margin_deviation": _max([d for _, d in cross_dev]),
        "crossover_max_nyquist_distance_deviation": _max(crossover["nyquist_distance_deviations"]),
        "crossover_max_nyquist_distance_deviation_dense": _max(crossover["nyquist_distance_dense_deviations"]),
        "margin_call_ms": float(lib_margin_ms),
        "stability_margins_call_ms": float(np.median(ref_ms)),
        "linear_ms": linear_ms,
        "step_ms": step_ms,
    }
    print(f"\nlinear set {set_ms:.3f} ms in sequence ({linear_set:.3f} ms as separate cold calls; target < "
          f"{TARGET_LINEAR_SET_MS}), slowest step metric {worst_step:.4f} ms (target < {TARGET_STEP_METRIC_MS}); "
          f"vs control.stability_margins: max margin deviation {result['max_margin_deviation']}, "
          f"crossover loop max phase margin deviation {result['max_phase_margin_deviation']} deg over "
          f"{result['crossover_phase_margins_compared']} break points", file=err)
    return result
