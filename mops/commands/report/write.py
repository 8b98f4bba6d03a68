"""Generic run reports: criteria tables, parallel coordinates (plotly HTML), matplotlib PNGs.

:func:`write_report` reads the run folder through :class:`mops.record.reader.RunFolder` and writes
``report/``:

* ``criteria.md``: the steps (evaluations, wall time, min-max at start and result, time per
  analysis: :func:`~mops.commands.report.tables.steps_table`), then a table per step (set-up, criterion,
  case, role, unit, raw value, scaled value, demand, status);
* ``parallel_coordinates.html``: plotly parallel coordinates over the tunables and the worst-case
  scaled value of each criterion (max over cases), one line per step result drawn over the recorded
  history, and the reference line at 1 (every criterion exactly satisfied); it loads
  ``plotly.min.js`` from beside it (written once), so it opens offline;
* ``scaled_criteria.png``: worst-case scaled criteria per step with the line at 1;
* ``convergence.png``: min-max value over the evaluations of each step with the best feasible so far;
* ``worst_case.md``: the rounds of the steps' worst-case loops and their final checks (docs/worst-case.md);
* the figures the run file names under ``report.figures`` (plug-ins, see :mod:`mops.registry`).

* ``index.html``: one page with the step summary, the parallel coordinates and the convergence.

Every file is written atomically (temporary file, then rename). :class:`mops.commands.report.live.LiveReport`
rewrites ``criteria.md``, ``parallel_coordinates.html`` and ``index.html`` (which then reloads itself) during
``mops run``; a half-finished run's report says so.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from mops import registry
from mops.commands.report.files import atomic_write
from mops.commands.report.page import index_page
from mops.commands.report.parcoords import parallel_coordinates
from mops.commands.report.pngs import write_pngs
from mops.commands.report.tables import criteria_table, run_state, steps_table
from mops.commands.worst import rounds_table
from mops.record.reader import RunFolder

__all__ = ["write_report", "write_live"]


def write_live(folder: RunFolder, out: Path, refresh_s: float | None) -> list[Path]:
    """criteria.md, parallel_coordinates.html and index.html (plotly.js written once beside them), atomically."""
    note = run_state(folder)
    files = [atomic_write(out / "criteria.md", f"# Run {folder.name}\n\n" + (f"**{note}**\n\n" if note else "")
                          + (f"## Steps\n\n{steps_table(folder.steps)}\n" if folder.steps else "")
                          + "\n".join(criteria_table(s) for s in folder.steps))]
    bundle = out / "plotly.min.js"
    if not bundle.exists():
        import plotly.offline

        atomic_write(bundle, plotly.offline.get_plotlyjs())
    parcoords = parallel_coordinates(folder)
    files.append(atomic_write(out / "parallel_coordinates.html",
                              parcoords.to_html(include_plotlyjs="directory", full_html=True)))
    files.append(atomic_write(out / "index.html", index_page(folder, refresh_s, parcoords)))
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
    files = write_live(folder, out, live_every)
    if live_every is not None:
        return files
    files += write_pngs(folder, out)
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
