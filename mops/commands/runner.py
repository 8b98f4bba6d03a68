"""Running a run file: the sequence of steps (thesis Sec. 6.5), the run folder and ``result.json``.

Each step starts from the previous step's tunables, builds its min-max problem, solves it with
:func:`mops.engine.step.solve_step` (a solver back-end through :func:`mops.solve_minmax`) and records
every evaluation; the result goes to ``result.json`` through :mod:`mops.record.writer`. A resumed run
(``resume=True``) takes the recorded evaluations instead of recomputing them: the solvers are
deterministic, so they retrace the killed run's path from the record and go on from where it stopped.
"""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from mops.core.memory import keep_large_blocks
from mops.runfile import ADDED, LoadedRun, load_run
from mops.errors import Interrupted, MopsError, RunFolderError, StartPointFailure
from mops.core.blas import single_threaded_blas
from mops.engine.evaluation import Evaluation, Evaluator, parallel_note
from mops.engine.interrupts import Guard, interruptible
from mops.engine.parallel import Parallelism, dask_client
from mops.engine.problem import StepProblem, build_step
from mops.record.recorder import SCHEMA_VERSION, Recorder, content_hash, read_meta, step_definition
from mops.record.results import Perturbation, RunResult, StepResult, feas_tol
from mops.record.runfolder import LockedRunFolder, RecordMismatch, RunFolderExists
from mops.record.writer import step_result, write_result
from mops.engine.step import solve_step
from mops.commands.report.live import LiveReport
from mops.commands.report.write import write_report
from mops.commands.worst import worst_case_loop

__all__ = ["run", "perturbed_starts", "Progress", "unmet", "timings", "machine", "RunFolderExists",
           "SchedulerUnavailable", "SCHEDULER_TIMEOUT_S"]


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


SCHEDULER_TIMEOUT_S = 10.0  # a Dask scheduler that does not answer within this time fails the run


class SchedulerUnavailable(MopsError):
    """The Dask scheduler given by ``--scheduler`` did not answer."""


def _check_parallel(backend: str, scheduler: str | None) -> None:
    """Refuse ``scheduler`` without the dask backend (:class:`~mops.engine.parallel.Parallelism`); connect once
    to a given scheduler (before the run folder is touched, so that a dead address leaves nothing behind)."""
    if Parallelism(backend=backend, scheduler=scheduler).scheduler is None:
        return
    try:
        dask_client(scheduler, timeout=SCHEDULER_TIMEOUT_S).close()
    except MopsError:  # no dask extra
        raise
    except Exception as exc:  # noqa: BLE001 - any failure to connect means the same to the user
        raise SchedulerUnavailable(f"--scheduler {scheduler}: no Dask scheduler to connect to (waited at most "
                                   f"{SCHEDULER_TIMEOUT_S:g} s): {type(exc).__name__}: {exc}") from None


def _check_start(problem: StepProblem, ev: Evaluation) -> None:
    """Stop the run if a criterion the solver uses failed on every case at the step's start point (failure
    rule); a passive criterion's failures are only recorded and listed."""
    by_key: dict[str, list[str | None]] = {}
    for c, e in zip(problem.criteria, ev.errors, strict=True):
        if c.role != "passive":
            by_key.setdefault(c.key, []).append(e)
    for key, errors in by_key.items():
        if all(e is not None for e in errors):
            first = errors[0] or ""
            raise StartPointFailure(
                f"[{problem.config.name}] {key} failed on every case ({len(errors)}) at the step's start point: "
                f"{first.splitlines()[0]}; nothing to optimise from (most often a bug in the analysis or "
                f"criterion)", detail=first)


def unmet(result: dict[str, Any]) -> list[str]:
    """One line per step of ``result`` (a ``result.json`` content) that ended with failed criteria, or
    infeasible unless the step is marked ``must_meet: false``; empty if every step met the failure rule."""
    lines = []
    for s in result["steps"]:
        failed = s.get("failed_criteria", [])
        if failed:
            lines.append(f"step {s['name']}: {len(failed)} failed criteria ({', '.join(failed[:5])}"
                         f"{', ...' if len(failed) > 5 else ''})")
        elif not s["feasible"] and s.get("must_meet", True):
            lines.append(f"step {s['name']}: infeasible (max violation {s['max_violation']:.3g} > {s['feas_tol']:g})")
    return lines


def _count(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word[:-2] + 'es' if word.endswith('is') else word + 's'}"


def run(path: str | Path, out: str | Path | None = None, *, resume: bool = False, force: bool = False,
        jobs: int = 1, backend: str = "loky", scheduler: str | None = None, report: bool = True,
        progress: bool | TextIO | None = True, live_report_every: float | None = 10.0,
        perturb_starts: float | None = None, perturb_seed: int | None = None,
        overrides: Sequence[str] = ()) -> dict[str, Any]:
    """Run the run file at ``path`` into the folder ``out`` (default ``runs/<run name>``).

    Returns the ``result.json`` content. ``resume`` continues a killed run from its record; with
    ``force`` also after the run file changed (a step whose definition changed is re-run, and every
    later one), without ``resume`` ``force`` starts afresh and keeps the old record in a generation
    (:mod:`mops.record.runfolder`). ``jobs``/``backend``/``scheduler`` set the parallel level for expensive
    analyses; ``report`` writes ``report/`` at the end; ``progress`` is True for progress lines on
    stderr, a stream to write them to, or None/False for none.

    Parameters
    ----------
    path : str or Path
        The run file (YAML).
    out : str or Path, optional
        The run folder; default ``runs/<run name>``.
    resume : bool, default False
        Continue a killed run from its record.
    force : bool, default False
        With ``resume``: resume a changed run file (changed steps re-run); without: start afresh, the
        old record kept in a generation.
    jobs : int, default 1
        Parallel jobs for expensive analyses (-1: all cores).
    backend : {"loky", "dask"}
        The parallel backend.
    scheduler : str, optional
        Address of a Dask scheduler (default: a local cluster).
    report : bool, default True
        Write ``report/`` at the end.
    progress : bool or text stream, optional
        True: progress lines on stderr; a stream: written there; None or False: none.
    live_report_every : float or None, default 10.0
        Rewrite ``report/`` from the record at most this often [s] while the run goes
        (:class:`mops.commands.report.live.LiveReport`); None: no live report (nor without ``report``).
    perturb_starts : float, optional
        REL: every tunable's start value multiplied by (1 + REL u), u uniform in [-1, 1], clipped into its
        bounds (:func:`perturbed_starts`); recorded, and a resume takes the recorded values.
    perturb_seed : int, optional
        The seed K of the draws (default 0; only with ``perturb_starts``).
    overrides : sequence of str, optional
        ``KEY=VALUE`` changes of the run file (``mops run --set``, :mod:`mops.runfile.overrides`), recorded in
        ``run.yaml``'s first lines and as ``overrides`` in ``result.json``; a resume needs the same ones (or
        ``force``: the steps they change re-run).

    Returns
    -------
    dict
        The content of ``result.json`` (docs/run-folder.md).

    Raises :class:`~mops.errors.MopsError` subclasses for refused runs and
    :class:`~mops.errors.Interrupted` on SIGINT/SIGTERM (evaluations so far kept in the record).
    """
    stream = sys.stderr if progress is True else (progress or None)
    keep_large_blocks()
    loaded = load_run(path, overrides)
    _check_parallel(backend, scheduler)
    _check_perturbation(perturb_starts, perturb_seed)
    out = Path(out) if out is not None else Path("runs") / loaded.config.run
    if stream is not None and (note := parallel_note(loaded.config.analyses.values(), jobs)):
        stream.write(note + "\n")
    load_start = os.getloadavg()
    with LockedRunFolder(out) as folder, interruptible() as guard, single_threaded_blas():
        try:
            state = folder.prepare(loaded.config.run, content_hash(loaded), SCHEMA_VERSION, resume=resume, force=force)
            perturbation = _perturbation(loaded, folder, state, force, perturb_starts, perturb_seed)
            live = LiveReport(out, live_report_every if report else None)
            started = time.perf_counter()
            result = _run_steps(loaded, folder, state, guard, stream, live,
                                dict(jobs=jobs, backend=backend, scheduler=scheduler, stream=stream),
                                load_start, perturbation)
            if report:
                write_report(out)
                if stream is not None and (live.refreshes or live.error):
                    stream.write(live.summary(time.perf_counter() - started) + "\n")
        except Interrupted as exc:
            exc.resume_hint = f"mops run {path} --out {out} --resume"  # type: ignore[attr-defined]
            raise
        except Exception as exc:
            if guard.holds() and guard.error is None:  # a library's error on the way out of an interrupt
                stop = Interrupted(guard.received or signal.SIGINT)
                stop.resume_hint = f"mops run {path} --out {out} --resume"  # type: ignore[attr-defined]
                raise stop from None
            if isinstance(exc, (OSError, sqlite3.Error)) and not isinstance(exc, MopsError):
                raise RunFolderError(f"--out {out}: cannot write the run record: {type(exc).__name__}: {exc} "
                                     f"(what was committed is kept; --resume continues)") from exc
            raise
    return result


def perturbed_starts(loaded: LoadedRun, rel: float, seed: int) -> dict[str, float]:
    """The run file's start values, each multiplied by (1 + ``rel`` u) with u uniform in [-1, 1] drawn from
    ``numpy.random.default_rng(seed)`` in the run file's tunable order, clipped into the tunable's bounds
    (physical values, by name)."""
    tunables = loaded.config.tunables
    u = np.random.default_rng(seed).uniform(-1.0, 1.0, len(tunables))
    return {n: float(np.clip(t.start * (1.0 + rel * ui), t.lower, t.upper)) for (n, t), ui in zip(tunables.items(), u)}


def _check_perturbation(rel: float | None, seed: int | None) -> None:
    """Refuse a seed without REL, a negative or non-finite REL and a negative seed."""
    if rel is None and seed is not None:
        raise MopsError(f"--perturb-seed {seed} needs --perturb-starts REL")
    if rel is not None and not (np.isfinite(rel) and rel >= 0.0):
        raise MopsError(f"--perturb-starts {rel}: the relative perturbation must be finite and >= 0")
    if seed is not None and seed < 0:
        raise MopsError(f"--perturb-seed {seed}: the seed must be >= 0")


def _perturbation(loaded: LoadedRun, folder: LockedRunFolder, state: str, force: bool, rel: float | None,
                  seed: int | None) -> Perturbation | None:
    """The perturbation of the start values for this run: the one asked for, or on a resume the recorded
    one (another one asked for is refused unless ``force``: the recorded steps started elsewhere)."""
    asked = None if rel is None else (float(rel), 0 if seed is None else int(seed))
    if state != "new":
        found = read_meta(folder.history).get("perturbation")
        recorded = None if found is None else Perturbation.from_dict(json.loads(found))
        was = None if recorded is None else (recorded.rel, recorded.seed)
        if asked is None:
            asked = was
        elif asked != was and not force:
            said = "no perturbation" if was is None else f"--perturb-starts {was[0]:g} --perturb-seed {was[1]}"
            raise RecordMismatch(f"{folder.history}: recorded with {said}, now --perturb-starts {asked[0]:g} "
                                 f"--perturb-seed {asked[1]}; resume with the recorded values (or none: they are "
                                 f"taken from the record), --force to re-run with the new ones, or another --out")
    return None if asked is None else Perturbation(asked[0], asked[1], perturbed_starts(loaded, *asked))


def _run_steps(loaded: LoadedRun, folder: LockedRunFolder, state: str, guard: Guard, stream: TextIO | None,
               live: Callable[[Evaluation], None], evaluator_options: dict[str, Any],
               load_start: tuple[float, float, float], perturbation: Perturbation | None) -> dict[str, Any]:
    """The steps of ``loaded`` into ``folder`` (prepared: ``state`` as :meth:`LockedRunFolder.prepare` says);
    ``live`` sees every recorded evaluation, ``evaluator_options`` go to each step's :class:`Evaluator`;
    ``load_start``: the load averages when the run started (:func:`machine`); ``perturbation``: the
    perturbed start values, recorded with the run file."""
    out = folder.out
    recorder = Recorder(folder.history, run=loaded.config.run, sha256=loaded.sha256, content=content_hash(loaded),
                        perturbation=None if perturbation is None else perturbation.to_dict())
    try:
        (out / "run.yaml").write_text(loaded.resolved or loaded.text)
        (out / "run.sha256").write_text(loaded.sha256 + "\n")
        current: dict[str, float] = {n: t.start for n, t in loaded.config.tunables.items()}
        if perturbation is not None:
            current.update(perturbation.starts)
        steps: list[StepResult] = []
        rerun = state == "new"  # once a step is computed, every later one is too
        added: dict[str, dict[str, float]] = {}  # cases the steps' worst-case loops added (family "added")
        for index in range(len(loaded.config.steps)):
            with_added = loaded.with_cases(added, ADDED)
            problem = build_step(with_added, index, current)
            definition = step_definition(with_added, problem, current)
            recorded = None if rerun else recorder.step_result(index, definition)
            if recorded is not None:
                done = StepResult.from_dict(recorded)
                done.must_meet = problem.config.must_meet  # verdict only: the run file's value now
                steps.append(done)
                current.update(done.tunables)
                added.update(done.added_cases or {})
                continue
            if not rerun:
                recorder.forget_steps(index)
                rerun = True

            def tune(run_now: LoadedRun, start: Mapping[str, float], index: int = index) -> tuple[Any, ...]:
                p = build_step(run_now, index, start)
                return (*_tune(p, recorder, guard, stream, start, live, evaluator_options), p)

            if problem.config.worst_case is None:
                ev, info, problem = tune(with_added, current)
            else:
                ev, info, problem, found, report = worst_case_loop(with_added, index, current, tune, stream,
                                                                   evaluator_options)
                info |= {"added_cases": found, "worst_case": report}
                added.update(found)
            result = _step_entry(problem, ev, info, stream)
            recorder.save_step(index, problem.config.name, result.to_dict(), definition)
            steps.append(result)
            current.update(result.tunables)
    finally:
        recorder.close()
    overrides = {"overrides": list(loaded.overrides)} if loaded.overrides else {}
    return write_result(out / "result.json", RunResult(loaded.config.run, loaded.sha256, steps, machine(load_start),
                                                       perturbation, overrides))


def _tune(problem: StepProblem, recorder: Recorder, guard: Guard, stream: TextIO | None,
          current: Mapping[str, float], live: Callable[[Evaluation], None],
          evaluator_options: dict[str, Any]) -> tuple[Evaluation, dict[str, Any]]:
    """Solve one step's problem from ``current``, recording every evaluation; the final evaluation and
    the solver's information."""
    name = problem.config.name
    shown = Progress(name, stream, feas_tol=feas_tol(problem))
    for source in problem.held.sources if stream is not None else ():
        print(f"[{name}] holds {', '.join(source.tunables)} at step {source.step!r} of {source.path} "
              f"(sha256 {source.sha256[:12]})", file=stream, flush=True)

    def on_evaluation(ev: Evaluation) -> None:
        if guard.holds():  # interrupted or aborted: what comes now is not recorded
            return
        try:
            recorder.record(problem, ev)
        except (OSError, sqlite3.Error) as exc:
            guard.abort(exc)  # through the solver's handlers of evaluation failures
            return
        shown(ev)
        live(ev)

    evaluator = Evaluator(problem, on_evaluation=on_evaluation, **evaluator_options)
    started = time.perf_counter()
    try:
        n = evaluator.preload(recorder.recorded(problem))
        if stream is not None:
            stream.write(f"[{name}] {_count(len(problem.cases), 'case')} x "
                         f"{_count(len(problem.analyses), 'analysis')}: "
                         f"{_count(len(problem.needed), 'analysis run')} per evaluation\n")
            if n:
                stream.write(f"[{name}] resuming: {n} recorded evaluations taken from the record\n")
        with guard.reraise():
            first = evaluator.at(problem.space.z0(current))
            _check_start(problem, first)
            ev, info = solve_step(problem, evaluator, current)
    finally:
        evaluator.close()
    guard.check(info["message"] if problem.config.solver.method == "pattern" else "")
    shown.show(end="\n")
    start = {"minmax": _finite(first.minmax), "max_violation": _finite(first.maxcv)}
    return ev, info | {"start": start, "timings": timings(evaluator, time.perf_counter() - started, n)}


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def timings(evaluator: Evaluator, wall_s: float, resumed: int = 0) -> dict[str, Any]:
    """Where a step's time went (``steps[i].timings`` of ``result.json``): its wall time [s], the
    evaluations computed (``nfev``; ``resumed``: taken from the record instead), and per analysis the
    wall time of its calls [s] and the (design, case) pairs computed, ``criteria_s`` the criterion
    functions' time [s]; ``other_s`` is the rest (solver, record, live report)."""
    analyses = {a: {"seconds": round(evaluator.seconds[a], 3), "pairs": evaluator.calls[a]} for a in evaluator.seconds}
    spent = sum(evaluator.seconds.values()) + evaluator.criteria_seconds
    return {"wall_s": round(wall_s, 3), "nfev": evaluator.nfev, "resumed": resumed, "analyses": analyses,
            "criteria_s": round(evaluator.criteria_seconds, 3), "other_s": round(max(0.0, wall_s - spent), 3)}


def machine(load_avg_start: tuple[float, float, float]) -> dict[str, Any]:
    """``result.json``'s ``machine``: usable cores and the 1, 5 and 15 min load averages at the start of
    ``mops run`` and now (``os.getloadavg``)."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return {"cores": cores, "load_avg_start": [round(x, 2) for x in load_avg_start],
            "load_avg_end": [round(x, 2) for x in os.getloadavg()]}


def _step_entry(problem: StepProblem, ev: Evaluation, info: dict[str, Any], stream: TextIO | None) -> StepResult:
    """The step's result, with a warning line where criteria failed at its result."""
    name = problem.config.name
    result = step_result(problem, ev, solver=problem.config.solver.method, **info)
    failed = result.failed_criteria
    if failed and stream is not None:
        first = next(e for e in ev.errors if e is not None)
        stream.write(f"[{name}] warning: {len(failed)} of {len(ev.errors)} criteria failed at the "
                     f"step's result; first: {first.splitlines()[0]}\n")
    return result
