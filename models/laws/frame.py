"""A continuous-time law run by the flight control computer, one frame at a time.

The computer samples its inputs at the frame start and holds its commands over the frame. The law's
states advance by the explicit midpoint rule with the inputs held, and the commands issued are those
of the frame's midpoint (the centre of the hold): then the sampled law behaves like the continuous
one with its inputs delayed by half a frame, the zero-order hold's delay, on every path (forward
Euler with the commands of the frame start would delay the paths through the states by a further
half frame, about 3 % of a step response at 50 Hz for the SCA law).
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca

__all__ = ["frame_step"]


def frame_step(law: Callable, inputs, s: ca.SX, dt: float) -> tuple[ca.SX, ca.SX, dict]:
    """(next states, commands, signals) of ``law(inputs, s) -> (s', commands, signals)`` over one frame of
    ``dt`` [s] (module doc); the signals are those of the midpoint evaluation."""
    s_dot, _, _ = law(inputs, s)
    s_dot_mid, commands, signals = law(inputs, s + 0.5 * dt * s_dot)
    return s + dt * s_dot_mid, commands, signals
