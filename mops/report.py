"""Generic run reports: criteria tables, parallel coordinates (plotly HTML), matplotlib PNGs.

``write_report(run_dir)`` reads the run folder through :class:`mops.record.RunFolder` and writes
``report/``:

* ``criteria.md``: a table per step (set-up, criterion, case, role, unit, raw value, scaled value,
  demand, status);
* ``parallel_coordinates.html``: standalone plotly parallel coordinates of the worst-case scaled value
  of each criterion (max over cases), one line per step result, the recorded history faint behind,
  and the reference line at 1 (every criterion exactly satisfied);
* ``scaled_criteria.png``: worst-case scaled criteria per step with the line at 1;
* ``convergence.png``: min-max value over the evaluations of each step;
* ``worst_case.md``: the rounds of the steps' worst-case loops and their final checks (docs/worst-case.md);
* the figures the run file names under ``report.figures`` (plug-ins, see :mod:`mops.registry`).
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mops import registry
from mops.record import Criterion, RunFolder, Step
from mops.worst import rounds_table

__all__ = ["write_report", "worst_case", "criteria_table", "parallel_coordinates"]

_ROLE_MARK = {"objective": "obj", "inequality": "ineq", "equality": "eq", "passive": "pass"}


def worst_case(criteria: Iterable[Criterion], *, scaled_only: Sequence[str] | None = None) -> dict[str, float]:
    """Max over cases of the scaled value of each ``setup.criterion``.

    Parameters
    ----------
    criteria
        Criteria of one step result or one recorded evaluation.
    scaled_only
        Keep only criteria whose ``setup.criterion`` name is in it (e.g. those with good/bad values).

    Returns
    -------
    dict
        Worst-case scaled value (dimensionless) by ``setup.criterion``.
    """
    out: dict[str, float] = {}
    for c in criteria:
        if scaled_only is not None and c.key not in scaled_only:
            continue
        out[c.key] = max(out.get(c.key, -np.inf), c.scaled)
    return out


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


def _scaled_names(steps: Sequence[Step]) -> list[str]:
    """``setup.criterion`` names whose scaled value means something: those with good/bad values and
    the objectives and inequalities (unscaled passive and equality numbers are left out)."""
    return list(dict.fromkeys(c.key for s in steps for c in s.criteria
                              if c.scaling or c.role in ("objective", "inequality")))


def parallel_coordinates(folder: RunFolder) -> Any:
    """A plotly parallel-coordinates figure of the worst-case scaled criteria: the recorded history
    (grey), each step's result (coloured) and the reference line at 1 (red).

    Parameters
    ----------
    folder : RunFolder
        The run folder.

    Returns
    -------
    plotly.graph_objects.Figure
        The figure (write it with ``write_html``).
    """
    import plotly.graph_objects as go

    steps = folder.steps
    names = _scaled_names(steps)
    history = folder.evaluations
    lines: list[tuple[float, dict[str, float]]] = []  # (colour value, worst-case values)
    for h in history:
        lines.append((0.0, worst_case(h.criteria, scaled_only=names)))
    for i, s in enumerate(steps):
        lines.append((1.0 + i, worst_case(s.criteria, scaled_only=names)))
    lines.append((-1.0, dict.fromkeys(names, 1.0)))  # the reference line at 1
    values = np.array([[w.get(n, np.nan) for n in names] for _, w in lines], dtype=float)
    colour = np.array([c for c, _ in lines])
    n_steps = len(steps)
    palette = ["#d62728"] + ["rgba(150,150,150,0.25)"] + [f"hsl({int(220 - 180 * i / max(1, n_steps - 1))},70%,40%)" for i in range(n_steps)]
    scale = [[(v + 1) / (n_steps + 1), palette[k]] for k, v in enumerate([-1.0, 0.0, *range(1, n_steps + 1)])]
    # each axis spans 0 (or lower) to twice the worst step result (at least 2); worse history
    # designs are drawn at the top of the axis, so that they do not squash the region around 1
    steps_rows = values[len(history):len(history) + n_steps]
    dims = []
    for j, n in enumerate(names):
        col = values[:, j][np.isfinite(values[:, j])]
        lo = min(0.0, float(col.min())) if col.size else 0.0
        top = max(2.0, 2.0 * float(np.nanmax(steps_rows[:, j], initial=0.0)))
        clipped = bool((col > top).any())
        dims.append({"label": f"{n} (worse at top)" if clipped else n, "values": np.minimum(values[:, j], top),
                     "range": [lo, top]})
    fig = go.Figure(go.Parcoords(line={"color": colour, "colorscale": scale, "cmin": -1, "cmax": n_steps},
                                 dimensions=dims))
    steps_txt = ", ".join(f"{s.name} (line {i + 1})" for i, s in enumerate(steps))
    fig.update_layout(title=f"Worst-case scaled criteria: {steps_txt}; red: the line at 1; grey: history")
    return fig


def _pngs(folder: RunFolder, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = folder.steps
    names = _scaled_names(steps)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.45 * len(names) + 2), 4.2))
    for s in steps:
        w = worst_case(s.criteria, scaled_only=names)
        ax.plot(range(len(names)), [w.get(n, np.nan) for n in names], "o-", label=s.name, alpha=0.85)
    ax.axhline(1.0, color="r", lw=1.2, label="limit (1)")
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=8)
    ax.set_ylabel("worst-case scaled value c^")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.legend(fontsize=8)
    ax.set_title(f"run {folder.name}: scaled criteria per step")
    fig.tight_layout()
    files = [out / "scaled_criteria.png"]
    fig.savefig(files[0], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for s in steps:
        mm = [h.minmax for h in folder.evaluations if h.step == s.name]
        ax.plot(np.arange(1, len(mm) + 1), [np.nan if m is None else m for m in mm], ".", ms=3, label=s.name)
    ax.axhline(1.0, color="r", lw=1)
    ax.set_xlabel("evaluation within step")
    ax.set_ylabel("min-max value (max scaled objective)")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    files.append(out / "convergence.png")
    fig.savefig(files[1], dpi=110)
    plt.close(fig)
    return files


def write_report(run_dir: str | Path) -> list[Path]:
    """(Re)write ``run_dir/report/`` from the run folder.

    Parameters
    ----------
    run_dir
        A run folder (finished, or half-finished: its completed steps are reported).

    Returns
    -------
    list of Path
        The files written.
    """
    folder = RunFolder(run_dir)
    out = folder.path / "report"
    out.mkdir(exist_ok=True)
    files = [out / "criteria.md"]
    files[0].write_text(f"# Run {folder.name}\n\n" + "\n".join(criteria_table(s) for s in folder.steps))
    files.append(out / "parallel_coordinates.html")
    parallel_coordinates(folder).write_html(files[-1], include_plotlyjs=True, full_html=True)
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
