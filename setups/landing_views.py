"""Views of the autoland landing analyses (:mod:`setups.autoland_landing`), registered on import.

* :func:`nominal_landing_view` (results of ``nominal``): the nominal landing's time histories, as the
  thesis's Figs. 6.15 and 6.16: heights, sink rate and its flare command, pitch and its reference,
  throttle command and position, surfaces, modes;
* :func:`touchdown_view` (results of ``monte_carlo``): touchdown scatter (distance against sink rate)
  with the certification limits, and the exceedance curves P(X > x) (or P(X < x) for the lower limits)
  of XTD, VZTD and HTP60 with the forbidden regions shaded and the 1e-6 line (thesis Fig. 6.18;
  limits of docs/models/autoland.md sec. 1);
* :func:`landing_histories_view` (:class:`~setups.autoland_landing.LandingHistories`, the landings
  ``mops assess`` re-simulates): the logged time histories of each landing, labelled (seed, index),
  in the panels of the nominal landing plus the lateral track.

Each is ``view(result, *, ax=None) -> Figure`` (:func:`mops.registry.register_view`); given ``ax``
it draws the main panel (heights, or the scatter) into it.
"""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from criteria.montecarlo import exceedance_curve, valid_values
from criteria.types import SampleSet, TimeResponse
from mops.api import register_view
from setups.autoland_landing import LandingHistories, monte_carlo, nominal

__all__ = ["nominal_landing_view", "touchdown_view", "landing_histories_view", "LIMITS"]

LIMITS = {"x_td": (60.0, 900.0), "vz_td": (None, 3.05), "htp60": (0.0, None)}
"""Certification limits [m, m/s, m] (lower, upper) of docs/models/autoland.md sec. 1."""
_PANELS = (("height [m]", ("h", "true_h_radio")),
           ("vertical speed [m/s]", ("true_h_dot", "ctrl_h_dot_cmd", "ctrl_h_dot_rwy")),
           ("pitch [rad]", ("theta", "ctrl_theta_ref")), ("throttle [rad]", ("cmd_dth1_c", "thr1")),
           ("surfaces [rad]", ("dT", "dA", "dR")), ("mode [-]", ("ctrl_flare", "ctrl_retard", "touched")))


def _panel(ax: Any, r: TimeResponse, label: str, signals: tuple[str, ...]) -> None:
    for s in signals:
        if s in r.signals:
            ax.plot(r.t, r[s], lw=1, label=s)
    ax.set(ylabel=label)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")


@register_view(nominal)
def nominal_landing_view(result: TimeResponse, *, ax: Any = None) -> Any:
    """The nominal landing's time histories over t [s] (module doc; SI units, rad)."""
    if ax is not None:
        _panel(ax, result, *_PANELS[0])
        ax.set(xlabel="t [s]")
        return ax.figure
    fig, axes = plt.subplots(len(_PANELS), 1, figsize=(7.0, 11.0), sharex=True, layout="constrained")
    for a, (label, signals) in zip(axes, _PANELS):
        _panel(a, result, label, signals)
        a.set(xlabel="t [s]")
    meta = result.meta
    fig.suptitle(f"nominal landing: XTD {meta.get('XTDnom', np.nan):.0f} m, VZTD {meta.get('VZTDnom', np.nan):.2f} m/s",
                 fontsize=10)
    return fig


def _scatter(ax: Any, result: SampleSet) -> None:
    ok = ~np.asarray(result.failed, dtype=bool) if result.failed is not None else np.ones(len(result), bool)
    ax.plot(result["x_td"][ok], result["vz_td"][ok], ".", ms=3, label=f"{int(ok.sum())} landings")
    for x in LIMITS["x_td"]:
        ax.axvline(x, color="r", ls="--", lw=0.8)
    ax.axhline(LIMITS["vz_td"][1], color="r", ls="--", lw=0.8, label="limits")
    ax.set(xlabel="touchdown distance XTD [m]", ylabel="sink rate VZTD [m/s]",
           title=f"touchdowns; failed: {int((~ok).sum())}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


@register_view(monte_carlo)
def touchdown_view(result: SampleSet, *, ax: Any = None) -> Any:
    """Touchdown scatter and exceedance curves with the limits (module doc)."""
    if ax is not None:
        _scatter(ax, result)
        return ax.figure
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 8.0), layout="constrained")
    _scatter(axes[0, 0], result)
    for a, (name, unit) in zip(axes.flat[1:], (("x_td", "m"), ("vz_td", "m/s"), ("htp60", "m"))):
        x = valid_values(result, name, minimum=1)
        low, high = LIMITS[name]
        if high is not None:
            xs, lp = exceedance_curve(x)
            a.plot(xs, 10.0**lp, ".-", ms=2, label=f"P({name} > x)")
            a.axvspan(high, max(high, xs.max()) * 1.2 + 1.0, color="r", alpha=0.1, label=f"beyond {high:g} {unit}")
        if low is not None:
            xs, lp = exceedance_curve(-x)
            a.plot(-xs, 10.0**lp, ".-", ms=2, label=f"P({name} < x)")
            a.axvspan(min(low, -xs.max()) - abs(low) * 0.2 - 1.0, low, color="r", alpha=0.1,
                      label=f"below {low:g} {unit}")
        a.axhline(1e-6, color="k", ls=":", lw=0.8, label="1e-6")
        a.set_yscale("log")
        a.set(xlabel=f"{name} [{unit}]", ylabel="probability [-]", ylim=(1e-7, 1.5))
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=7)
    return fig


_HISTORY_PANELS = (*_PANELS[:5], ("lateral [m, rad]", ("y", "phi")))


@register_view(LandingHistories)
def landing_histories_view(result: LandingHistories, *, ax: Any = None) -> Any:
    """The logged time histories [SI units, rad] of each landing over t [s], one colour per landing
    labelled (seed, index); given ``ax``, the first panel alone."""
    panels = [(label, [s for s in signals if s in result.histories]) for label, signals in _HISTORY_PANELS]
    panels = [(label, signals) for label, signals in panels if signals][: None if ax is None else 1]
    if ax is None:
        fig, axes = plt.subplots(len(panels), 1, figsize=(8.0, 2.0 * len(panels) + 1.0), sharex=True,
                                 layout="constrained", squeeze=False)
        axes = list(axes[:, 0])
    else:
        fig, axes = ax.figure, [ax]
    styles = ("-", "--", ":", "-.")
    for a, (label, signals) in zip(axes, panels):
        for k, i in enumerate(result.indices):
            for j, s in enumerate(signals):
                a.plot(result.t, result.histories[s][k], styles[j % len(styles)], color=f"C{k % 10}", lw=0.8,
                       label=f"({result.seed}, {i})" if j == 0 else None)
        a.set(ylabel=f"{label}\n{', '.join(signals)}", xlabel="t [s]")
        a.grid(alpha=0.3)
    axes[0].legend(fontsize=6, ncol=5, title="(seed, index); line style: signal order", title_fontsize=6)
    return fig

