"""The typed run record read back: a run folder as objects.

:class:`RunFolder` reads what ``mops run`` writes (``run.yaml``, ``result.json``, ``history.sqlite``;
format in docs/run-folder.md): the run file, the typed result (:class:`~mops.record.results.RunResult`),
each step's result (:class:`Step`, with its tunables, held tunables and criteria) and every recorded
evaluation (:class:`RecordedEvaluation`). A half-finished run (killed, or still running) has no
``result.json``: its completed steps come from the record. The record's schema version is checked on
open. Nothing here writes (the runner writes through :mod:`mops.record.writer`).

:func:`evaluate_design` (and :meth:`RunFolder.evaluate`, from :mod:`mops.record.replay`) rebuilds one
step's min-max problem from a run file and computes its analyses and criteria at a given design.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from mops.core.held import NOTHING_HELD, Held
from mops.errors import NoSuchStep, NotARunFolder
from mops.record.recorder import read_history, read_meta, read_steps
from mops.record.replay import Reevaluation, evaluate_design, step_index
from mops.record.results import Criterion, Perturbation, RunResult, StepResult
from mops.runfile import ADDED, LoadedRun, RunConfig, load_run
from mops.runfile.yamltext import parse_yaml

__all__ = ["Criterion", "TunableValue", "Step", "RecordedEvaluation", "Reevaluation", "RunFolder",
           "evaluate_design", "result_tunables"]


def result_tunables(path: str | Path, step: str | None = None) -> dict[str, float]:
    """The tunables [physical units] of step ``step`` (default: the last) of a ``result.json`` file,
    e.g. a committed ``*.result.json``; the last step where no step has that name."""
    steps = json.loads(Path(path).read_text())["steps"]
    chosen = next((s for s in steps if s["name"] == step), steps[-1])
    return {k: float(v) for k, v in chosen["tunables"].items()}


@dataclass(frozen=True)
class TunableValue:
    """A tunable's value at a step's result, with its unit and bounds from the run file."""

    name: str
    value: float
    unit: str
    lower: float
    upper: float
    free: bool  # tuned in this step (False: held at the value it came in with)


@dataclass(frozen=True)
class Step:
    """One completed step: the ``steps[i]`` entry of ``result.json`` as an object.

    ``status`` is the recorded one where the run wrote it; otherwise ``failed`` (a criterion failed at
    the result), ``infeasible`` or ``feasible``. ``starts``, ``added_cases`` and ``timings`` are None
    where the run did not record them; ``must_meet`` is the step's run-file key (True where not
    recorded); ``held`` the tunables the step held at other runs' results (none in files that predate
    them). ``result`` is the typed entry, ``data`` the whole entry as read (keys may grow).
    """

    index: int
    name: str
    solver: str
    status: str
    minmax: float | None
    max_violation: float | None
    feasible: bool
    feas_tol: float
    nfev: int
    success: bool
    message: str
    setups: list[str]
    cases: list[str]
    tunables: dict[str, TunableValue]
    criteria: list[Criterion]
    starts: list[Any] | None = None
    added_cases: dict[str, dict[str, float]] | None = None
    timings: Mapping[str, Any] | None = None
    must_meet: bool = True
    held: Held = NOTHING_HELD
    result: StepResult | None = field(default=None, repr=False)
    data: Mapping[str, Any] = field(default_factory=dict, repr=False)

    @property
    def values(self) -> dict[str, float]:
        """The physical tunable values at the step's result, by name."""
        return {n: t.value for n, t in self.tunables.items()}

    def criterion(self, key: str, case: str) -> Criterion:
        """The criterion ``setup.criterion`` on ``case`` (KeyError if the step has none)."""
        for c in self.criteria:
            if c.key == key and c.case == case:
                return c
        raise KeyError(f"step {self.name!r} has no criterion {key} on case {case}")


@dataclass(frozen=True)
class RecordedEvaluation:
    """One evaluation of the record: the tunables (physical values), min-max value, largest constraint
    violation, wall time in s, and the criteria in the step's order."""

    id: int
    step_index: int
    step: str
    tunables: dict[str, float]
    minmax: float | None
    max_violation: float | None
    seconds: float | None
    criteria: list[Criterion]


class RunFolder:
    """A run folder written by ``mops run``, read as objects (format: docs/run-folder.md).

    Parameters
    ----------
    path
        The folder holding ``run.yaml`` and ``history.sqlite`` and, once the run finished,
        ``result.json``. The record's schema version is checked on open
        (:class:`mops.record.recorder.SchemaMismatch` names both versions).
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if not self.path.is_dir():
            raise NotARunFolder(f"{self.path}: no such run folder")
        self._db = self.path / "history.sqlite"
        result = self.path / "result.json"
        if not result.exists() and not self._db.exists():
            raise NotARunFolder(f"{self.path} holds neither result.json nor history.sqlite: not a run folder")
        self.meta: dict[str, str] = read_meta(self._db) if self._db.exists() else {}
        self.result: dict[str, Any] = self._read_result()
        self._evaluations: list[RecordedEvaluation] | None = None

    @property
    def run_result(self) -> RunResult:
        """The typed result (:class:`~mops.record.results.RunResult`; the completed steps of a half-finished run)."""
        return RunResult.from_dict(self.result)

    @property
    def perturbation(self) -> Perturbation | None:
        """The perturbation of the start values (``mops run --perturb-starts``), None where there was none."""
        return self.run_result.perturbation

    def _read_result(self) -> dict[str, Any]:
        result = self.path / "result.json"
        return (json.loads(result.read_text()) if result.exists()
                else {"run": self.meta.get("run", ""), "sha256": self.meta.get("sha256"),
                      "steps": read_steps(self._db)})

    def refresh(self) -> int:
        """Read what a running run committed since: the steps anew, and only the evaluations after the
        last one read (:attr:`evaluations`). Returns how many evaluations were new."""
        self.result = self._read_result()
        self.__dict__.pop("steps", None)
        if self._evaluations is None:
            return len(self.evaluations)
        new = self._read_evaluations(self._evaluations[-1].id if self._evaluations else 0)
        self._evaluations.extend(new)
        return len(new)

    @property
    def name(self) -> str:
        """The run's name."""
        return str(self.result.get("run", ""))

    @property
    def finished(self) -> bool:
        """True once the run wrote ``result.json`` (a half-finished run has only its record)."""
        return (self.path / "result.json").exists()

    @property
    def machine(self) -> Mapping[str, Any] | None:
        """The machine the run ran on, where the run recorded it."""
        return self.result.get("machine")

    @cached_property
    def config(self) -> RunConfig:
        """The recorded run file (``run.yaml``), validated by the schema; its modules are not imported."""
        return RunConfig.model_validate(parse_yaml((self.path / "run.yaml").read_text())[0])

    @cached_property
    def steps(self) -> list[Step]:
        """The completed steps, in order."""
        return [self._step(i, d) for i, d in enumerate(self.result["steps"])]

    def step(self, step: int | str | None = None) -> Step:
        """A completed step by index or name; default the last completed."""
        if step is None:
            step = -1
        if isinstance(step, int):
            return self.steps[step]
        for s in self.steps:
            if s.name == step:
                return s
        completed = ", ".join(s.name for s in self.steps)
        raise NoSuchStep(f"{self.path}: no completed step {step!r} (completed: {completed})")

    @property
    def evaluations(self) -> list[RecordedEvaluation]:
        """Every recorded evaluation, in the order it was committed (empty without a record): read once,
        extended by :meth:`refresh`."""
        if self._evaluations is None:
            self._evaluations = self._read_evaluations(0)
        return self._evaluations

    def _read_evaluations(self, after_id: int) -> list[RecordedEvaluation]:
        rows = read_history(self._db, after_id) if self._db.exists() else []
        return [RecordedEvaluation(r["id"], r["step_index"], r["step"], r["tunables"], r["minmax"], r["maxcv"],
                                   r["seconds"], [Criterion.from_dict(c) for c in r["criteria"]]) for r in rows]

    @property
    def seconds(self) -> float:
        """Wall time of all recorded evaluations, in s."""
        return float(sum(e.seconds or 0.0 for e in self.evaluations))

    def load(self) -> LoadedRun:
        """The recorded run file loaded (its modules imported), as the run ran: with the cases its worst-case
        loops added (family ``added``) and, for each completed step, the held values it recorded."""
        added = {n: p for s in self.steps for n, p in (s.added_cases or {}).items()}
        loaded = load_run(self.path / "run.yaml").with_cases(added, ADDED)
        recorded = {s.index: s.held for s in self.steps if s.held}
        if not recorded:
            return loaded
        return dataclasses.replace(loaded, held=tuple(recorded.get(i, loaded.held_for(i))
                                                      for i in range(len(loaded.config.steps))))

    def evaluate(self, tunables: Mapping[str, float] | None = None, step: int | str | None = None,
                 cases: Sequence[str] | None = None,
                 extra_cases: Mapping[str, Mapping[str, float]] | None = None,
                 evaluator_options: Mapping[str, Any] | None = None) -> Reevaluation:
        """Re-evaluate a step's problem at a design, importing the run's modules; a completed step holds
        the values it recorded (``Step.held``), even where its held file changed since.

        Parameters
        ----------
        tunables
            Physical tunable values by name; those not given take the values of the step's recorded
            result where it completed, else the run file's start values. None: the step's result.
        step
            The step (index or name) of the run file; default the last.
        cases
            Case or family names in place of the step's active cases; default the step's (with the
            cases its worst-case loop added, where it recorded them).
        extra_cases
            Cases not in the run file (name -> case parameters); the cases the run's worst-case loops
            added (``added_cases``) are known without it.
        evaluator_options
            Keyword arguments of the :class:`~mops.engine.evaluation.Evaluator` (``jobs``, ``backend``, ...).

        Returns
        -------
        Reevaluation
            Analysis results and raw and scaled criteria (see :func:`evaluate_design`).
        """
        loaded = self.load()
        index = step_index(loaded, step)
        done = [s for s in self.steps if s.name == loaded.config.steps[index].name]
        base = done[0].values if done else {}
        if cases is None and done and done[0].added_cases:
            cases = [*loaded.case_names(loaded.config.steps[index].cases), *done[0].added_cases]
        return evaluate_design(loaded, base | dict(tunables or {}), index, cases, extra_cases, evaluator_options)

    def _step(self, index: int, d: Mapping[str, Any]) -> Step:
        declared = self.config.tunables if (self.path / "run.yaml").exists() else {}
        r = StepResult.from_dict(d)
        tun = {n: TunableValue(n, v, declared[n].unit if n in declared else "",
                               declared[n].lower if n in declared else -np.inf,
                               declared[n].upper if n in declared else np.inf, n in r.free)
               for n, v in r.tunables.items()}
        status = r.status or ("failed" if any(c.failed for c in r.criteria)
                              else "feasible" if r.feasible else "infeasible")
        return Step(index, r.name, r.solver, status, r.minmax, r.max_violation, r.feasible, r.feas_tol, r.nfev,
                    r.success, r.message, r.setups, r.cases, tun, r.criteria, r.starts, r.added_cases, r.timings,
                    r.must_meet, r.held, r, d)
