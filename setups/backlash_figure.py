"""The thesis's Fig. 6.16 for this plant: glide-path tracking and throttle with and without TECS's throttle
backlash compensation (``tecs_bl_comp`` 1 / 0) on the nominal approach, same seed, same disturbances.

Each row is one plant: a throttle dead band ``throttle_backlash`` [deg] with the compensation's assumed
width ``tecs_bl_width`` set to it, in turbulence and sensor noise (the approach of seed ``--seed``) or in
calm air. Left: the ILS antenna's height above the beam [m] over the distance to the threshold [m];
right: the throttle behind the dead band ``thr1`` [deg]. The SCA and TECS gains are those of the
committed results (:data:`FIXED_FROM`, :func:`held_gains`); the glide slope at its law defaults. Printed per row and
compensation: the RMS height off the beam [m] and dTHR, the mean absolute rate of ``thr1`` [rad/s]
(:func:`criteria.landing.activity`), both after ``--after`` s (docs/autoland-setups.md, "Throttle
backlash compensation").

    python -m setups.backlash_figure --out docs/backlash_compensation.png
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
import numpy as np  # noqa: E402

from criteria.landing import activity  # noqa: E402
from criteria.types import TimeResponse  # noqa: E402
from models.environment.units import DEG  # noqa: E402
from mops.api import Case, result_tunables  # noqa: E402
from setups.autoland_landing import approach  # noqa: E402

__all__ = ["Plant", "PLANTS", "FIXED_FROM", "SHOWN_WIDTH_IN", "held_gains", "fly", "tracking", "backlash_view",
           "main"]

FIXED_FROM = ("setups/results/sca_lateral.result.json", "setups/results/sca_longitudinal.result.json",
              "setups/results/tecs.result.json")
"""Committed results whose tunables the approaches fly (the tuned SCA and TECS), paths from the repository root."""
_ROOT = Path(__file__).resolve().parents[1]


def held_gains() -> dict[str, float]:
    """The tunables [physical units] of the last step of each :data:`FIXED_FROM` file, later files overriding
    earlier ones."""
    gains: dict[str, float] = {}
    for name in FIXED_FROM:
        gains.update(result_tunables(_ROOT / name))
    return gains


@dataclass(frozen=True)
class Plant:
    """One row of the figure: a throttle dead band ``band_deg`` [deg] (the compensation assumes the
    same width) flown in ``sim`` (``turbulence`` or ``calm``, :data:`setups.autoland_landing.APPROACH_SIMS`)."""

    band_deg: float
    sim: str

    @property
    def label(self) -> str:
        """The row's title, e.g. ``dead band 0.3 deg, turbulence``."""
        return f"dead band {self.band_deg:g} deg, {'turbulence' if self.sim == 'turbulence' else 'calm air'}"


PLANTS = (Plant(0.3, "turbulence"), Plant(1.0, "turbulence"), Plant(2.0, "calm"))
"""The nominal plant (0.3 deg, docs/models/rcam.md sec. 6) as the thesis's figure flies it, a wider band in
turbulence, and the widest band the law's bounds allow in calm air (where the uncompensated path wanders)."""


def fly(plants: Sequence[Plant], *, duration: float, x_start: float, seed: int) -> list[tuple[TimeResponse, TimeResponse]]:
    """(compensated, uncompensated) nominal approaches per plant, ``duration`` [s] from runway x
    ``x_start`` [m], the disturbances of Monte Carlo sample 0 of ``seed``."""
    out, held = [], held_gains()
    for plant in plants:
        band = {**held, "throttle_backlash": plant.band_deg * DEG, "tecs_bl_width": plant.band_deg * DEG}
        pair = approach([{**band, "tecs_bl_comp": 1.0}, {**band, "tecs_bl_comp": 0.0}], [Case("nominal")] * 2,
                        sim=plant.sim, duration=duration, x_start=x_start, seed=seed)
        for r in pair:
            if isinstance(r, Exception):
                raise r
        out.append((pair[0], pair[1]))
    return out


def tracking(r: TimeResponse, after: float) -> tuple[float, float]:
    """(RMS height above the beam [m], dTHR [rad/s]) of an approach after ``after`` [s]."""
    keep = r.t >= after
    return float(np.sqrt(np.mean(np.asarray(r["gs_height"])[keep] ** 2))), activity(r, "thr1", after=after)


SHOWN_WIDTH_IN = 8.0
"""Width [in] the figure is drawn at: at 100 dpi the 800 px it is shown at in the docs, so its font
sizes are the sizes a reader sees."""
STYLE = {"font.size": 10, "xtick.labelsize": 9, "ytick.labelsize": 9, "legend.fontsize": 9, "axes.titlesize": 10}


def backlash_view(plants: Sequence[Plant], flights: Sequence[tuple[TimeResponse, TimeResponse]], *,
                  after: float) -> Figure:
    """Figure: per plant, height above the beam [m] and throttle [deg] over the distance to the
    threshold [m] (decreasing to the right, as the aircraft flies), the compensated approach solid, the
    uncompensated dotted (as the thesis's Fig. 6.16); the RMS and dTHR of both in the panel titles, the
    line styles in one legend below the panels."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(len(plants), 2, figsize=(SHOWN_WIDTH_IN, 2.4 * len(plants) + 0.6), squeeze=False,
                                 sharex=True, layout="constrained")
        for (ax_h, ax_t), plant, pair in zip(axes, plants, flights):
            (rms_on, d_on), (rms_off, d_off) = (tracking(r, after) for r in pair)
            for r, style, name in zip(pair, ("-", ":"), ("compensated", "not compensated")):
                keep = r.t >= after
                distance = -np.asarray(r["x"])[keep]  # runway x is negative before the threshold
                ax_h.plot(distance, np.asarray(r["gs_height"])[keep], style, color="C0", lw=1.2, label=name)
                ax_t.plot(distance, np.asarray(r["thr1"])[keep] / DEG, style, color="C1", lw=1.2, label=name)
            ax_h.set(ylabel="above beam [m]", title=f"{plant.label}\nRMS {rms_on:.2f} m / {rms_off:.2f} m")
            ax_t.set(ylabel="throttle thr1 [deg]", title=f"{plant.label}\ndTHR {d_on:.2g} / {d_off:.2g} rad/s")
            for a in (ax_h, ax_t):
                a.grid(alpha=0.3)
        axes[0, 0].invert_xaxis()  # shared by every panel: the threshold on the right
        for a in axes[-1]:
            a.set(xlabel="distance to threshold [m]")
        handles = [plt.Line2D([], [], color="k", ls=ls, lw=1.2) for ls in ("-", ":")]
        fig.legend(handles, ["compensated (first number)", "not compensated (second)"], loc="outside lower center",
                   ncol=2)
        fig.suptitle("TECS throttle backlash compensation, nominal approach (thesis Fig. 6.16)")
    return fig


def main(argv: Sequence[str] | None = None) -> int:
    """Fly the :data:`PLANTS`, print the table, write the figure to ``--out``."""
    ap = argparse.ArgumentParser(prog="python -m setups.backlash_figure", description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="figure file (.png, .svg, .pdf)")
    ap.add_argument("--duration", type=float, default=75.0, help="simulated time [s] (default 75)")
    ap.add_argument("--x-start", type=float, default=-5500.0, help="runway x of the start [m] (default -5500)")
    ap.add_argument("--seed", type=int, default=5, help="seed of the turbulence and noise (default 5)")
    ap.add_argument("--after", type=float, default=10.0, help="statistics and plots after this time [s] (default 10)")
    args = ap.parse_args(argv)
    if not args.after < args.duration:
        ap.error(f"--after {args.after} s must be shorter than --duration {args.duration} s")
    flights = fly(PLANTS, duration=args.duration, x_start=args.x_start, seed=args.seed)
    print(f"{'plant':34s} {'RMS on':>8s} {'RMS off':>8s} {'dTHR on':>9s} {'dTHR off':>9s} {'on/off':>7s}")
    for plant, (on, off) in zip(PLANTS, flights):
        (rms_on, d_on), (rms_off, d_off) = tracking(on, args.after), tracking(off, args.after)
        ratio = d_on / d_off if d_off > 0 else float("inf")
        print(f"{plant.label:34s} {rms_on:8.2f} {rms_off:8.2f} {d_on:9.5f} {d_off:9.5f} {ratio:7.2f}")
    fig = backlash_view(PLANTS, flights, after=args.after)
    fig.savefig(args.out, dpi=100)
    print(f"figure: {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
