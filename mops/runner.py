"""Running a run file: the sequence of steps (thesis Sec. 6.5), the run folder and ``result.json``.

Each step starts from the previous step's tunables, builds its min-max problem, solves it with
:func:`mops.solvers.step.solve_step` (a solver back-end through :func:`mops.solve_minmax`) and records every evaluation. A resumed run (``resume=True``) takes the
recorded evaluations instead of recomputing them: the solvers are deterministic, so they retrace the
killed run's path from the record and go on from where it stopped.
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from mops.config import load_run
from mops.evaluation import Evaluation, Evaluator
from mops.problem import StepProblem, build_step
from mops.recorder import Recorder
from mops.scaling import Scaling
from mops.solvers import COMMON_OPTIONS
from mops.solvers.step import solve_step

__all__ = ["run", "Progress", "step_result", "RunFolderExists"]


class RunFolderExists(FileExistsError):
    """The output folder already holds a record and neither resume nor force was asked for."""


class Progress:
    """A progress line on stderr: evaluations, current and best min-max value, elapsed time."""

    def __init__(self, step: str, stream: TextIO | None = None, every_s: float = 1.0, feas_tol: float = 1e-6):
        self.step, self.stream, self.every_s, self.feas_tol = step, stream, every_s, feas_tol
        self.n, self.best, self.last = 0, np.inf, np.nan
        self.t0 = time.perf_counter()
        self._shown = -np.inf

    def __call__(self, ev: Evaluation) -> None:
        """Count one evaluation and redraw the line at most every ``every_s`` seconds."""
        self.n += 1
        self.last = ev.minmax
        if ev.maxcv <= self.feas_tol and ev.minmax < self.best:
            self.best = ev.minmax
        now = time.perf_counter()
        if now - self._shown >= self.every_s:
            self._shown = now
            self.show()

    def show(self, end: str = "") -> None:
        """Write the line now."""
        if self.stream is None:
            return
        tty = getattr(self.stream, "isatty", lambda: False)()
        line = (f"[{self.step}] evals {self.n:5d}  minmax {self.last:9.4g}  best feasible {self.best:9.4g}  "
                f"{time.perf_counter() - self.t0:7.1f} s")
        self.stream.write(("\r" + line + end) if tty else (line + "\n"))
        self.stream.flush()


def feas_tol(problem: StepProblem) -> float:
    """The constraint violation the step still counts feasible (solver option ``feas_tol``)."""
    return float(problem.config.solver.options.get("feas_tol", COMMON_OPTIONS["feas_tol"].default))


def step_result(problem: StepProblem, ev: Evaluation, *, solver: str, nfev: int, success: bool,
                message: str, status: str, starts: list[dict[str, Any]]) -> dict[str, Any]:
    """The public ``result.json`` entry of a finished step."""
    tol = feas_tol(problem)
    return {
        "name": problem.config.name,
        "solver": solver,
        "minmax": None if not np.isfinite(ev.minmax) else ev.minmax,
        "max_violation": ev.maxcv if np.isfinite(ev.maxcv) else None,
        "feasible": bool(ev.maxcv <= tol),
        "feas_tol": tol,
        "nfev": nfev,
        "success": bool(success),
        "status": status,
        "message": message,
        "starts": starts,
        "setups": list(problem.config.setups),
        "cases": list(problem.cases),
        "free": problem.space.names,
        "tunables": {k: ev.tunables[k] for k in sorted(ev.tunables)},
        "criteria": [
            {"setup": c.setup, "case": c.case, "name": c.name, "role": c.role, "unit": c.unit,
             "value": None if not np.isfinite(v) else float(v), "scaled": float(s), "demand": c.demand,
             "target": c.target, "scaling": _scaling_fields(c.scaling), "failed": e is not None,
             **({"error": e.splitlines()[0]} if e else {})}
            for c, v, s, e in zip(problem.criteria, ev.values, ev.scaled, ev.errors)
        ],
    }


def _scaling_fields(s: Scaling) -> dict[str, float] | None:
    if s.is_identity:
        return None
    fields = {"good_low": s.good_low, "bad_low": s.bad_low, "good_high": s.good_high, "bad_high": s.bad_high}
    return {k: v for k, v in fields.items() if v is not None} | {"eps": s.eps}


_OLD = {"history.sqlite": "history.old.sqlite", "history.sqlite-wal": "history.old.sqlite-wal",
        "history.sqlite-shm": "history.old.sqlite-shm", "result.json": "result.old.json", "report": "report.old"}


def _prepare_folder(out: Path, resume: bool, force: bool) -> None:
    """Refuse to overwrite a record unless resuming; with ``force`` keep the old one aside."""
    out.mkdir(parents=True, exist_ok=True)
    if (out / "history.sqlite").exists() and not resume:
        if not force:
            raise RunFolderExists(f"{out} already holds a run record; use --resume to continue it, "
                                  f"--force to start afresh (the old record is kept as history.old.sqlite), "
                                  f"or another --out")
        for name, old in _OLD.items():
            if (out / old).is_dir():
                shutil.rmtree(out / old)
            if (out / name).exists():
                shutil.move(out / name, out / old)


def run(path: str | Path, out: str | Path | None = None, *, resume: bool = False, force: bool = False,
        jobs: int = 1, backend: str = "loky", scheduler: str | None = None, report: bool = True,
        progress: bool | TextIO | None = True) -> dict[str, Any]:
    """Run the run file at ``path`` into the folder ``out`` (default ``runs/<run name>``).

    Returns the ``result.json`` content. ``resume`` continues a killed run from its record (refused if
    the run file changed, unless ``force``); ``jobs``/``backend``/``scheduler`` set the parallel level
    for expensive analyses; ``report`` writes ``report/`` at the end; ``progress`` is True for a
    progress line on stderr, a stream to write it to, or None/False for none.
    """
    stream = sys.stderr if progress is True else (progress or None)
    loaded = load_run(path)
    out = Path(out) if out is not None else Path("runs") / loaded.config.run
    _prepare_folder(out, resume, force)
    # the recorder checks the run file's hash on resume before anything in the folder changes
    recorder = Recorder(out / "history.sqlite", run=loaded.config.run, sha256=loaded.sha256, resume=resume, force=force)
    (out / "run.yaml").write_text(loaded.text)
    (out / "run.sha256").write_text(loaded.sha256 + "\n")
    current: dict[str, float] = {n: t.start for n, t in loaded.config.tunables.items()}
    steps: list[dict[str, Any]] = []
    try:
        for index in range(len(loaded.config.steps)):
            done = recorder.step_result(index) if resume else None
            if done is not None:
                steps.append(done)
                current.update(done["tunables"])
                continue
            problem = build_step(loaded, index, current)
            shown = Progress(problem.config.name, stream, feas_tol=feas_tol(problem))
            evaluator = Evaluator(problem, jobs=jobs, backend=backend, scheduler=scheduler,
                                  on_evaluation=lambda ev, p=problem, s=shown: (recorder.record(p, ev), s(ev)))
            if resume:
                n = evaluator.preload(recorder.recorded(problem))
                if stream is not None and n:
                    stream.write(f"[{problem.config.name}] resuming: {n} recorded evaluations taken from the record\n")
            try:
                ev, info = solve_step(problem, evaluator, current)
            finally:
                evaluator.close()
            shown.show(end="\n")
            failed = [e for e in ev.errors if e is not None]
            if failed and stream is not None:
                stream.write(f"[{problem.config.name}] warning: {len(failed)} of {len(ev.errors)} criteria failed at the "
                             f"step's result; first: {failed[0].splitlines()[0]}\n")
            result = step_result(problem, ev, solver=problem.config.solver.method, **info)
            recorder.save_step(index, problem.config.name, result)
            steps.append(result)
            current.update(ev.tunables)
    finally:
        recorder.close()
    result = {"run": loaded.config.run, "sha256": loaded.sha256, "steps": steps}
    (out / "result.json").write_text(json.dumps(result, indent=1, allow_nan=False) + "\n")
    if report:
        from mops.report import write_report

        write_report(out)
    return result

