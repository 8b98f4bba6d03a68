"""Flutter damping augmentation set-up: analyses on the typical section (docs/models/flutter.md).

Controller (paper eq. 15): a static state feedback on the wing states added to the aileron command,
zeta_c_total = zeta_c + k_h h + k_theta theta + k_hdot h_dot + k_thetadot theta_dot, with the
tunables

=============  ==========  =====================================
tunable        unit        state
=============  ==========  =====================================
``k_h``        rad/m       plunge h (down)
``k_theta``    rad/rad     pitch theta (leading edge up)
``k_hdot``     rad s/m     plunge rate
``k_thetadot`` rad s/rad   pitch rate
=============  ==========  =====================================

Cases carry exactly the model parameters :data:`CASE_PARAMETERS`: ``eas`` [m/s EAS] and
``mass_factor`` [-] (the analyses declare them as ``case_parameters``, which the engine checks against
the run file's cases); they take the gains :data:`GAINS` as their tunables, and ``actuator`` (a key of
``models.flutter.ACTUATORS``).

Analyses for the run file: :func:`closed_loop`, :func:`alpha0_step`. Study helpers for the report
and tests: batch Gamma values over many gains and cases (:func:`closed_loop_poles`,
:func:`gamma_values`, :func:`gain_plane`, :func:`gamma_worst`), :func:`retune`, and the benchmark
:func:`bench`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import control
import numpy as np

from criteria.linear import (max_modulus, max_real_part, min_damping, poles_max_modulus, poles_max_real_part,
                             poles_min_damping)
from criteria.types import TimeResponse
from models.flutter import INPUTS, OUTPUTS, STATES, WING_STATES, plant
from models.lti import step_states
from mops.api import Case, Scaling, analysis

__all__ = ["GAINS", "CASE_PARAMETERS", "OSCILLATORY_DAMPING", "case_plant", "gain_vector", "closed_loop_matrix",
           "closed_loop", "alpha0_step", "case_grid", "gamma_worst", "closed_loop_poles", "gamma_values",
           "gain_plane", "retune", "bench"]

GAINS = ("k_h", "k_theta", "k_hdot", "k_thetadot")  # tunable names, in WING_STATES order
CASE_PARAMETERS = ("eas", "mass_factor")  # the model parameters a case sets, as models.flutter names them
OSCILLATORY_DAMPING = 0.5  # OMEGA counts complex poles below this damping (docs/models/flutter.md)
_WING = [OUTPUTS.index(n) for n in WING_STATES]
_ZETA_C, _ALPHA0 = INPUTS.index("zeta_c"), INPUTS.index("alpha0")


def case_plant(case: Case, actuator: str = "robust_12hz") -> control.StateSpace:
    """The 7-state plant at the case's ``eas`` [m/s EAS] and ``mass_factor`` [-] with ``actuator``."""
    return plant(case.params["eas"], case.params["mass_factor"], actuator=actuator)


def gain_vector(tunables: Mapping[str, float]) -> np.ndarray:
    """The feedback row k on (h, theta, h_dot, theta_dot) [rad/m, rad/rad, rad s/m, rad s/rad]."""
    return np.array([float(tunables[g]) for g in GAINS])


def closed_loop_matrix(k: np.ndarray, sys: control.StateSpace) -> np.ndarray:
    """Closed-loop system matrix A + B_zeta_c k C_wing of the 7-state plant ``sys`` [SI]."""
    return sys.A + np.outer(sys.B[:, _ZETA_C], np.asarray(k) @ sys.C[_WING])


@analysis(cost="cheap", tunables=GAINS)
def closed_loop(tunables: Mapping[str, float], case: Case,
                actuator: str = "robust_12hz") -> control.StateSpace:
    """Analysis: the closed loop at ``case`` with the tuned feedback, inputs (zeta_c, alpha0) [rad].

    Outputs h [m], theta [rad], h_dot [m/s], theta_dot [rad/s], zeta [rad], zeta_dot [rad/s];
    states as ``models.flutter.STATES``.
    """
    sys = case_plant(case, actuator)
    return control.ss(closed_loop_matrix(gain_vector(tunables), sys), sys.B, sys.C, sys.D,
                      states=list(STATES), inputs=list(INPUTS), outputs=list(OUTPUTS),
                      name="flutter_closed_loop")


closed_loop.case_parameters = CASE_PARAMETERS  # type: ignore[attr-defined]


@analysis(cost="cheap", tunables=GAINS)
def alpha0_step(tunables: Mapping[str, float], case: Case, actuator: str = "robust_12hz",
                amplitude_deg: float = 1.0, t_end: float = 2.0, dt: float = 0.004,
                t_step: float = 0.0) -> TimeResponse:
    """Analysis: response to a step of ``amplitude_deg`` [deg] in alpha0 at ``t_step`` [s].

    Exact solution of the linear closed loop (:func:`models.lti.step_states`) on a uniform grid of ``dt``
    [s] up to ``t_end`` [s]; signals as the closed-loop outputs plus ``alpha0`` [rad], SI units. ``meta``:
    ``t_cmd`` [s] and ``amplitude`` [rad].
    """
    sys = case_plant(case, actuator)
    a = closed_loop_matrix(gain_vector(tunables), sys)
    amplitude = np.deg2rad(amplitude_deg)
    t = np.arange(0.0, t_end + dt / 2, dt)
    after = t >= t_step
    x = np.zeros((len(STATES), t.size))
    x[:, after] = step_states(a, sys.B[:, _ALPHA0] * amplitude, t[after] - t[after][0])
    y = sys.C @ x  # D = 0 for these outputs
    signals = {name: y[i] for i, name in enumerate(OUTPUTS)}
    signals["alpha0"] = np.where(after, amplitude, 0.0)
    return TimeResponse(t, signals, {"t_cmd": float(t[after][0]), "amplitude": float(amplitude)})


alpha0_step.case_parameters = CASE_PARAMETERS  # type: ignore[attr-defined]


def case_grid(speeds: Sequence[float], mass_factors: Sequence[float] = (1.0,)) -> list[Case]:
    """Cases ``grid[eas=..,mass_factor=..]`` over airspeeds [m/s EAS] x mass factors [-]."""
    return [Case(f"grid[eas={u:g},mass_factor={m:g}]", {"eas": float(u), "mass_factor": float(m)})
            for m in mass_factors for u in speeds]


def gamma_worst(tunables: Mapping[str, float], cases: Sequence[Case],
                actuator: str = "robust_12hz") -> dict[str, float]:
    """Worst DAMP [-], SIGMA [rad/s] and OMEGA [rad/s] (as the run file defines them) over ``cases``."""
    loops = [closed_loop(tunables, c, actuator) for c in cases]
    return {"DAMP": min(min_damping(s) for s in loops),
            "SIGMA": max(max_real_part(s) for s in loops),
            "OMEGA": max(max_modulus(s, max_damping=OSCILLATORY_DAMPING) for s in loops)}


def closed_loop_poles(gains: np.ndarray, systems: Sequence[control.StateSpace]) -> np.ndarray:
    """Closed-loop eigenvalues [rad/s], shape (n_gains, n_systems, 7), for a batch of gain rows.

    ``gains`` (n_gains, 4) on (h, theta, h_dot, theta_dot); the batch form of
    :func:`closed_loop_matrix` for gridding and re-tuning.
    """
    k = np.atleast_2d(np.asarray(gains, dtype=float))
    a = np.stack([s.A for s in systems])
    b = np.stack([s.B[:, _ZETA_C] for s in systems])
    kc = np.einsum("gi,nij->gnj", k, np.stack([s.C[_WING] for s in systems]))
    return np.linalg.eigvals(a[None] + b[None, :, :, None] * kc[:, :, None, :])


def gamma_values(poles: np.ndarray) -> dict[str, np.ndarray]:
    """DAMP [-], SIGMA [rad/s], OMEGA [rad/s] per system from poles (..., n_poles), vectorised
    (the criteria library's pole functions), for thousands of systems at once where building a
    ``StateSpace`` each would dominate the cost."""
    return {"DAMP": poles_min_damping(poles), "SIGMA": poles_max_real_part(poles),
            "OMEGA": poles_max_modulus(poles, OSCILLATORY_DAMPING)}


def gain_plane(tunables: Mapping[str, float], systems: Sequence[control.StateSpace], x_gain: str,
               x_values: np.ndarray, y_gain: str, y_values: np.ndarray) -> dict[str, np.ndarray]:
    """Parameter-space view by gridding (paper Fig. 10b): worst DAMP, SIGMA, OMEGA over ``systems``.

    The gains ``x_gain`` and ``y_gain`` (names in :data:`GAINS`) take every pair of ``x_values`` x
    ``y_values``; the other two stay at ``tunables``. Returns arrays of shape (len(y), len(x)).
    """
    xx, yy = np.meshgrid(x_values, y_values)
    k = np.tile(gain_vector(tunables), (xx.size, 1))
    k[:, GAINS.index(x_gain)], k[:, GAINS.index(y_gain)] = xx.ravel(), yy.ravel()
    g = gamma_values(closed_loop_poles(k, systems))
    return {"DAMP": g["DAMP"].min(axis=1).reshape(xx.shape),
            "SIGMA": g["SIGMA"].max(axis=1).reshape(xx.shape),
            "OMEGA": g["OMEGA"].max(axis=1).reshape(xx.shape)}


def retune(systems: Sequence[control.StateSpace], scalings: Mapping[str, Scaling],
           bounds: Sequence[tuple[float, float]], starts: Sequence[Sequence[float]],
           max_evals: int = 200, method: str = "sqp",
           objectives_of: Sequence[str] = ("DAMP", "SIGMA", "OMEGA")) -> np.ndarray:
    """Min-max re-tune of the gains on Gamma objectives alone (``objectives_of``, per system).

    ``scalings`` by criterion name (the run file's), ``bounds`` [SI] per gain in :data:`GAINS`
    order; ``mops.solve_minmax`` (``method`` "sqp" or "pattern") on gains normalised to the bounds
    from each of ``starts`` [SI]; returns the best gain row found.
    """
    from mops import solve_minmax  # noqa: PLC0415 - the engine's solver, only for this study

    lo, hi = np.array(bounds, dtype=float).T

    def objectives(z: np.ndarray) -> np.ndarray:
        g = gamma_values(closed_loop_poles(lo + z * (hi - lo), systems)[0])
        return np.concatenate([scalings[name](g[name]) for name in objectives_of])

    results = [solve_minmax(objectives, (np.asarray(s) - lo) / (hi - lo), bounds=[(0.0, 1.0)] * len(lo),
                            method=method, options={"max_evals": max_evals}) for s in starts]
    best = min(results, key=lambda r: r.fun)
    return lo + best.x * (hi - lo)


def _order_minmax(run_file: Path) -> list[float]:
    """Step 1's min-max value with the set-up's tunables in each of their 24 orders (run file as is)."""
    import itertools  # noqa: PLC0415 - benchmark-only imports
    import tempfile  # noqa: PLC0415

    import yaml  # noqa: PLC0415

    from mops.api import run  # noqa: PLC0415

    spec = yaml.safe_load(run_file.read_text())
    spec["steps"], spec["report"] = spec["steps"][:1], {"figures": []}
    names = spec["setups"]["flutter"]["tunables"]
    values = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, order in enumerate(itertools.permutations(names)):
            spec["setups"]["flutter"]["tunables"] = list(order)
            path = Path(tmp) / f"order{k}.yaml"
            path.write_text(yaml.safe_dump(spec))
            values.append(run(path, Path(tmp) / f"run{k}", report=False, progress=None)["steps"][0]["minmax"])
    return values


def bench(argv: Sequence[str]) -> dict:
    """Benchmark ``flutter`` (``mops bench flutter [--repeat N]``): the whole run, report included.

    Runs ``setups/flutter_damping.yaml`` into a temporary folder N times (default 1) and returns the
    median wall time [s] and its ratio to the 60 s budget, the open-loop flutter speed [m/s], the
    tuned gains and the acceptance check of the tuned gains on 100 airspeeds in 200..330 m/s x mass
    factors 0.85, 1.0, 1.15: worst DAMP [-], SIGMA [rad/s], OMEGA [rad/s]; and ``order_spread``,
    max - min of step 1's min-max value over all 24 orders of the four tunables (target <= 0.01).
    """
    import argparse  # noqa: PLC0415 - benchmark-only imports
    import sys  # noqa: PLC0415
    import tempfile  # noqa: PLC0415
    import time  # noqa: PLC0415

    from models.flutter import flutter_speed  # noqa: PLC0415
    from mops.api import run  # noqa: PLC0415

    parser = argparse.ArgumentParser(prog="mops bench flutter")
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args(list(argv))
    run_file = Path(__file__).with_name("flutter_damping.yaml")
    seconds, result = [], {}
    for i in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            result = run(run_file, Path(tmp) / "run", progress=None)
            seconds.append(time.perf_counter() - start)
        print(f"run {i + 1}/{args.repeat}: {seconds[-1]:.1f} s", file=sys.stderr)
    tuned = result["steps"][-1]["tunables"]
    worst = gamma_worst(tuned, case_grid(np.linspace(200.0, 330.0, 100), (0.85, 1.0, 1.15)))
    median = float(np.median(seconds))
    step_one = _order_minmax(run_file)
    print(f"step 1 min-max over 24 tunable orders: {min(step_one):.4f} to {max(step_one):.4f}", file=sys.stderr)
    return {"order_spread": max(step_one) - min(step_one), "order_minmax": step_one, "run_seconds": median,
            "budget_ratio": median / 60.0,
            "flutter_speed": flutter_speed(lambda u: plant(u).A, 0.0, 1000.0).speed,
            "gains": {g: tuned[g] for g in GAINS}, "minmax": [s["minmax"] for s in result["steps"]],
            **{f"dense_{k}": v for k, v in worst.items()}}
