"""``index.html``: the report's one page (state, step summary, parallel coordinates, convergence)."""

from __future__ import annotations

import html
from typing import Any

from mops.commands.report.convergence import convergence_figure
from mops.commands.report.tables import fmt, run_state
from mops.record.reader import RunFolder

__all__ = ["index_page"]


def index_page(folder: RunFolder, refresh_s: float | None, parcoords: Any) -> str:
    """One HTML page: state, step summary, parallel coordinates, convergence; reloads itself every
    ``refresh_s`` seconds while the run goes (None: a finished run, no reload)."""
    import plotly.graph_objects as go

    steps = folder.steps
    table = go.Figure(go.Table(
        header={"values": ["step", "solver", "status", "min-max at start", "min-max", "max violation", "evaluations",
                           "wall time [s]", "tunables"]},
        cells={"values": [[s.name for s in steps], [s.solver for s in steps], [s.status for s in steps],
                          [fmt((s.data.get("start") or {}).get("minmax")) for s in steps],
                          [fmt(s.minmax) for s in steps], [fmt(s.max_violation) for s in steps],
                          [s.nfev for s in steps], [fmt((s.timings or {}).get("wall_s")) for s in steps],
                          [", ".join(f"{k} = {v:.4g}" for k, v in s.values.items()) for s in steps]]},
        columnwidth=[1, 1, 1, 1, 1, 1, 1, 1, 4]))
    table.update_layout(title="Completed steps (criteria per case: criteria.md)", height=120 + 30 * len(steps))
    divs = "\n".join(f.to_html(full_html=False, include_plotlyjs=False)
                     for f in (table, parcoords, convergence_figure(folder)))
    meta = f"<meta http-equiv=\"refresh\" content=\"{max(1, round(refresh_s))}\">" if refresh_s is not None else ""
    state = run_state(folder) or "finished"
    return (f'<!DOCTYPE html><html><head><meta charset="utf-8">{meta}<title>mops run {html.escape(folder.name)}</title>'
            f'<script src="plotly.min.js"></script></head><body style="font-family: sans-serif">'
            f"<h2>Run {html.escape(folder.name)}: {html.escape(state)}</h2>"
            f"<p>{len(folder.evaluations)} evaluations recorded; "
            f"{'reloads every ' + str(max(1, round(refresh_s))) + ' s' if refresh_s is not None else 'final report'}"
            ".</p>"
            f"{divs}</body></html>")
