"""``mops regress SUITE.yaml``: re-evaluate tuned designs and compare their criteria with a baseline.

A suite (format in docs/regress.md) names run files and, for each, the designs to check (tunable
values written in the suite, or a committed ``*.result.json``), the step whose problem evaluates them
(default the last), a baseline file and tolerances per criterion. Each design is evaluated without
optimising (:func:`mops.record.reader.evaluate_design`); a check is one (design, criterion, case): it fails
when the raw value or the scaled value moved beyond tolerance, or when the criterion now violates its
demand and did not in the baseline. An entry may ask for a short re-tuning (``rerun: {max_evals: N}``)
whose min-max value is compared too.
"""

from __future__ import annotations

import contextlib
import fnmatch
import json
import math
import tempfile
import time
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import yaml
from joblib import Parallel, delayed
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from mops.runfile import ConfigError, load_run
from mops.runfile.yamltext import located as _located, parse_yaml as _parse_yaml, pydantic_path as _pydantic_path
from mops.record.reader import Criterion, evaluate_design, result_tunables

__all__ = ["Tolerance", "Design", "SuiteEntry", "Suite", "Check", "Outcome", "load_suite", "regress"]

BASELINE_FORMAT = 1


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Tolerance(_Strict):
    """How far a criterion may move: ``abs`` (in the criterion's unit) plus ``rel`` times the baseline
    magnitude for the raw value; ``scaled`` (dimensionless) plus ``rel`` times the baseline for the
    scaled value."""

    abs: float = Field(default=1e-12, ge=0.0)
    rel: float = Field(default=1e-6, ge=0.0)
    scaled: float = Field(default=1e-9, ge=0.0)

    def allows(self, base: float | None, now: float | None, *, scaled: bool = False) -> bool:
        """True where ``now`` is within tolerance of ``base`` (both failed counts as equal)."""
        if base is None or now is None or not (math.isfinite(base) and math.isfinite(now)):
            return base == now or (base is not None and now is not None and math.isnan(base) and math.isnan(now))
        return abs(now - base) <= (self.scaled if scaled else self.abs) + self.rel * abs(base)


class Design(_Strict):
    """A design to check: ``tunables`` written out, or a committed ``result`` file (``*.result.json``)
    whose step of the entry's name (else its last step) gives the tunables."""

    tunables: dict[str, float] | None = None
    result: str | None = None


class Rerun(_Strict):
    """A short re-tuning from each design with at most ``max_evals`` evaluations."""

    max_evals: int = Field(gt=0)


class SuiteEntry(_Strict):
    """One run file of a suite: its designs, step, baseline and tolerances (keys ``setup.criterion``
    or shell patterns, ``minmax`` for the re-tuning; later matching keys win)."""

    run: str
    designs: dict[str, Design] = Field(min_length=1)
    step: str | int | None = None
    baseline: str
    tolerances: dict[str, Tolerance] = Field(default_factory=dict)
    rerun: Rerun | None = None


class Suite(_Strict):
    """A regression suite: named entries."""

    suite: str
    entries: dict[str, SuiteEntry] = Field(min_length=1)


@dataclass
class Check:
    """One compared number: (entry, design, criterion, case), its baseline and current values."""

    entry: str
    design: str
    key: str
    case: str
    unit: str
    base: float | None
    now: float | None
    base_scaled: float | None
    now_scaled: float | None
    tolerance: Tolerance
    changed: bool
    violates: bool  # now misses its demand (or failed)
    new_violation: bool
    note: str = ""

    @property
    def passed(self) -> bool:
        """Neither changed beyond tolerance nor newly violating its demand."""
        return not (self.changed or self.new_violation)


@dataclass
class Outcome:
    """The checks of a suite and where its files are."""

    suite: Path
    checks: list[Check] = field(default_factory=list)
    updated: list[Path] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """Every check passed."""
        return all(c.passed for c in self.checks)

    def summary(self) -> dict[str, Any]:
        """The ``--json`` line: ``suite``, ``checked``, ``changed``, ``new_violations``, ``pass``."""
        return {"suite": str(self.suite), "checked": len(self.checks), "changed": sum(c.changed for c in self.checks),
                "new_violations": sum(c.new_violation for c in self.checks), "pass": self.passed}


def load_suite(path: str | Path) -> Suite:
    """Read and validate a suite file; :class:`mops.runfile.ConfigError` names file, line and key.

    Parameters
    ----------
    path : str or Path
        The suite file (docs/regress.md).

    Returns
    -------
    Suite
        The validated suite.
    """
    path = Path(path)
    try:
        data, lines = _parse_yaml(path.read_text())
    except OSError as exc:
        raise ConfigError([f"{path}: cannot read the suite: {exc}"]) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise ConfigError([f"{path}:{mark.line + 1 if mark else 1}: YAML syntax error: {exc}"]) from None
    try:
        suite = Suite.model_validate(data)
    except ValidationError as exc:
        found = [(_pydantic_path(e["loc"]), "unknown key" if e["type"] == "extra_forbidden" else e["msg"])
                 for e in exc.errors()]
        raise ConfigError(_located(path, lines, found)) from None
    problems = []
    for name, entry in suite.entries.items():
        for dname, d in entry.designs.items():
            if (d.tunables is None) == (d.result is None):
                problems.append((["entries", name, "designs", dname], "give exactly one of tunables, result"))
            if d.result is not None and "runs" in Path(d.result).parts:
                problems.append((["entries", name, "designs", dname, "result"],
                                 f"{d.result} lies under runs/, which is not committed; copy it next to the suite"))
    if problems:
        raise ConfigError(_located(path, lines, problems))
    return suite


def _tolerance(entry: SuiteEntry, key: str) -> Tolerance:
    found = [t for pat, t in entry.tolerances.items() if fnmatch.fnmatchcase(key, pat)]
    return found[-1] if found else Tolerance()


def _design_tunables(design: Design, here: Path, step_name: str) -> dict[str, float]:
    if design.tunables is not None:
        return dict(design.tunables)
    return result_tunables(here / str(design.result), step_name)


def _rerun_minmax(run_file: Path, step_index: int, start: Mapping[str, float], max_evals: int) -> float | None:
    """The min-max value of a short re-tuning of one step from ``start``."""
    from mops.commands.runner import run

    data = yaml.safe_load(run_file.read_text())
    for name, t in data["tunables"].items():
        if name in start:
            t["start"] = min(max(float(start[name]), t["lower"]), t["upper"])
    step = data["steps"][step_index]
    step.setdefault("solver", {})["max_evals"] = max_evals
    data["steps"] = [step]
    with tempfile.TemporaryDirectory(prefix="mops-regress-") as tmp:
        short = Path(tmp) / run_file.name
        short.write_text(yaml.safe_dump(data, sort_keys=False))
        result = run(short, Path(tmp) / "run", report=False, progress=None)
    return result["steps"][-1]["minmax"]


def _row(c: Criterion, feas_tol: float) -> dict[str, Any]:
    return {"key": c.key, "case": c.case, "unit": c.unit, "value": c.value, "scaled": c.scaled,
            "violates": c.violates(feas_tol)}


def _entry_now(entry: SuiteEntry, here: Path) -> dict[str, Any]:
    """The entry's current numbers, in the baseline's layout."""
    run_file = here / entry.run
    loaded = load_run(run_file)
    now: dict[str, Any] = {"format": BASELINE_FORMAT, "run": entry.run, "designs": {}}
    for dname, design in entry.designs.items():
        step_name = (loaded.config.steps[entry.step].name if isinstance(entry.step, int)
                     else entry.step or loaded.config.steps[-1].name)
        tunables = _design_tunables(design, here, step_name)
        ev = evaluate_design(loaded, tunables, entry.step)
        now["step"] = ev.step
        row: dict[str, Any] = {"tunables": ev.tunables, "minmax": ev.minmax if math.isfinite(ev.minmax) else None,
                               "criteria": [_row(c, ev.feas_tol) for c in ev.criteria]}
        if entry.rerun is not None:
            row["rerun_minmax"] = _rerun_minmax(run_file, ev.step_index, ev.tunables, entry.rerun.max_evals)
        now["designs"][dname] = row
    return now


def _compare(name: str, entry: SuiteEntry, base: Mapping[str, Any], now: Mapping[str, Any]) -> list[Check]:
    checks: list[Check] = []
    for dname, d_now in now["designs"].items():
        d_base = base.get("designs", {}).get(dname, {"criteria": []})
        old = {(c["key"], c["case"]): c for c in d_base["criteria"]}
        new = {(c["key"], c["case"]): c for c in d_now["criteria"]}
        for key, case in dict.fromkeys([*old, *new]):
            b, n = old.get((key, case)), new.get((key, case))
            tol = _tolerance(entry, key)
            if b is None or n is None:
                c = b or n
                checks.append(Check(name, dname, key, case, c["unit"], b and b["value"], n and n["value"],
                                    b and b["scaled"], n and n["scaled"], tol, True, bool(n and n["violates"]),
                                    bool(n and n["violates"]),
                                    "not in the baseline" if b is None else "no longer evaluated"))
                continue
            changed = not (tol.allows(b["value"], n["value"]) and tol.allows(b["scaled"], n["scaled"], scaled=True))
            checks.append(Check(name, dname, key, case, n["unit"], b["value"], n["value"], b["scaled"], n["scaled"],
                                tol, changed, n["violates"], n["violates"] and not b["violates"]))
        if "rerun_minmax" in d_now:
            tol = _tolerance(entry, "minmax")
            b, n = d_base.get("rerun_minmax"), d_now["rerun_minmax"]
            checks.append(Check(name, dname, "minmax", "re-tuned", "-", b, n, b, n, tol,
                                not tol.allows(b, n, scaled=True), False, False, "after a short re-tuning"))
    return checks


def _entry_numbers(suite_path: Path, name: str, entry: SuiteEntry) -> dict[str, Any]:
    """:func:`_entry_now` of one entry, a tunable, step or case its run file lacks named with suite and entry."""
    try:
        return _entry_now(entry, suite_path.parent)
    except (KeyError, IndexError) as exc:
        raise ValueError(f"{suite_path}: entry {name!r}: {exc.args[0] if exc.args else exc}") from None


@contextlib.contextmanager
def _workers_quiet(jobs: int) -> Iterator[None]:
    """Without loky's warning that "a worker stopped while some jobs were given" (worker processes only): loky
    stops a worker whose memory grew by 300 MB after its first task, and a landing step keeps its Monte Carlo
    disturbances by design (the same draws at every evaluation: about 150 MB for the flare's); the entry's
    numbers are back before that worker stops."""
    if jobs == 1:
        yield
        return
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "A worker stopped while some jobs were given", UserWarning)
        yield


def regress(suite_path: str | Path, *, update: bool = False, jobs: int = 1, stream: TextIO | None = None) -> Outcome:
    """Run a regression suite.

    Parameters
    ----------
    suite_path
        The suite file; the run files, results and baselines it names are relative to its folder.
    update
        Rewrite each entry's baseline with the current numbers (the checks then compare against them).
    jobs
        Entries re-evaluated at once, each in a worker process (joblib's loky; -1: every core); the numbers
        are those of one process.
    stream
        Where a line goes as each entry is re-evaluated, in the suite's order, with the time since the start
        (e.g. ``sys.stderr``; None: nowhere).

    Returns
    -------
    Outcome
        Every check with its baseline and current values, and the baselines written.
    """
    suite_path = Path(suite_path)
    suite = load_suite(suite_path)
    here = suite_path.parent
    out = Outcome(suite_path)
    entries, numbers, start = list(suite.entries.items()), [], time.monotonic()
    for name, e in entries if not update else ():  # before any entry is re-evaluated
        if not (here / e.baseline).exists():
            raise FileNotFoundError(f"{here / e.baseline}: no baseline for entry {name!r} of {suite_path}; "
                                    f"write it with mops regress {suite_path} --update")
    with _workers_quiet(jobs), Parallel(n_jobs=jobs, backend="loky", return_as="generator") as parallel:
        for (name, _), now in zip(entries, parallel(delayed(_entry_numbers)(suite_path, n, e) for n, e in entries)):
            numbers.append(now)
            if stream is not None:
                print(f"regress: {name} re-evaluated ({len(numbers)}/{len(entries)}, "
                      f"{time.monotonic() - start:.0f} s)", file=stream, flush=True)
    for (name, entry), now in zip(entries, numbers):
        path = here / entry.baseline
        if update:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(now, indent=1, allow_nan=False) + "\n")
            out.updated.append(path)
        out.checks += _compare(name, entry, json.loads(path.read_text()), now)
    return out
