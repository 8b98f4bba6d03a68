"""The report's interactive parallel coordinates (plotly) over the tunables and the worst-case scaled criteria,
and the ranges brushed on them."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from mops.commands.explore import axes, axis_table, worst_case
from mops.commands.report.style import STEP_COLOURS
from mops.commands.report.tables import axis_label, run_state
from mops.record.reader import RunFolder

__all__ = ["parallel_coordinates", "brushed_ranges", "PARCOORDS_FONT_PX"]

PARCOORDS_FONT_PX = 16  # text size of the plotly figure [px]: 9.6 pt when its 1000 px PNG is shown 800 px wide


def parallel_coordinates(folder: RunFolder) -> Any:
    """A plotly parallel-coordinates figure over the tunables and the worst-case scaled criteria: the
    recorded history (light grey), each step's result (coloured, drawn over the history) and the
    reference line at 1 (red); the colour bar names every line.

    Parameters
    ----------
    folder : RunFolder
        The run folder (finished or half-finished).

    Returns
    -------
    plotly.graph_objects.Figure
        The figure (write it with ``write_html``).
    """
    import plotly.graph_objects as go

    steps = folder.steps
    names = axes(folder)
    tunables = folder.config.tunables
    history = axis_table(folder, names=names)
    results = np.array([[s.values.get(n, np.nan) if n in tunables else worst_case(s.criteria).get(n, np.nan)
                         for n in names] for s in steps]).reshape(-1, len(names))
    # the line at 1 on every criterion axis, through the last step's tunables (or the start values)
    at = steps[-1].values if steps else {n: t.start for n, t in tunables.items()}
    reference = np.array([[at[n] if n in tunables else 1.0 for n in names]])
    values = np.vstack([history, results, reference])
    # plotly draws lines of larger colour values over smaller ones: history 0, steps 1.., the line at 1 last
    colour = np.concatenate([np.zeros(len(history)), 1.0 + np.arange(len(steps)), [len(steps) + 1.0]])
    palette = ["#d9d9d9", *[STEP_COLOURS[i % len(STEP_COLOURS)] for i in range(len(steps))], "#d62728"]
    n = len(palette)
    scale = [[(k + edge) / n, c] for k, c in enumerate(palette) for edge in (0, 1)]  # one band per line kind
    dims = []
    for j, name in enumerate(names):
        col = values[:, j]
        if name in tunables:
            dims.append(_tunable_axis(folder, name, col))
            continue
        # each criterion axis spans 0 to twice the worst step result (at least 2); worse designs are
        # drawn at the top, designs of steps without the criterion just below 0 ("not in step")
        top = max(2.0, 2.0 * float(np.nanmax(results[:, j], initial=0.0)))
        absent = -0.08 * top
        clipped = bool((col[np.isfinite(col)] > top).any())
        ticks = [absent, 0.0, 0.5 * top, 1.0, top] if top > 2.0 else [absent, 0.0, 0.5, 1.0, 1.5, 2.0]
        dims.append({"name": name, "label": axis_label(folder, name) + " [-]" + (" (worse at top)" if clipped else ""),
                     "values": np.where(np.isfinite(col), np.minimum(col, top), absent), "range": [absent, top],
                     "tickvals": ticks, "ticktext": ["not in step" if t == absent else "1 (limit)" if t == 1.0
                                                     else f"{t:.3g}" for t in ticks]})
    labels = ["history", *[f"step {s.name}" for s in steps], "c^ = 1"]
    fig = go.Figure(go.Parcoords(
        line={"color": colour, "colorscale": scale, "cmin": -0.5, "cmax": n - 0.5, "showscale": True,
              "colorbar": {"tickvals": list(range(n)), "ticktext": labels, "title": {"text": "line"}}},
        dimensions=dims, labelangle=-15, labelfont={"size": PARCOORDS_FONT_PX},
        tickfont={"size": PARCOORDS_FONT_PX}, rangefont={"size": PARCOORDS_FONT_PX}))
    note = run_state(folder)
    fig.update_layout(title=f"Run {folder.name}: tunables and worst-case scaled criteria c^ (c^ <= 1: met)"
                      + (f"<br><sub>{note}</sub>" if note else ""), margin={"t": 150},
                      font={"size": PARCOORDS_FONT_PX})
    return fig


def _tunable_axis(folder: RunFolder, name: str, col: np.ndarray) -> dict[str, Any]:
    """A tunable's axis over its bounds; a log-scale tunable on a log axis (ticks at its values)."""
    t = folder.config.tunables[name]
    if t.scale != "log":
        return {"name": name, "label": axis_label(folder, name), "values": col, "range": [t.lower, t.upper]}
    ticks = [v for v in 10.0 ** np.arange(np.floor(np.log10(t.lower)), np.ceil(np.log10(t.upper)) + 1)
             if t.lower <= v <= t.upper] or [t.lower, t.upper]
    return {"name": name, "label": axis_label(folder, name) + " (log)", "values": np.log10(col),
            "range": [np.log10(t.lower), np.log10(t.upper)], "tickvals": list(np.log10(ticks)),
            "ticktext": [f"{v:g}" for v in ticks]}


def brushed_ranges(folder: RunFolder, dimensions: Sequence[Any]) -> dict[str, tuple[float, float]]:
    """The ranges brushed on the axes of :func:`parallel_coordinates`, as :func:`mops.commands.explore.select`
    takes them.

    Parameters
    ----------
    folder : RunFolder
        The run folder the figure shows.
    dimensions
        The figure's ``data[0].dimensions`` (each with ``name`` and, where brushed, ``constraintrange``).

    Returns
    -------
    dict
        ``{axis: (low, high)}``: tunables in their units (log axes converted back), criteria as scaled
        values, a range reaching an axis's top open upwards (worse designs are drawn there).
    """
    tunables = folder.config.tunables
    ranges = {}
    for d in dimensions:
        brushed = d.constraintrange
        if brushed is None or d.name is None:
            continue
        low, high = (brushed[0] if isinstance(brushed[0], (list, tuple)) else brushed)[:2]
        if d.name in tunables and tunables[d.name].scale == "log":
            low, high = 10.0**low, 10.0**high
        elif d.name not in tunables and high >= d.range[1]:
            high = np.inf
        ranges[d.name] = (float(low), float(high))
    return ranges
