"""The run record: one SQLite file per run (``history.sqlite``), every evaluation committed as it completes.

WAL journal with ``synchronous=NORMAL``: a killed process loses nothing that was committed, and a
commit costs about 0.15 ms (docs/stack.md). Tables:

``meta(key, value)``
    ``run``, ``sha256`` of the run file's text, ``content_sha256`` of its parsed content
    (:func:`content_hash`: comments and layout do not count), ``schema`` version (2:
    ``steps.definition`` added) and, where the start values were perturbed, ``perturbation`` (JSON
    ``{rel, seed, starts}``; a resume takes it from here).
``layouts(layout_id, position, setup, name, case_name, role, unit, demand, target, definition)``
    the criteria of a step, in order (one layout per distinct list of criteria); ``definition`` is
    JSON of what makes a criterion's numbers (function, args, scaling, failure value, its analysis's
    function and args, the case's parameters, the step's held values where it holds any), so that a
    resumed run never takes recorded values computed under another definition.
``evaluations(id, step_index, step, layout_id, tunables, minmax, maxcv, n_failed, seconds, raw, scaled, errors)``
    one row per evaluation: ``tunables`` is JSON of all physical tunable values (exact floats);
    ``raw`` and ``scaled`` are float64 little-endian BLOBs in layout order (raw NaN where a value
    failed: JSON would cost more than the rest of the engine's overhead), ``errors`` is JSON
    ``{position: text}`` of the failures. :func:`read_history` returns them as plain rows.
``steps(step_index, name, result, definition)``
    the JSON result of each completed step (the ``steps`` entries of ``result.json``) and the step's
    effective definition (:func:`step_definition`): a resumed run takes a step's result only where
    the definition is unchanged and no earlier step was re-run.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from mops.runfile import LoadedRun
from mops.engine.evaluation import Evaluation
from mops.engine.problem import StepProblem
from mops.record import runfolder
from mops.record.runfolder import RecordMismatch

__all__ = ["Recorder", "RecordMismatch", "SchemaMismatch", "read_history", "read_meta", "read_steps",
           "step_definition", "content_hash", "SCHEMA_VERSION"]

SCHEMA_VERSION = "2"
_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS layouts(
    layout_id INTEGER, position INTEGER, setup TEXT, name TEXT, case_name TEXT, role TEXT, unit TEXT,
    demand REAL, target REAL, definition TEXT, PRIMARY KEY(layout_id, position));
CREATE TABLE IF NOT EXISTS evaluations(
    id INTEGER PRIMARY KEY, step_index INTEGER, step TEXT, layout_id INTEGER, tunables TEXT,
    minmax REAL, maxcv REAL, n_failed INTEGER, seconds REAL, raw BLOB, scaled BLOB, errors TEXT);
CREATE TABLE IF NOT EXISTS steps(step_index INTEGER PRIMARY KEY, name TEXT, result TEXT, definition TEXT);
"""


class SchemaMismatch(RecordMismatch):
    """The record was written with another ``SCHEMA_VERSION`` than this mops reads and writes."""


def _check_schema(path: Path, meta: dict[str, str]) -> None:
    found = meta.get("schema")
    if found is not None and found != SCHEMA_VERSION:
        raise SchemaMismatch(f"{path}: record schema version {found}, but this mops reads and writes version "
                             f"{SCHEMA_VERSION}; open it with the mops version that wrote it, or start a fresh run "
                             f"folder")


def _num(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _blob(x: np.ndarray) -> bytes:
    return np.ascontiguousarray(x, dtype="<f8").tobytes()


def _array(b: bytes) -> np.ndarray:
    return np.frombuffer(b, dtype="<f8").copy()


def _errors(text: str, n: int) -> list[str | None]:
    out: list[str | None] = [None] * n
    for i, e in json.loads(text).items():
        out[int(i)] = e
    return out


def _jsonable(x: Any) -> Any:
    return json.loads(json.dumps(x, sort_keys=True, default=repr))


_VERDICT_ONLY = {"must_meet"}  # step keys that change no evaluation, only how the run is judged


def content_hash(run: LoadedRun) -> str:
    """SHA-256 of the run file's parsed content (canonical JSON): a resume compares this, so that
    comments, blank lines and layout are not a change, nor the steps' verdict-only keys (``must_meet``)."""
    content = run.config.model_dump(mode="json", exclude={"steps": {"__all__": _VERDICT_ONLY}})
    content["steps"] = [_without_empty_hold(s) for s in content.get("steps", [])]
    content["setups"] = {n: _without_empty_hold(s) for n, s in content.get("setups", {}).items()}
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()


def step_definition(run: LoadedRun, problem: StepProblem, start: dict[str, float]) -> str:
    """Everything that enters the evaluations and the path of a step, as canonical JSON.

    The step's own configuration (set-ups, cases, overrides, solver and its options, and whatever
    step options later come, except the verdict-only ``must_meet``), the configuration of its free
    tunables, the physical start values of all tunables, its criteria with their effective role,
    demand, target and scaling, the analyses they use and the cases' parameters, the run's modules, and
    where the step holds tunables the held result files (file name, step, SHA-256 of the file's bytes: a
    changed held file changes the definition, a checkout moved elsewhere does not). Parsed values only:
    comments and layout of the run file do not count.
    """
    cfg = run.config
    held = problem.held
    return json.dumps({
        "step": _without_empty_hold(problem.config.model_dump(mode="json", exclude=_VERDICT_ONLY)),
        "tunables": {n: cfg.tunables[n].model_dump(mode="json", exclude={"description"}) for n in problem.space.names},
        "start": {k: float(v) for k, v in start.items()},
        "criteria": [[c.key, c.case, c.analysis, c.unit, c.role, c.demand, c.target, _criterion_definition(problem, c)]
                     for c in problem.criteria],
        "analyses": {n: cfg.analyses[n].model_dump(mode="json") for n in problem.analyses},
        "cases": {n: dict(c.params) for n, c in problem.cases.items()},
        "modules": list(cfg.modules),
    } | ({"held": [[Path(s.path).name, s.step, s.sha256] for s in held.sources]} if held else {}),
        sort_keys=True, default=repr)


def _without_empty_hold(section: dict[str, Any]) -> dict[str, Any]:
    """``section`` without an empty ``hold`` key: a run file that holds nothing keeps the content hash and
    step definitions it had before held tunables existed (its records resume)."""
    return {k: v for k, v in section.items() if not (k == "hold" and not v)}


def _criterion_definition(problem: StepProblem, c: Any) -> str:
    """What makes one criterion's numbers: its own definition (which holds its analysis's function and
    step-merged args), its case's parameters, and the step's held values where it holds any (the
    evaluations' tunables do not show them)."""
    held = problem.held
    parts = [json.loads(c.definition), _jsonable(dict(problem.cases[c.case].params))]
    return json.dumps([*parts, dict(held.values)] if held else parts, sort_keys=True)


class Recorder:
    """Writes (and on resume reads) ``history.sqlite`` of one run; ``perturbation`` (``rel``, ``seed``,
    ``starts``: the perturbed start values, :func:`mops.commands.runner.perturbed_starts`) goes into
    ``meta`` beside the run file's hashes.

    The run folder (:class:`mops.record.runfolder.LockedRunFolder`) has checked the record against the run file.
    """

    def __init__(self, path: str | Path, *, run: str, sha256: str, content: str = "",
                 perturbation: dict[str, Any] | None = None):
        self.path = Path(path)
        self.db = sqlite3.connect(self.path)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=NORMAL")
        self.db.executescript(_SCHEMA)
        meta = dict(self.db.execute("SELECT key, value FROM meta"))
        if meta:
            try:
                _check_schema(self.path, meta)
            except SchemaMismatch:
                self.db.close()
                raise
        self._by_problem: dict[int, tuple[StepProblem, int]] = {}
        with self.db:
            self.db.executemany("INSERT OR REPLACE INTO meta VALUES (?, ?)",
                                [("run", run), ("sha256", sha256), ("content_sha256", content),
                                 ("schema", SCHEMA_VERSION)])
            if perturbation is None:
                self.db.execute("DELETE FROM meta WHERE key = 'perturbation'")
            else:
                self.db.execute("INSERT OR REPLACE INTO meta VALUES ('perturbation', ?)",
                                (json.dumps(perturbation, sort_keys=True),))

    def close(self) -> None:
        """Close the database (all rows are already committed)."""
        self.db.close()

    def _layout(self, problem: StepProblem) -> int:
        """The layout id of ``problem``'s criteria: found in the record or added (once per problem)."""
        known = self._by_problem.get(id(problem))
        if known is not None:
            return known[1]
        rows = [[c.setup, c.name, c.case, c.role, c.unit, c.demand, c.target, _criterion_definition(problem, c)]
                for c in problem.criteria]
        found = None
        for (lid,) in self.db.execute("SELECT DISTINCT layout_id FROM layouts").fetchall():
            have = self.db.execute("SELECT setup, name, case_name, role, unit, demand, target, definition FROM layouts "
                                   "WHERE layout_id = ? ORDER BY position", (lid,)).fetchall()
            if [list(r) for r in have] == rows:
                found = lid
                break
        if found is None:
            found = (self.db.execute("SELECT MAX(layout_id) FROM layouts").fetchone()[0] or 0) + 1
            with self.db:
                self.db.executemany("INSERT INTO layouts VALUES (?,?,?,?,?,?,?,?,?,?)",
                                    [(found, i, *r) for i, r in enumerate(rows)])
        self._by_problem[id(problem)] = (problem, found)  # holds the problem, so its id stays unique
        return found

    def record(self, problem: StepProblem, ev: Evaluation) -> None:
        """Commit one evaluation of ``problem`` with all its criteria."""
        lid = self._layout(problem)
        with self.db:
            self.db.execute(
                "INSERT INTO evaluations(step_index, step, layout_id, tunables, minmax, maxcv, n_failed, seconds, "
                "raw, scaled, errors) VALUES (?,?,?,?,?,?,?,?,?,?,?)",
                (problem.index, problem.config.name, lid, json.dumps(ev.tunables, sort_keys=True), _num(ev.minmax),
                 ev.maxcv, sum(e is not None for e in ev.errors), ev.seconds, _blob(ev.values), _blob(ev.scaled),
                 json.dumps({i: e for i, e in enumerate(ev.errors) if e is not None})),
            )

    def recorded(self, problem: StepProblem
                 ) -> Iterator[tuple[dict[str, float], np.ndarray, np.ndarray, list[str | None]]]:
        """Recorded evaluations of ``problem``'s step made with the same criteria layout."""
        lid = self._layout(problem)
        for tunables, raw, scaled, errors in self.db.execute(
                "SELECT tunables, raw, scaled, errors FROM evaluations WHERE step_index = ? AND layout_id = ? "
                "ORDER BY id",
                (problem.index, lid)).fetchall():
            yield json.loads(tunables), _array(raw), _array(scaled), _errors(errors, len(problem.criteria))

    def save_step(self, index: int, name: str, result: dict[str, Any], definition: str) -> None:
        """Commit a completed step's result with its definition (:func:`step_definition`)."""
        with self.db:
            self.db.execute("INSERT OR REPLACE INTO steps VALUES (?,?,?,?)",
                            (index, name, json.dumps(result), definition))

    def step_result(self, index: int, definition: str) -> dict[str, Any] | None:
        """The recorded result of step ``index`` if it completed under ``definition``."""
        row = self.db.execute("SELECT result FROM steps WHERE step_index = ? AND definition = ?",
                              (index, definition)).fetchone()
        return json.loads(row[0]) if row else None

    def forget_steps(self, first: int) -> None:
        """Drop the results of step ``first`` and every later step (they are being re-run); their
        evaluations stay (a re-run takes those made under the same criteria definitions)."""
        with self.db:
            self.db.execute("DELETE FROM steps WHERE step_index >= ?", (first,))


def _read_only(path: str | Path) -> sqlite3.Connection:
    """A read-only connection to a record whose schema version is checked (:class:`SchemaMismatch`)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no run record")
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        _check_schema(path, dict(db.execute("SELECT key, value FROM meta")))
    except BaseException:
        db.close()
        raise
    return db


def read_meta(path: str | Path) -> dict[str, str]:
    """The ``meta`` table of a record (``run``, ``sha256``, ``content_sha256``, ``schema``; empty if it has
    none), its schema version checked (:class:`SchemaMismatch`); :class:`mops.errors.RunFolderError` if the
    file is not a readable record.

    Parameters
    ----------
    path : str or Path
        The record (``history.sqlite``).

    Returns
    -------
    dict of str to str
        The meta table.
    """
    meta = runfolder.read_meta(Path(path))
    _check_schema(Path(path), meta)
    return meta


def read_steps(path: str | Path) -> list[dict[str, Any]]:
    """The results of the completed steps, in step order (the ``steps`` entries of ``result.json``).

    Parameters
    ----------
    path : str or Path
        The record (``history.sqlite``).

    Returns
    -------
    list of dict
        The completed steps' results.
    """
    db = _read_only(path)
    try:
        return [json.loads(r) for (r,) in db.execute("SELECT result FROM steps ORDER BY step_index")]
    finally:
        db.close()


def read_history(path: str | Path, after_id: int = 0) -> list[dict[str, Any]]:
    """The recorded evaluations with an id above ``after_id`` (default: all): ``{"id", "step",
    "step_index", "tunables", "minmax", "maxcv", "seconds", "criteria": [{"setup", "name", "case", "role",
    "unit", "demand", "target", "value", "scaled", "error"}]}``
    (``value`` None where the criterion failed).

    Parameters
    ----------
    path : str or Path
        The record (``history.sqlite``).
    after_id : int, default 0
        Only evaluations committed after the one with this id (ids grow in commit order from 1).

    Returns
    -------
    list of dict
        One dict per evaluation, in commit order (values in each criterion's unit, ``seconds`` in s).
    """
    db = _read_only(path)
    try:
        db.execute("BEGIN")  # one snapshot for both queries: a live run may commit a new layout in between
        layouts: dict[int, list[tuple]] = {}
        for row in db.execute("SELECT layout_id, setup, name, case_name, role, unit, demand, target FROM layouts "
                              "ORDER BY layout_id, position"):
            layouts.setdefault(row[0], []).append(row[1:])
        out = []
        for eid, si, step, lid, tun, mm, cv, sec, raw, scaled, errors in db.execute(
                "SELECT id, step_index, step, layout_id, tunables, minmax, maxcv, seconds, raw, scaled, errors "
                "FROM evaluations WHERE id > ? ORDER BY id", (after_id,)):
            lay = layouts[lid]
            crit = [{"setup": s, "name": n, "case": c, "role": r, "unit": u, "demand": d, "target": t,
                     "value": None if np.isnan(v) else float(v), "scaled": float(sc), "error": e}
                    for (s, n, c, r, u, d, t), v, sc, e in zip(lay, _array(raw), _array(scaled),
                                                               _errors(errors, len(lay)))]
            out.append({"id": eid, "step_index": si, "step": step, "tunables": json.loads(tun), "minmax": mm,
                        "maxcv": cv, "seconds": sec, "criteria": crit})
        return out
    finally:
        db.close()
