"""The worked example: a PI controller on a second-order plant with uncertain gain and delay.

Plant G(s) = gain exp(-delay_s s) / ((s + 1)(0.5 s + 1)) (the delay as a 2nd-order Pade
approximation), actuator input ``u``, sensed output ``y``; controller u = kp (r - y) + ki int(r - y).
Tunables ``kp`` [-] and ``ki`` [1/s]; model-case parameters ``gain`` [-] and ``delay_s`` [s].
All numbers are illustrative assumptions: the example shows the engine, not an aircraft.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

import control
import numpy as np

from criteria.loops import interconnect_all
from criteria.types import LinearLoop, TimeResponse
from models.lti import step_states
from mops.api import Case, analysis

__all__ = ["CASE_PARAMETERS", "GAINS", "plant", "linear_loop", "step_response"]

CASE_PARAMETERS = ("gain", "delay_s")  # the plant parameters a case sets (names of plant())
GAINS = ("kp", "ki")  # the PI controller's gains: the tunables the analyses take


@lru_cache(maxsize=64)
def plant(gain: float, delay_s: float) -> control.StateSpace:
    """The plant for one case: ``gain`` [-], ``delay_s`` [s]; input ``u``, output ``y`` (states ``x0..``)."""
    g = control.tf([gain], [0.5, 1.5, 1.0])
    if delay_s > 0:
        num, den = control.pade(delay_s, 2)
        g = g * control.tf(num, den)
    return control.ss(g, inputs=["u"], outputs=["y"], name="plant")


def _controller(kp: float, ki: float) -> control.StateSpace:
    # state xi = int(r - y); u = kp (r - y) + ki xi; inputs (y, r), positive interconnection
    return control.ss([[0.0]], [[-1.0, 1.0]], [[ki]], [[-kp, kp]], inputs=["y", "r"], outputs=["u"],
                      states=["xi"], name="pi")


@analysis(cost="cheap", tunables=GAINS)
def linear_loop(tunables: Mapping[str, float], case: Case) -> LinearLoop:
    """Analysis ``lin``: the loop of plant and PI controller for one case (``kp`` [-], ``ki`` [1/s])."""
    p = plant(float(case.params["gain"]), float(case.params["delay_s"]))
    return LinearLoop(p, _controller(tunables["kp"], tunables["ki"]))


linear_loop.case_parameters = CASE_PARAMETERS  # type: ignore[attr-defined]


@analysis(cost="cheap", tunables=GAINS)
def step_response(tunables: Mapping[str, float], case: Case, *, t_end: float = 10.0, n: int = 1001) -> TimeResponse:
    """Analysis ``step``: unit step of the reference r at t = 0 over ``t_end`` [s] in ``n`` samples;
    signals ``y``, ``u``, ``r``.

    The loop closed by the criteria library (:func:`criteria.loops.interconnect_all`, r the
    controller's external input), the response exact at the samples (:func:`models.lti.step_states`).
    """
    ic = interconnect_all(linear_loop(tunables, case))
    r = ic.inputs.index("r")
    out = [ic.outputs.index(name) for name in ("y", "u")]
    t = np.linspace(0.0, t_end, n)
    y, u = ic.C[out] @ step_states(ic.A, ic.B[:, r], t) + ic.D[out, r][:, None]
    return TimeResponse(t, {"y": y, "u": u, "r": np.ones_like(t)}, {"t_cmd": 0.0, "command_y": 1.0})


step_response.case_parameters = CASE_PARAMETERS  # type: ignore[attr-defined]
