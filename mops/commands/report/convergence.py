"""The min-max value over the evaluations of each step, with the best feasible value so far."""

from __future__ import annotations

from typing import Any

import numpy as np

from mops.commands.report.style import STEP_COLOURS
from mops.record.reader import RunFolder

__all__ = ["convergence_series", "convergence_figure"]


def convergence_series(folder: RunFolder) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]:
    """Per step with recorded evaluations: (step, evaluation number within the step, min-max value,
    best feasible min-max value so far (inf before the first feasible)); NaN where not computed."""
    by_step: dict[str, list] = {}
    for e in folder.evaluations:
        by_step.setdefault(e.step, []).append(e)
    tol = {s.name: s.feas_tol for s in folder.steps}
    out = []
    for name, es in by_step.items():
        mm = np.array([np.nan if e.minmax is None else e.minmax for e in es], dtype=float)
        feasible = np.array([e.max_violation is not None and e.max_violation <= tol.get(name, 1e-6) for e in es])
        best = np.fmin.accumulate(np.where(feasible & np.isfinite(mm), mm, np.inf))
        out.append((name, np.arange(1, len(es) + 1), mm, best))
    return out


def convergence_figure(folder: RunFolder) -> Any:
    """A plotly figure of the min-max value over the evaluations of each step (log axis), the best
    feasible value so far and the line at 1.

    Parameters
    ----------
    folder : RunFolder
        The run folder (finished or half-finished).

    Returns
    -------
    plotly.graph_objects.Figure
    """
    import plotly.graph_objects as go

    fig = go.Figure()
    for i, (name, k, mm, best) in enumerate(convergence_series(folder)):
        colour = STEP_COLOURS[i % len(STEP_COLOURS)]
        fig.add_scatter(x=k, y=np.where(mm > 0, mm, np.nan), mode="markers", marker={"size": 4, "color": colour},
                        opacity=0.5, name=f"{name}: each evaluation")
        fig.add_scatter(x=k, y=np.where(np.isfinite(best), best, np.nan), mode="lines",
                        line={"shape": "hv", "color": colour},
                        name=f"{name}: best feasible so far")
    fig.add_hline(y=1.0, line={"color": "#d62728", "width": 1})
    fig.add_scatter(x=[None], y=[None], mode="lines", line={"color": "#d62728"},
                    name="min-max value 1 (every objective met)")
    fig.update_layout(title="Convergence", xaxis_title="evaluation within step [-]",
                      yaxis={"title": "min-max value (max scaled objective) [-]", "type": "log"}, height=420)
    return fig
