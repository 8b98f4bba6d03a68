"""The run folder's rules: nothing destroyed (generations), one run name per folder, edits between
resumes (a step whose effective definition changed is re-run with every later one)."""

from __future__ import annotations

import json
import sqlite3

import pytest
from conftest import TOY_RUN, reproducible

from mops.errors import RunFolderError
from mops.record.recorder import RecordMismatch, read_history
from mops.commands.runner import RunFolderExists, run


def _run(path, out, **kw):
    return run(path, out, report=False, progress=None, **kw)


def _evaluations(out, step=None):
    db = sqlite3.connect(out / "history.sqlite")
    try:
        sql = "SELECT COUNT(*) FROM evaluations" + (" WHERE step = ?" if step else "")
        return db.execute(sql, (step,) if step else ()).fetchone()[0]
    finally:
        db.close()


def test_force_keeps_every_generation(toy_run, tmp_path):
    path, out = toy_run(), tmp_path / "out"
    first = _run(path, out)
    with pytest.raises(RunFolderExists, match="--resume"):
        _run(path, out)
    (out / "report").mkdir()
    (out / "report" / "mark.txt").write_text("first")
    path.write_text(TOY_RUN.replace("b: {start: 0.5,", "b: {start: 0.3,"))
    _run(path, out, force=True)
    _run(path, out, force=True)
    gens = sorted(p.name for p in (out / "generations").iterdir())
    assert gens == ["1", "2"]
    g1 = out / "generations" / "1"
    assert json.loads((g1 / "result.json").read_text()) == first       # the original record, whole
    assert (g1 / "run.yaml").read_text() == TOY_RUN                     # with its run file
    assert (g1 / "report" / "mark.txt").read_text() == "first"
    assert len(read_history(g1 / "history.sqlite")) == _evaluations(g1)  # a readable database
    assert "start: 0.3" in (out / "generations" / "2" / "run.yaml").read_text()
    assert not (out / "report").exists()   # the report moved with its record (report=False here)


def test_another_run_name_is_refused_even_with_force(toy_run, tmp_path):
    path, out = toy_run(), tmp_path / "out"
    _run(path, out)
    other = toy_run(TOY_RUN.replace("run: toy", "run: other"), name="other.yaml")
    before = (out / "result.json").read_bytes()
    for kw in ({"force": True}, {"resume": True, "force": True}, {"resume": True}):
        with pytest.raises(RunFolderError, match="holds the record of run 'toy', not 'other'"):
            _run(other, out, **kw)
    assert (out / "result.json").read_bytes() == before and not (out / "generations").exists()


def test_comments_and_layout_are_no_change(toy_run, tmp_path):
    path, out = toy_run(), tmp_path / "out"
    first = _run(path, out)
    n = _evaluations(out)
    path.write_text("# a comment\n" + TOY_RUN.replace("tunables:\n", "tunables:   # the free parameters\n\n"))
    again = _run(path, out, resume=True)           # no --force needed
    assert reproducible(again) == reproducible(first) and _evaluations(out) == n
    assert (out / "run.yaml").read_text() == path.read_text()


def test_forced_resume_reruns_the_changed_step_and_every_later_one(toy_run, tmp_path):
    path, out = toy_run(), tmp_path / "out"
    first = _run(path, out)
    n_one = _evaluations(out, "one")
    # a larger budget of step two changes only step two's definition
    changed = TOY_RUN.replace('demands: {"first.*": 5.0},\n     solver: {method: sqp}}',
                              'demands: {"first.*": 5.0},\n     solver: {method: sqp, max_evals: 400}}')
    assert changed != TOY_RUN
    path.write_text(changed)
    before = {f: (out / f).read_bytes() for f in ("run.yaml", "run.sha256", "result.json", "history.sqlite")}
    with pytest.raises(RecordMismatch, match="another version of the run file .* --force"):
        _run(path, out, resume=True)
    assert {f: (out / f).read_bytes() for f in before} == before    # the refused resume changed nothing
    resumed = _run(path, out, resume=True, force=True)
    fresh = _run(toy_run(changed, name="fresh.yaml"), tmp_path / "fresh")
    assert reproducible(resumed) == reproducible(fresh)
    assert resumed["steps"][0] == first["steps"][0] and _evaluations(out, "one") == n_one  # step one kept
    assert json.loads((out / "generations" / "1" / "result.json").read_text()) == first
    assert (out / "run.yaml").read_text() == changed


def test_forced_resume_after_a_changed_criterion_reruns_with_the_new_values(toy_run, tmp_path):
    # the criterion 'left' of step one changes its target point and its scaling
    path, out = toy_run(), tmp_path / "out"
    first = _run(path, out)
    changed = TOY_RUN.replace('left:  {analysis: pt, function: "toy_setup:sq_dist", args: {a0: 1.0}, unit: "-"}',
                              'left:  {analysis: pt, function: "toy_setup:sq_dist", args: {a0: 0.5}, unit: "-", '
                              'good_high: 0.5, bad_high: 2.5}')
    assert changed != TOY_RUN
    path.write_text(changed)
    resumed = _run(path, out, resume=True, force=True)
    fresh = _run(toy_run(changed, name="fresh.yaml"), tmp_path / "fresh")
    assert reproducible(resumed) == reproducible(fresh)                     # both steps re-run, exactly as fresh
    assert resumed["steps"][0]["tunables"] != first["steps"][0]["tunables"]
    left = next(c for c in resumed["steps"][0]["criteria"] if c["name"] == "left")
    assert left["scaling"] == {"good_high": 0.5, "bad_high": 2.5, "eps": 0.05}
    t = resumed["steps"][0]["tunables"]
    assert left["value"] == pytest.approx((t["a"] - 0.5) ** 2 + t["b"] ** 2 + (t["c"]) ** 2, rel=1e-12)
    on_disk = json.loads((out / "result.json").read_text())
    assert reproducible(on_disk) == reproducible(resumed) and on_disk["sha256"] == fresh["sha256"]


def test_changed_analysis_args_are_not_taken_from_the_record(toy_run, tmp_path):
    # the recorded evaluations of step one were made with another analysis: none may be reused
    path, out = toy_run(), tmp_path / "out"
    _run(path, out)
    n = _evaluations(out)
    changed = TOY_RUN.replace('pt: {function: "toy_setup:point"}', 'pt: {function: "toy_setup:point", args: {sleep_s: 0.0}}')
    path.write_text(changed)
    resumed = _run(path, out, resume=True, force=True)
    assert _evaluations(out) == 2 * n        # every evaluation computed again
    assert reproducible(resumed) == reproducible(_run(toy_run(changed, name="fresh.yaml"), tmp_path / "fresh"))


def test_resume_without_changes_recomputes_nothing(toy_run, tmp_path):
    path, out = toy_run(), tmp_path / "out"
    first = _run(path, out)
    n = _evaluations(out)
    assert reproducible(_run(path, out, resume=True)) == reproducible(first) and _evaluations(out) == n
