"""Actuator elements shared by every aircraft: saturation, dead band, and the rate-limited first-order lag.

A surface actuator turns a command ``delta_c`` into a position ``delta`` [rad]:
``delta' = sat_rate((clip(delta_c, lower, upper) - delta) / tau)``, the command clipped to the position
limits and the rate to +-``rate``. With ``limits=False`` both limits are dropped (a clipped Newton
iterate has zero derivative, so trims and linearisations use the unlimited form and check the limits
afterwards).
"""

from __future__ import annotations

import casadi as ca

__all__ = ["saturate", "dead_band", "lag_rate"]


def saturate(x: ca.SX, lower: ca.SX, upper: ca.SX) -> ca.SX:
    """``x`` held within [lower, upper] (same unit)."""
    return ca.fmin(ca.fmax(x, lower), upper)


def dead_band(error: ca.SX, half_width: ca.SX) -> ca.SX:
    """The part of ``error`` outside [-half_width, half_width] (zero inside), same unit."""
    return error - saturate(error, -half_width, half_width)


def lag_rate(delta: ca.SX, command: ca.SX, tau: ca.SX, rate: ca.SX, lower: ca.SX, upper: ca.SX,
             limits: bool = True) -> ca.SX:
    """Rate [unit/s] of a position ``delta`` following ``command`` (same unit) with time constant
    ``tau`` [s], rate limit ``rate`` [unit/s] and position limits ``lower``, ``upper`` (module doc)."""
    target = saturate(command, lower, upper) if limits else command
    r = (target - delta) / tau
    return saturate(r, -rate, rate) if limits else r
