"""The report of a run while it runs (``mops run``'s live report)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from mops.commands.report.write import write_live
from mops.record.reader import RunFolder

__all__ = ["LiveReport"]


class LiveReport:
    """The report of a run while it runs: rewritten from the record at most every ``every_s`` seconds.

    Call it once per evaluation (the runner's ``on_evaluation`` path); once ``every_s`` has passed since
    the start or the last refresh (and the refreshes stay within ``budget`` of the time) it rewrites
    ``criteria.md``, ``parallel_coordinates.html`` and ``index.html`` (step summary, parallel coordinates,
    convergence; the page reloads itself), and counts the time it takes. The PNGs and the run's own figures
    are drawn by the final report.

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
        write_live(self._folder, out, self.every_s)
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
