"""Views of the analysis-result types of ``criteria.types`` (and of state-space results), registered on import.

Each view is ``view(result, *, ax=None) -> matplotlib.figure.Figure`` (the protocol of
:func:`mops.registry.register_view`): it draws into ``ax`` (default a new figure) with labelled axes
in SI units, a legend naming every line and, for poles, equal axis scales.

* :class:`criteria.types.TimeResponse`: every signal over time;
* :class:`criteria.types.LinearLoop`: Nichols chart of the loop broken at each break point, with the
  critical point (-180 deg, 0 dB);
* ``control.StateSpace`` (a closed loop): its poles, with lines of constant damping and, where given, a
  pole region (minimum damping, maximum real part, maximum modulus);
* :class:`criteria.types.SampleSet`: the empirical exceedance curve of each quantity (thesis Fig. 6.18).
"""

from __future__ import annotations

from typing import Any

import control
import matplotlib.pyplot as plt
import numpy as np

from criteria.linear import eigenvalues
from criteria.loops import break_points
from criteria.montecarlo import exceedance_curve
from criteria.types import LinearLoop, SampleSet, TimeResponse
from mops.api import register_view

__all__ = ["time_response_view", "nichols_view", "poles_view", "exceedance_view"]


def _axes(ax: Any, size: tuple[float, float] = (6.0, 4.0)) -> tuple[Any, Any]:
    if ax is None:
        fig, ax = plt.subplots(figsize=size, layout="constrained")
        return fig, ax
    return ax.figure, ax


@register_view(TimeResponse)
def time_response_view(result: TimeResponse, *, ax: Any = None) -> Any:
    """Every signal of a time response over t [s] (signals in SI units and rad)."""
    fig, ax = _axes(ax)
    for name, values in result.signals.items():
        ax.plot(result.t, values, label=name)
    if "t_cmd" in result.meta:
        ax.axvline(result.meta["t_cmd"], color="0.5", ls=":", lw=0.8, label=f"command at {result.meta['t_cmd']:g} s")
    ax.set(xlabel="t [s]", ylabel="signal [SI units, rad]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


@register_view(LinearLoop)
def nichols_view(result: LinearLoop, *, ax: Any = None, omega: np.ndarray | None = None) -> Any:
    """Nichols chart (open-loop phase [deg] vs gain [dB]) of the loop broken at each break point.

    ``omega`` [rad/s] defaults to 200 log-spaced frequencies over 1e-2..1e2 rad/s.
    """
    fig, ax = _axes(ax)
    w = np.logspace(-2, 2, 200) if omega is None else np.asarray(omega)
    for point in break_points(result):
        resp = control.frequency_response(result.loop_gain(point), w)
        h = np.asarray(resp.complex).ravel()
        phase = np.rad2deg(np.unwrap(np.angle(h)))
        # shift by whole turns so that the phase at the gain crossover lies in (-360, 0] deg
        phase -= 360.0 * np.ceil(phase[np.argmin(np.abs(np.abs(h) - 1.0))] / 360.0)
        ax.plot(phase, 20 * np.log10(np.abs(h)), label=f"broken at {point}")
    ax.plot(-180.0, 0.0, "r+", ms=12, mew=2, label="critical point (-180 deg, 0 dB)")
    ax.set(xlabel="open-loop phase [deg]", ylabel="open-loop gain [dB]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


@register_view(control.StateSpace)
def poles_view(result: Any, *, ax: Any = None, region: tuple[float, float, float] | None = None,
               damping: tuple[float, ...] = (0.1, 0.3, 0.5, 0.7)) -> Any:
    """Poles of a state-space system (Re, Im in rad/s, equal scales) with lines of constant damping.

    ``region`` = (zeta_min [-], sigma_max [rad/s], omega_max [rad/s]) draws the pole region's boundary.
    """
    fig, ax = _axes(ax, (5.0, 5.0))
    lam = eigenvalues(result)
    ax.plot(lam.real, lam.imag, "x", ms=6, label=f"poles ({lam.size})")
    r = 1.1 * max(1.0, float(np.max(np.abs(lam)))) if lam.size else 1.0
    for k, z in enumerate(damping):
        ray = np.array([0.0, r])
        for sign in (1, -1):
            ax.plot(-ray * z, sign * ray * np.sqrt(1 - z**2), color="0.7", lw=0.6,
                    label="damping " + ", ".join(f"{d:g}" for d in damping) if (k, sign) == (0, 1) else None)
    if region is not None:
        zeta, sigma, omega = region
        ray = np.array([0.0, r])
        ax.plot(-ray * zeta, ray * np.sqrt(1 - zeta**2), "k--", lw=1, label=f"region: damping >= {zeta:g}")
        ax.plot(-ray * zeta, -ray * np.sqrt(1 - zeta**2), "k--", lw=1)
        ax.axvline(sigma, color="k", ls=":", lw=1, label=f"region: Re <= {sigma:g} rad/s")
        phi = np.linspace(np.pi / 2, 3 * np.pi / 2, 200)
        ax.plot(omega * np.cos(phi), omega * np.sin(phi), "k-.", lw=1, label=f"region: |s| <= {omega:g} rad/s")
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set(xlabel="Re s [rad/s]", ylabel="Im s [rad/s]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    return fig


@register_view(SampleSet)
def exceedance_view(result: SampleSet, *, ax: Any = None) -> Any:
    """Empirical exceedance probability P(X > x) (log scale) of every quantity over its value [SI]."""
    fig, ax = _axes(ax)
    for name in result.samples:
        x, log10_p = exceedance_curve(np.asarray(result[name], dtype=float))
        ax.plot(x, 10.0**log10_p, ".-", ms=2, label=f"{name} ({x.size} valid samples)")
    ax.set_yscale("log")
    ax.set(xlabel="value x [SI units]", ylabel="P(X > x) [-]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig

