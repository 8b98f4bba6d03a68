"""Generic run reports: criteria tables, parallel coordinates (plotly HTML), matplotlib PNGs.

``write_report(run_dir)`` reads the run folder through :class:`mops.record.reader.RunFolder` and writes
``report/``:

* ``criteria.md``: the steps (evaluations, wall time, min-max at start and result, time per
  analysis: :func:`steps_table`), then a table per step (set-up, criterion, case, role, unit, raw
  value, scaled value, demand, status);
* ``parallel_coordinates.html``: plotly parallel coordinates over the tunables and the worst-case
  scaled value of each criterion (max over cases), one line per step result drawn over the recorded
  history, and the reference line at 1 (every criterion exactly satisfied); it loads
  ``plotly.min.js`` from beside it (written once), so it opens offline;
* ``scaled_criteria.png``: worst-case scaled criteria per step with the line at 1;
* ``convergence.png``: min-max value over the evaluations of each step with the best feasible so far;
* ``worst_case.md``: the rounds of the steps' worst-case loops and their final checks (docs/worst-case.md);
* the figures the run file names under ``report.figures`` (plug-ins, see :mod:`mops.registry`).

* ``index.html``: one page with the step summary, the parallel coordinates and the convergence.

Every file is written atomically (temporary file, then rename). :class:`LiveReport` rewrites
``criteria.md``, ``parallel_coordinates.html`` and ``index.html`` (which then reloads itself) during
``mops run``; a half-finished run's report says so.
"""

from __future__ import annotations

import importlib
import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mops import registry
from mops.commands.explore import axes, axis_groups, axis_table, scaled_names, worst_case
from mops.record.reader import RecordedEvaluation, RunFolder, Step
from mops.commands.worst import rounds_table

__all__ = ["write_report", "worst_case", "criteria_table", "steps_table", "parallel_coordinates",
           "grouped_parallel_coordinates", "grouped_parallel_png", "convergence_figure", "brushed_ranges",
           "evaluations_table", "LiveReport"]

_ROLE_MARK = {"objective": "obj", "inequality": "ineq", "equality": "eq", "passive": "pass"}


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.5g}"
    return str(v)


def criteria_table(step: Step) -> str:
    """A markdown table of one step's criteria (status judged with the step's feasibility tolerance).

    Parameters
    ----------
    step : Step
        A completed step of a run folder.

    Returns
    -------
    str
        Markdown: header, tunables and one row per criterion and case.
    """
    head = "| set-up | criterion | case | role | unit | value | scaled | demand | status |\n|---|---|---|---|---|---|---|---|---|\n"
    rows = []
    for c in step.criteria:
        demand = c.target if c.role == "equality" else (c.demand if c.role == "inequality" else None)
        rows.append(f"| {c.setup} | {c.name} | {c.case} | {_ROLE_MARK[c.role]} | {c.unit} | "
                    f"{_fmt(c.value)} | {_fmt(c.scaled)} | {_fmt(demand)} | {c.status(step.feas_tol)} |")
    tun = ", ".join(f"{k} = {v:.6g}" for k, v in step.values.items())
    return (f"## Step {step.name} ({step.solver}, {step.nfev} evaluations)\n\n"
            f"min-max value: {_fmt(step.minmax)}; max constraint violation: {_fmt(step.max_violation)}; "
            f"{step.message}\n\nTunables: {tun}\n\n" + head + "\n".join(rows) + "\n")


def steps_table(steps: Sequence[Step]) -> str:
    """A markdown table of the steps: solver, evaluations, wall time, min-max value (and largest
    constraint violation) at the step's start and at its result, and where the time went (the
    analyses' wall times, from ``timings``; "-" where the run did not record them)."""
    head = ("| step | solver | evaluations | wall time [s] | min-max start -> result | max violation start -> result "
            "| time per analysis [s] |\n|---|---|---|---|---|---|---|\n")
    rows = []
    for s in steps:
        t, start = s.timings or {}, s.data.get("start") or {}
        spent = sorted(((a["seconds"], n) for n, a in (t.get("analyses") or {}).items() if a["pairs"]), reverse=True)
        where = ", ".join(f"{n} {sec:.1f}" for sec, n in spent) + (
            f", criteria {t.get('criteria_s', 0.0):.1f}, other {t['other_s']:.1f}" if t else "")
        rows.append(f"| {s.name} | {s.solver} | {s.nfev} | {_fmt(t.get('wall_s'))} | "
                    f"{_fmt(start.get('minmax'))} -> {_fmt(s.minmax)} | {_fmt(start.get('max_violation'))} -> "
                    f"{_fmt(s.max_violation)} | {where or '-'} |")
    return head + "\n".join(rows) + "\n"


def _atomic_write(path: Path, data: str | bytes) -> Path:
    """Write ``path`` through a temporary file in the same folder and a rename: a reader (a browser
    refreshing the live report) sees the old file or the new one, never half of one."""
    tmp = path.with_name(f".{path.name}.tmp")
    if isinstance(data, bytes):
        tmp.write_bytes(data)
    else:
        tmp.write_text(data)
    os.replace(tmp, path)
    return path


def _state(folder: RunFolder) -> str:
    """"" for a finished run, else a note that the run is half-finished (for titles and tables)."""
    if folder.finished:
        return ""
    total = len(folder.config.steps) if (folder.path / "run.yaml").exists() else "?"
    return (f"half-finished run: {len(folder.steps)} of {total} steps completed, "
            f"{len(folder.evaluations)} evaluations recorded")


PARCOORDS_FONT_PX = 16  # text size of the plotly figure [px]: 9.6 pt when its 1000 px PNG is shown 800 px wide


def _axis_label(folder: RunFolder, name: str) -> str:
    tunables = folder.config.tunables
    return f"{name} [{tunables[name].unit}]" if name in tunables else f"{name} c^"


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
    palette = ["#d9d9d9", *[_STEP_COLOURS[i % len(_STEP_COLOURS)] for i in range(len(steps))], "#d62728"]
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
        dims.append({"name": name, "label": _axis_label(folder, name) + " [-]" + (" (worse at top)" if clipped else ""),
                     "values": np.where(np.isfinite(col), np.minimum(col, top), absent), "range": [absent, top],
                     "tickvals": ticks, "ticktext": ["not in step" if t == absent else "1 (limit)" if t == 1.0
                                                     else f"{t:.3g}" for t in ticks]})
    labels = ["history", *[f"step {s.name}" for s in steps], "c^ = 1"]
    fig = go.Figure(go.Parcoords(
        line={"color": colour, "colorscale": scale, "cmin": -0.5, "cmax": n - 0.5, "showscale": True,
              "colorbar": {"tickvals": list(range(n)), "ticktext": labels, "title": {"text": "line"}}},
        dimensions=dims, labelangle=-15, labelfont={"size": PARCOORDS_FONT_PX},
        tickfont={"size": PARCOORDS_FONT_PX}, rangefont={"size": PARCOORDS_FONT_PX}))
    note = _state(folder)
    fig.update_layout(title=f"Run {folder.name}: tunables and worst-case scaled criteria c^ (c^ <= 1: met)"
                      + (f"<br><sub>{note}</sub>" if note else ""), margin={"t": 150},
                      font={"size": PARCOORDS_FONT_PX})
    return fig



_GROUPED_TOP = 3.0  # scaled values above are drawn at the top of the grouped axes (thesis Fig. 6.12 style)
_PNG_DPI = 110  # resolution of the PNGs [dots per inch]
_PNG_WIDTH_IN = 8.0  # width of the PNGs [in]: 880 px, shown at about 800 px in the docs
_PNG_FONT_PT = 10.0  # tick, label and legend font size [pt]: at least 9 pt at 800 px
_AXES_PER_ROW = 36  # criterion axes per row of the grouped PNG: labels of _PNG_FONT_PT side by side


def _grouped_values(folder: RunFolder, groups: Mapping[str, Sequence[str]]) -> tuple[list[tuple[str, list[str]]], list[str], np.ndarray]:
    """(groups with their criteria, the criteria in axis order, worst-case scaled values: one row per step)."""
    grouped = axis_groups(folder, groups)
    names = [n for _, members in grouped for n in members]
    values = np.array([[worst_case(s.criteria).get(n, np.nan) for n in names] for s in folder.steps],
                      dtype=float).reshape(-1, len(names))
    return grouped, names, values


def grouped_parallel_coordinates(folder: RunFolder, groups: Mapping[str, Sequence[str]]) -> Any:
    """Plotly parallel coordinates of each step's result over the worst-case scaled criteria, the axes
    grouped and ordered by :func:`mops.commands.explore.axis_groups` (labels ``GROUP: criterion``), as thesis
    Fig. 6.12: one line per step, the reference line at c^ = 1; values above 3 drawn at 3, a step
    without the criterion just below 0 ("not in step")."""
    import plotly.graph_objects as go

    grouped, names, values = _grouped_values(folder, groups)
    group_of = {n: label for label, members in grouped for n in members}
    rows = np.vstack([values, np.ones((1, len(names)))])
    absent = -0.15
    dims = [{"label": f"{group_of[n]}: {n.split('.', 1)[1]}", "range": [absent, _GROUPED_TOP],
             "values": np.where(np.isfinite(rows[:, j]), np.minimum(rows[:, j], _GROUPED_TOP), absent),
             "tickvals": [absent, 0.0, 1.0, 2.0, _GROUPED_TOP], "ticktext": ["not in step", "0", "1", "2", ">= 3"]}
            for j, n in enumerate(names)]
    steps = folder.steps
    palette = [*[_STEP_COLOURS[i % len(_STEP_COLOURS)] for i in range(len(steps))], "#d62728"]
    k = len(palette)
    fig = go.Figure(go.Parcoords(
        line={"color": np.arange(k, dtype=float), "colorscale": [[(i + e) / k, c] for i, c in enumerate(palette) for e in (0, 1)],
              "cmin": -0.5, "cmax": k - 0.5, "showscale": True,
              "colorbar": {"tickvals": list(range(k)), "ticktext": [*(f"step {s.name}" for s in steps), "c^ = 1"]}},
        dimensions=dims, labelangle=-45, labelside="bottom"))
    fig.update_layout(title=f"Run {folder.name}: worst-case scaled criteria at each step's result, grouped by set-up "
                      f"({', '.join(label for label, _ in grouped)})", margin={"b": 160, "t": 80},
                      width=max(900, 28 * len(names) + 300))
    return fig


def _criterion_labels(names: Sequence[str]) -> list[str]:
    """Axis labels of ``setup.criterion`` names: the criterion code alone where no other set-up has that code,
    else ``setup.code``."""
    codes = [n.split(".", 1)[1] for n in names]
    return [c if codes.count(c) == 1 else n for n, c in zip(names, codes, strict=True)]


def _rows_of_groups(grouped: Sequence[tuple[str, list[str]]], width: int) -> list[list[tuple[str, list[str]]]]:
    """The groups packed in order into rows of at most ``width`` axes (a larger group fills a row alone)."""
    rows: list[list[tuple[str, list[str]]]] = [[]]
    for group in grouped:
        if rows[-1] and sum(len(m) for _, m in rows[-1]) + len(group[1]) > width:
            rows.append([])
        rows[-1].append(group)
    return rows


def grouped_parallel_png(folder: RunFolder, groups: Mapping[str, Sequence[str]], path: Path) -> Path:
    """The grouped parallel coordinates of :func:`grouped_parallel_coordinates` as a PNG (matplotlib), sized
    for a page 800 px wide: the groups in rows of at most ``_AXES_PER_ROW`` axes, each group's name above its
    axes, a line per step with a marker (one colour per step), c^ = 1 in red, the legend below the rows."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grouped, names, values = _grouped_values(folder, groups)
    label_of = dict(zip(names, _criterion_labels(names), strict=True))
    column = {n: j for j, n in enumerate(names)}
    rows = _rows_of_groups(grouped, _AXES_PER_ROW)
    width = max(_AXES_PER_ROW, *(sum(len(m) for _, m in row) for row in rows))
    fig, axs = plt.subplots(len(rows), 1, figsize=(_PNG_WIDTH_IN, 3.3 * len(rows) + 0.9), layout="constrained",
                            squeeze=False)
    for ax, row in zip(axs[:, 0], rows, strict=True):
        members = [n for _, m in row for n in m]
        x = np.arange(len(members))
        cols = [column[n] for n in members]
        for i, (s, line) in enumerate(zip(folder.steps, values[:, cols], strict=True)):
            ax.plot(x, np.minimum(line, _GROUPED_TOP), "-", marker="os^vD*"[i % 6], ms=4, lw=1.1,
                    color=_STEP_COLOURS[i % len(_STEP_COLOURS)], label=f"step {s.name}")
        ax.axhline(1.0, color="#d62728", lw=1.0, label="c^ = 1 (criterion just met)")
        start = 0
        for label, group in row:
            if start:
                ax.axvline(start - 0.5, color="k", lw=0.8)
            ax.text(start + (len(group) - 1) / 2, 1.02, label, transform=ax.get_xaxis_transform(), ha="center",
                    va="bottom", fontsize=_PNG_FONT_PT, fontweight="bold")
            start += len(group)
        ax.set_xticks(x, [label_of[n] for n in members], rotation=90, fontsize=_PNG_FONT_PT)
        ax.tick_params(axis="y", labelsize=_PNG_FONT_PT)
        ax.set_xlim(-0.7, width - 0.3)
        ax.set_ylim(0.0, _GROUPED_TOP * 1.05)
        ax.set_ylabel("worst-case c^ [-]", fontsize=_PNG_FONT_PT)
        ax.grid(alpha=0.3, axis="y")
    handles, labels = axs[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=_PNG_FONT_PT, frameon=False)
    note = _state(folder)
    fig.suptitle(f"run {folder.name}: each step's result (thesis Fig. 6.12 layout; c^ >= {_GROUPED_TOP:g} drawn "
                 f"at {_GROUPED_TOP:g})" + (f"; {note}" if note else ""), fontsize=_PNG_FONT_PT + 1)
    _save_png(fig, path)
    plt.close(fig)
    return path


def brushed_ranges(folder: RunFolder, dimensions: Sequence[Any]) -> dict[str, tuple[float, float]]:
    """The ranges brushed on the axes of :func:`parallel_coordinates`, as :func:`mops.commands.explore.select` takes them.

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


def evaluations_table(folder: RunFolder, evaluations: Sequence[RecordedEvaluation], names: Sequence[str] | None = None) -> str:
    """A markdown table of recorded evaluations: id, step, min-max value and their values on the axes.

    Parameters
    ----------
    folder : RunFolder
        The run folder.
    evaluations
        Recorded evaluations (e.g. from :func:`mops.commands.explore.select`).
    names
        The axes (default all, :func:`mops.commands.explore.axes`).

    Returns
    -------
    str
        Markdown; tunables in their units, criteria as worst-case scaled values c^.
    """
    names = axes(folder) if names is None else list(names)
    table = axis_table(folder, evaluations, names)
    head = ["evaluation", "step", "min-max", *(_axis_label(folder, n).replace("|", "/") for n in names)]
    rows = [[str(e.id), e.step, _fmt(e.minmax), *(_fmt(float(v)) for v in row)] for e, row in zip(evaluations, table, strict=True)]
    return "\n".join(["| " + " | ".join(head) + " |", "|" + "---|" * len(head), *("| " + " | ".join(r) + " |" for r in rows)]) + "\n"


def _tunable_axis(folder: RunFolder, name: str, col: np.ndarray) -> dict[str, Any]:
    """A tunable's axis over its bounds; a log-scale tunable on a log axis (ticks at its values)."""
    t = folder.config.tunables[name]
    if t.scale != "log":
        return {"name": name, "label": _axis_label(folder, name), "values": col, "range": [t.lower, t.upper]}
    ticks = [v for v in 10.0 ** np.arange(np.floor(np.log10(t.lower)), np.ceil(np.log10(t.upper)) + 1)
             if t.lower <= v <= t.upper] or [t.lower, t.upper]
    return {"name": name, "label": _axis_label(folder, name) + " (log)", "values": np.log10(col),
            "range": [np.log10(t.lower), np.log10(t.upper)], "tickvals": list(np.log10(ticks)),
            "ticktext": [f"{v:g}" for v in ticks]}


_STEP_COLOURS = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
                 "#aec7e8", "#98df8a", "#c5b0d5", "#ffbb78", "#9edae5", "#c49c94", "#f7b6d2", "#dbdb8d"]
"""Step colours (matplotlib's tab10 and tab20 without the reds, which mark c^ = 1): one per step up to 17."""
_FLOOR = 1e-3  # scaled values below are drawn at this value on the log axes


def _bottom(values: Sequence[float]) -> float:
    """Lower limit of a log axis: below the smallest value drawn (never below the floor) and below 1."""
    drawn = [v for v in values if np.isfinite(v) and v > 0]
    return min(1.0, max(_FLOOR, min(drawn, default=_FLOOR))) / 1.5


def _log_clip(values: np.ndarray, top: float) -> np.ndarray:
    return np.clip(np.where(np.isfinite(values), values, top), _FLOOR, top)


def _pngs(folder: RunFolder, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = folder.steps
    names = scaled_names(steps)
    note = _state(folder)
    files = []
    fig, ax = plt.subplots(figsize=(max(_PNG_WIDTH_IN, 0.5 * len(names) + 2.5), 5.0), layout="constrained")
    worst = [worst_case(s.criteria, scaled_only=names) for s in steps]
    top = 10.0 * max([1.0, *(v for w in worst for v in w.values() if np.isfinite(v) and v < 1e6)])
    for i, (s, w) in enumerate(zip(steps, worst, strict=True)):
        ax.plot(range(len(names)), _log_clip(np.array([w.get(n, np.nan) for n in names]), top), "o-",
                color=_STEP_COLOURS[i % len(_STEP_COLOURS)], label=f"step {s.name}", alpha=0.85)
    ax.axhline(1.0, color="r", lw=1.2, label="c^ = 1 (criterion just met)")
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=_PNG_FONT_PT)
    ax.tick_params(axis="y", labelsize=_PNG_FONT_PT)
    ax.set_yscale("log")
    ax.set_ylim(_bottom([v for w in worst for v in w.values()]), top * 1.5)
    ax.set_ylabel(f"worst-case scaled value c^ [-] (clipped to {_FLOOR:g}..{top:g})")
    ax.grid(alpha=0.3, which="major")
    fig.legend(loc="outside right upper", fontsize=_PNG_FONT_PT)
    ax.set_title(f"run {folder.name}: scaled criteria at each step's result" + (f"\n{note}" if note else ""),
                 fontsize=_PNG_FONT_PT)
    files.append(out / "scaled_criteria.png")
    _save_png(fig, files[-1])
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(_PNG_WIDTH_IN, 5.0), layout="constrained")
    series = _convergence(folder)
    finite = [v for _, _, mm, _ in series for v in mm if np.isfinite(v)]
    top = 10.0 * max([1.0, *np.quantile(finite, [0.9])]) if finite else 10.0
    for i, (name, k, mm, best) in enumerate(series):
        colour = _STEP_COLOURS[i % len(_STEP_COLOURS)]
        ax.plot(k, _log_clip(mm, top), ".", ms=3, color=colour, alpha=0.5, label=f"{name}: each evaluation")
        ax.step(k, np.where(np.isfinite(best), _log_clip(best, top), np.nan), where="post", color=colour, lw=1.6,
                label=f"{name}: best feasible so far")
    ax.axhline(1.0, color="r", lw=1, label="min-max value 1 (every objective met)")
    ax.set_yscale("log")
    ax.set_ylim(_bottom(finite), top * 1.5)
    ax.set_xlabel("evaluation within step [-]")
    ax.set_ylabel(f"min-max value (max scaled objective) [-]\n(clipped to {_FLOOR:g}..{top:.3g})")
    ax.grid(alpha=0.3)
    ax.tick_params(labelsize=_PNG_FONT_PT)
    fig.legend(loc="outside lower center", ncol=2, fontsize=_PNG_FONT_PT)
    ax.set_title(f"run {folder.name}: convergence" + (f"\n{note}" if note else ""), fontsize=_PNG_FONT_PT)
    files.append(out / "convergence.png")
    _save_png(fig, files[-1])
    plt.close(fig)
    return files


def _convergence(folder: RunFolder) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]:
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
    for i, (name, k, mm, best) in enumerate(_convergence(folder)):
        colour = _STEP_COLOURS[i % len(_STEP_COLOURS)]
        fig.add_scatter(x=k, y=np.where(mm > 0, mm, np.nan), mode="markers", marker={"size": 4, "color": colour},
                        opacity=0.5, name=f"{name}: each evaluation")
        fig.add_scatter(x=k, y=np.where(np.isfinite(best), best, np.nan), mode="lines", line={"shape": "hv", "color": colour},
                        name=f"{name}: best feasible so far")
    fig.add_hline(y=1.0, line={"color": "#d62728", "width": 1})
    fig.add_scatter(x=[None], y=[None], mode="lines", line={"color": "#d62728"}, name="min-max value 1 (every objective met)")
    fig.update_layout(title="Convergence", xaxis_title="evaluation within step [-]",
                      yaxis={"title": "min-max value (max scaled objective) [-]", "type": "log"}, height=420)
    return fig


def _live_page(folder: RunFolder, refresh_s: float | None, parcoords: Any) -> str:
    """One HTML page: state, step summary, parallel coordinates, convergence; reloads itself every
    ``refresh_s`` seconds while the run goes (None: a finished run, no reload)."""
    import html

    import plotly.graph_objects as go

    steps = folder.steps
    table = go.Figure(go.Table(
        header={"values": ["step", "solver", "status", "min-max at start", "min-max", "max violation", "evaluations",
                           "wall time [s]", "tunables"]},
        cells={"values": [[s.name for s in steps], [s.solver for s in steps], [s.status for s in steps],
                          [_fmt((s.data.get("start") or {}).get("minmax")) for s in steps],
                          [_fmt(s.minmax) for s in steps], [_fmt(s.max_violation) for s in steps],
                          [s.nfev for s in steps], [_fmt((s.timings or {}).get("wall_s")) for s in steps],
                          [", ".join(f"{k} = {v:.4g}" for k, v in s.values.items()) for s in steps]]},
        columnwidth=[1, 1, 1, 1, 1, 1, 1, 1, 4]))
    table.update_layout(title="Completed steps (criteria per case: criteria.md)", height=120 + 30 * len(steps))
    divs = "\n".join(f.to_html(full_html=False, include_plotlyjs=False)
                     for f in (table, parcoords, convergence_figure(folder)))
    meta = f"<meta http-equiv=\"refresh\" content=\"{max(1, round(refresh_s))}\">" if refresh_s is not None else ""
    state = _state(folder) or "finished"
    return (f'<!DOCTYPE html><html><head><meta charset="utf-8">{meta}<title>mops run {html.escape(folder.name)}</title>'
            f'<script src="plotly.min.js"></script></head><body style="font-family: sans-serif">'
            f"<h2>Run {html.escape(folder.name)}: {html.escape(state)}</h2>"
            f"<p>{len(folder.evaluations)} evaluations recorded; "
            f"{'reloads every ' + str(max(1, round(refresh_s))) + ' s' if refresh_s is not None else 'final report'}.</p>"
            f"{divs}</body></html>")


def _save_png(fig: Any, path: Path) -> None:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_PNG_DPI)
    _atomic_write(path, buf.getvalue())


def _write_live(folder: RunFolder, out: Path, refresh_s: float | None) -> list[Path]:
    """criteria.md, parallel_coordinates.html and index.html (plotly.js written once beside them), atomically."""
    note = _state(folder)
    files = [_atomic_write(out / "criteria.md", f"# Run {folder.name}\n\n" + (f"**{note}**\n\n" if note else "")
                           + (f"## Steps\n\n{steps_table(folder.steps)}\n" if folder.steps else "")
                           + "\n".join(criteria_table(s) for s in folder.steps))]
    bundle = out / "plotly.min.js"
    if not bundle.exists():
        import plotly.offline

        _atomic_write(bundle, plotly.offline.get_plotlyjs())
    parcoords = parallel_coordinates(folder)
    files.append(_atomic_write(out / "parallel_coordinates.html",
                               parcoords.to_html(include_plotlyjs="directory", full_html=True)))
    files.append(_atomic_write(out / "index.html", _live_page(folder, refresh_s, parcoords)))
    return files


def write_report(run_dir: str | Path, *, live_every: float | None = None) -> list[Path]:
    """(Re)write ``run_dir/report/`` from the run folder.

    Parameters
    ----------
    run_dir
        A run folder (finished, or half-finished: its completed steps and evaluations so far are
        reported, and the files say so).
    live_every
        None: the whole report (PNGs and the run's own figures included). A number [s]: the live
        report only (``criteria.md``, ``parallel_coordinates.html``, ``index.html`` reloading itself
        every ``live_every`` seconds).

    Returns
    -------
    list of Path
        The files written.
    """
    folder = RunFolder(run_dir)
    out = folder.path / "report"
    out.mkdir(exist_ok=True)
    files = _write_live(folder, out, live_every)
    if live_every is not None:
        return files
    files += _pngs(folder, out)
    searched = [s for s in folder.steps if s.data.get("worst_case")]
    if searched:
        files.append(out / "worst_case.md")
        files[-1].write_text(f"# Run {folder.name}: worst cases\n\n"
                             + "\n".join(rounds_table(s.name, s.data["worst_case"]) for s in searched))
    if (folder.path / "run.yaml").exists():
        for mod in folder.config.modules:
            importlib.import_module(mod)
        for name in folder.config.report.figures:
            files += list(registry.get("figures", name)(folder.path, out))
    return files


class LiveReport:
    """The report of a run while it runs: rewritten from the record at most every ``every_s`` seconds.

    Call it once per evaluation (the runner's ``on_evaluation`` path); once ``every_s`` has passed since
    the start or the last refresh (and the refreshes stay within ``budget`` of the time) it rewrites ``criteria.md``, ``parallel_coordinates.html`` and
    ``index.html`` (step summary, parallel coordinates, convergence; the page reloads itself), and
    counts the time it takes. The PNGs and the run's own figures are drawn by the final report.

    Parameters
    ----------
    run_dir
        The run folder being written.
    every_s
        Least time between refreshes [s]; None: never refresh (the call is a no-op).
    budget
        Largest share of the run's time the refreshes may take: after a refresh of d seconds the next
        waits at least d / budget (a refresh reads only the evaluations committed since the last one,
        but draws them all, so it grows with the run).
    """

    def __init__(self, run_dir: str | Path, every_s: float | None = 10.0, budget: float = 0.04):
        self.run_dir, self.every_s, self.budget = Path(run_dir), every_s, budget
        self.refreshes, self.seconds = 0, 0.0
        self.error: str | None = None  # the first refresh failure (the run goes on without its live report)
        self._wait = every_s
        self._last = time.perf_counter()  # the first refresh after every_s: a short run pays nothing
        self._folder: RunFolder | None = None  # the run folder as read so far

    def __call__(self, *_: Any) -> None:
        """Refresh if ``every_s`` has passed since the last refresh."""
        if self.every_s is not None and self.error is None and time.perf_counter() - self._last >= self._wait:
            try:
                self.refresh()
            except Exception as exc:  # a report must never stop the run it reports
                self.error = f"{type(exc).__name__}: {exc}"

    def refresh(self) -> None:
        """Rewrite the live report now."""
        start = time.perf_counter()
        if self._folder is None:
            self._folder = RunFolder(self.run_dir)
        else:
            self._folder.refresh()
        out = self._folder.path / "report"
        out.mkdir(exist_ok=True)
        _write_live(self._folder, out, self.every_s)
        self._last = time.perf_counter()
        self.refreshes += 1
        self.seconds += self._last - start
        self._wait = max(self.every_s or 0.0, (self._last - start) / self.budget)

    def summary(self, run_seconds: float) -> str:
        """One line: refreshes, their time [s] and its share of ``run_seconds``."""
        share = 100.0 * self.seconds / run_seconds if run_seconds > 0 else float("nan")
        return (f"live report: {self.refreshes} refreshes in {self.seconds:.2f} s, "
                f"{share:.1f} % of the run's {run_seconds:.1f} s"
                + (f"; stopped after a failure: {self.error}" if self.error else ""))
