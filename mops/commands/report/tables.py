"""The report's markdown tables (steps, criteria per step, recorded evaluations) and the text they share."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from mops.commands.explore import axes, axis_table
from mops.record.reader import RecordedEvaluation, RunFolder, Step

__all__ = ["fmt", "criteria_table", "steps_table", "evaluations_table", "axis_label", "run_state"]

_ROLE_MARK = {"objective": "obj", "inequality": "ineq", "equality": "eq", "passive": "pass"}


def fmt(v: Any) -> str:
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
    head = ("| set-up | criterion | case | role | unit | value | scaled | demand | status |\n"
            "|---|---|---|---|---|---|---|---|---|\n")
    rows = []
    for c in step.criteria:
        demand = c.target if c.role == "equality" else (c.demand if c.role == "inequality" else None)
        rows.append(f"| {c.setup} | {c.name} | {c.case} | {_ROLE_MARK[c.role]} | {c.unit} | "
                    f"{fmt(c.value)} | {fmt(c.scaled)} | {fmt(demand)} | {c.status(step.feas_tol)} |")
    tun = ", ".join(f"{k} = {v:.6g}" for k, v in step.values.items())
    return (f"## Step {step.name} ({step.solver}, {step.nfev} evaluations)\n\n"
            f"min-max value: {fmt(step.minmax)}; max constraint violation: {fmt(step.max_violation)}; "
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
        rows.append(f"| {s.name} | {s.solver} | {s.nfev} | {fmt(t.get('wall_s'))} | "
                    f"{fmt(start.get('minmax'))} -> {fmt(s.minmax)} | {fmt(start.get('max_violation'))} -> "
                    f"{fmt(s.max_violation)} | {where or '-'} |")
    return head + "\n".join(rows) + "\n"


def evaluations_table(folder: RunFolder, evaluations: Sequence[RecordedEvaluation],
                      names: Sequence[str] | None = None) -> str:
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
    head = ["evaluation", "step", "min-max", *(axis_label(folder, n).replace("|", "/") for n in names)]
    rows = [[str(e.id), e.step, fmt(e.minmax), *(fmt(float(v)) for v in row)]
            for e, row in zip(evaluations, table, strict=True)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head), *("| " + " | ".join(r) + " |" for r in rows)]
    return "\n".join(lines) + "\n"


def axis_label(folder: RunFolder, name: str) -> str:
    tunables = folder.config.tunables
    return f"{name} [{tunables[name].unit}]" if name in tunables else f"{name} c^"


def run_state(folder: RunFolder) -> str:
    """"" for a finished run, else a note that the run is half-finished (for titles and tables)."""
    if folder.finished:
        return ""
    total = len(folder.config.steps) if (folder.path / "run.yaml").exists() else "?"
    return (f"half-finished run: {len(folder.steps)} of {total} steps completed, "
            f"{len(folder.evaluations)} evaluations recorded")
