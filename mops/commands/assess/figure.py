"""The exceedance panels of an assessment (thesis Fig. 6.18), one per quantity."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from mops.commands.assess.normal import Assessment
from mops.commands.assess.subset import shown_verdict
from mops.runfile import AssessmentConfig, AssessQuantityConfig

__all__ = ["exceedance_figure", "FIGURE_DPI", "FIGURE_WIDTH_IN", "FIGURE_FONT_PT"]

GRID = 200  # points of the normal model's exceedance line
GPD_POINTS = 25  # probabilities of the GPD tail estimate's curve
FIGURE_DPI = 110  # resolution of the PNGs [dots per inch]
FIGURE_WIDTH_IN = 8.0  # width of the exceedance figure [in]: 880 px, shown at about 800 px in the docs
FIGURE_FONT_PT = 10.0  # tick and label font size of the exceedance figure [pt]: at least 9 pt at 800 px


def _display_unit(unit: str) -> tuple[float, str]:
    """(factor, unit) a quantity in ``unit`` is drawn in: angles in degrees, the rest as given."""
    return (180.0 / np.pi, "deg") if unit == "rad" else (1.0, unit)



def _gpd_curve(block: AssessmentConfig, result: Any, q: AssessQuantityConfig,
               bottom: float) -> tuple[list[float], list[float]]:
    """The GPD tail estimate as a curve: (limit x [unit of the quantity], its probability P [-]) for P from
    0.1 down to ``bottom``, by the block's ``tail`` statistic; probabilities it cannot fit are left out."""
    xs, ps = [], []
    for p in np.logspace(-1.0, np.log10(bottom), GPD_POINTS):
        try:
            xs.append(float(block.statistics.call("tail", result, q.sample, probability=float(p), side=q.side)))
        except (ValueError, RuntimeError):
            continue
        ps.append(float(p))
    return xs, ps



def _panel(ax: Any, block: AssessmentConfig, result: Any, row: Mapping[str, Any],
           subset: Mapping[str, Any] | None = None) -> None:
    """One exceedance panel (thesis Fig. 6.18): P(X > x) (P(X < x) for a lower limit) against x, log
    scale, the empirical curve, the normal model, the GPD tail estimate with its interval at the
    quantity's probability, the forbidden region, the limit, the probability line; with a ``subset`` row
    (:func:`mops.commands.assess.subset.assess_subset`) its levels (P(X beyond the level's value) = p0^j),
    its estimate at the limit with the 95 % bound and its verdict in the title. Angles are drawn in degrees;
    the legend stands right of the axes."""
    q = block.quantities[row["quantity"]]
    f, unit = _display_unit(q.unit)
    x = np.asarray(result[q.sample], dtype=float)
    x = x[np.isfinite(x)]
    upper = q.side == "upper"
    xs, lp = block.statistics.call("curve", x if upper else -x)
    xs = xs if upper else -xs
    sign = ">" if upper else "<"
    ax.plot(f * xs, 10.0**lp, ".", ms=2, label=f"{x.size} landings", gid="empirical")
    marks = [v for v in (row["normal"], row["gpd"], q.limit) if v is not None and np.isfinite(v)]
    lo, hi = min(x.min(), *marks), max(x.max(), *marks)
    pad = 0.08 * (hi - lo) or 1.0
    grid = np.linspace(lo - pad, hi + pad, GRID)
    ax.plot(f * grid, [block.statistics.call("exceedance", result, q.sample, limit=float(g), side=q.side)
                       for g in grid], "-", lw=1, color="C1", label="normal model", gid="normal_model")
    bottom = q.probability / 10.0
    if subset is not None:
        xs_l = [lv["value"] for lv in subset["levels"]]  # the last at the limit unless bounded
        ps_l = np.cumprod([lv["p_conditional"] for lv in subset["levels"]]).tolist()
        ax.plot(f * np.asarray(xs_l), ps_l, "s-", ms=3, lw=0.8, color="C3",
                label=f"subset simulation, {subset['landings']} landings", gid="subset")
        ax.plot([f * q.limit], [subset["p95"]], "v", color="C3", ms=6,
                label=f"95 % bound {subset['p95']:.2g}" + (" (bounded)" if subset["bounded"] else ""), gid="subset_p95")
        bottom = min(bottom, subset["p95"] / 3.0, *(p / 3.0 for p in ps_l))
        lo, hi = min(lo, *xs_l), max(hi, *xs_l)
        pad = 0.08 * (hi - lo) or 1.0
    if row["gpd"] is not None:
        gx, gp = _gpd_curve(block, result, q, bottom)
        ax.plot(f * np.asarray(gx), gp, "-.", lw=1.2, color="C2", label="GPD tail fit", gid="gpd_curve")
        iv = row["gpd_interval"]
        ax.plot([f * row["gpd"]], [q.probability], "D", ms=5, color="C2",
                label=f"GPD limit {f * row['gpd']:.4g} {unit}", gid="gpd_limit")
        if iv:
            ax.axvspan(f * iv[0], f * iv[1], color="C2", alpha=0.15, gid="gpd_interval",
                       label=f"GPD limit, 90 % interval\n[{f * iv[0]:.4g}, {f * iv[1]:.4g}] {unit}")
    if row["normal"] is not None:
        ax.axvline(f * row["normal"], color="C1", ls="--", lw=1, label=f"normal limit {f * row['normal']:.4g} {unit}",
                   gid="normal_limit")
    region = (q.limit, hi + pad) if upper else (lo - pad, q.limit)
    ax.axvspan(f * region[0], f * region[1], color="r", alpha=0.12,
               label=f"forbidden ({sign} {f * q.limit:.4g} {unit})", gid="forbidden")
    ax.axvline(f * q.limit, color="r", lw=1.2, label=f"limit {f * q.limit:.4g} {unit}", gid="limit")
    ax.axhline(q.probability, color="k", ls=":", lw=1, label=f"P = {q.probability:g}", gid="probability")
    ax.set_yscale("log")
    ax.set(xlabel=f"{q.description or q.sample} [{unit}]", ylabel=f"P({q.sample} {sign} x) [-]",
           ylim=(bottom, 1.5), xlim=(f * (lo - pad), f * (hi + pad)))
    verdict = f"normal model {'met' if row['met'] else 'NOT MET'}"
    if subset is not None and subset.get("verdict"):
        verdict += f", subset simulation {shown_verdict(subset['verdict'])}"
    ax.set_title(f"{q.description or row['quantity']}: {verdict}", fontsize=FIGURE_FONT_PT)
    ax.xaxis.label.set_fontsize(FIGURE_FONT_PT)
    ax.yaxis.label.set_fontsize(FIGURE_FONT_PT)
    ax.tick_params(labelsize=FIGURE_FONT_PT)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=FIGURE_FONT_PT - 1, loc="center left", bbox_to_anchor=(1.02, 0.5), frameon=False)



def exceedance_figure(assessment: Assessment) -> Any:
    """The exceedance panels of every quantity in one figure (thesis Fig. 6.18), one below the other,
    ``FIGURE_WIDTH_IN`` wide."""
    import matplotlib.pyplot as plt

    k = len(assessment.rows)
    fig, axes = plt.subplots(k, 1, figsize=(FIGURE_WIDTH_IN, 3.1 * k + 0.4), layout="constrained", squeeze=False)
    for ax, row in zip(axes[:, 0], assessment.rows, strict=True):
        _panel(ax, assessment.block, assessment.result, row, assessment.subset.get(row["quantity"]))
    fig.suptitle(f"{assessment.run}: {assessment.landings} landings, seed {assessment.seed}, step {assessment.step}",
                 fontsize=FIGURE_FONT_PT + 1)
    return fig
