"""The typed run record: RunFolder reads a run folder as objects, checks the schema version, and
re-evaluates a step's problem at a design."""

import json

import pytest

import toy_setup
from conftest import TOY_RUN
from mops.record.reader import RunFolder, evaluate_design
from mops.record.recorder import SCHEMA_VERSION, Recorder, SchemaMismatch
from mops.commands.runner import run


@pytest.fixture
def toy_folder(toy_run, tmp_path):
    out = tmp_path / "out"
    result = run(toy_run(), out, report=False, progress=None)
    return out, result


def test_steps_tunables_criteria_as_objects(toy_folder):
    out, result = toy_folder
    folder = RunFolder(out)
    assert folder.name == "toy" and folder.finished and folder.machine == result["machine"]
    assert [s.name for s in folder.steps] == ["one", "two"]
    two = folder.step()
    assert two is folder.step("two") is folder.step(1)
    raw = result["steps"][1]
    assert two.minmax == raw["minmax"] and two.feasible and two.status == raw["status"] == "converged"
    assert two.values == raw["tunables"]
    assert two.tunables["c"].unit == "s" and two.tunables["c"].free and (two.tunables["c"].lower, two.tunables["c"].upper) == (0.1, 10.0)
    assert not folder.step("one").tunables["c"].free
    left = two.criterion("first.left", "heavy[k=3.0]")
    assert left.role == "inequality" and left.demand == 5.0 and left.unit == "-"
    assert [(c.key, c.case, c.value, c.scaled) for c in two.criteria] == \
        [(f"{c['setup']}.{c['name']}", c["case"], c["value"], c["scaled"]) for c in raw["criteria"]]
    assert [s["minmax"] for s in two.starts] == [raw["minmax"]] and two.starts == raw["starts"]  # one start
    assert two.added_cases is None and two.timings == raw["timings"] and two.timings["nfev"] >= 1


def test_optional_keys_of_other_issues_are_read(toy_folder):
    out, result = toy_folder
    result["machine"] = {"cpu": "x"}
    result["steps"][0] |= {"status": "converged", "starts": [{"x": 1}], "added_cases": ["worst"], "timings": {"total_s": 1.5}}
    (out / "result.json").write_text(json.dumps(result))
    one = RunFolder(out).step("one")
    assert RunFolder(out).machine == {"cpu": "x"}
    assert (one.status, one.starts, one.added_cases, one.timings) == ("converged", [{"x": 1}], ["worst"], {"total_s": 1.5})


def test_evaluations_match_the_solver_count(toy_folder):
    out, result = toy_folder
    evs = RunFolder(out).evaluations
    for s in result["steps"]:
        mine = [e for e in evs if e.step == s["name"]]
        assert len(mine) >= s["nfev"] > 0
        assert all(len(e.criteria) == len(s["criteria"]) and e.seconds >= 0 for e in mine)
    assert [e.id for e in evs] == sorted(e.id for e in evs)


def test_half_finished_run_reads_completed_steps_from_the_record(toy_folder):
    out, result = toy_folder
    (out / "result.json").unlink()
    folder = RunFolder(out)
    assert not folder.finished and folder.name == "toy"
    assert [s.name for s in folder.steps] == ["one", "two"]
    assert folder.step().values == result["steps"][1]["tunables"]


def test_other_schema_version_is_refused_naming_both(toy_folder, tmp_path):
    out, _ = toy_folder
    rec = Recorder(tmp_path / "other.sqlite", run="toy", sha256="0" * 64)
    rec.db.execute("UPDATE meta SET value = '999' WHERE key = 'schema'")
    rec.db.commit()
    rec.close()
    (out / "history.sqlite").unlink()
    (tmp_path / "other.sqlite").rename(out / "history.sqlite")
    with pytest.raises(SchemaMismatch, match=rf"version 999.*version {SCHEMA_VERSION}"):
        RunFolder(out)
    with pytest.raises(SchemaMismatch, match="999"):
        Recorder(out / "history.sqlite", run="toy", sha256="0" * 64)


def test_evaluate_reproduces_the_recorded_result(toy_folder):
    out, result = toy_folder
    toy_setup.CALLS.clear()
    again = RunFolder(out).evaluate()
    two = result["steps"][1]
    assert again.step == "two" and again.minmax == pytest.approx(two["minmax"], rel=1e-12)
    assert [c.value for c in again.criteria] == pytest.approx([c["value"] for c in two["criteria"]], rel=1e-12)
    assert [c.scaled for c in again.criteria] == pytest.approx([c["scaled"] for c in two["criteria"]], rel=1e-12)
    # the analysis results come back for replay: one per (analysis, case), computed once each
    assert set(again.results) == {(a, c) for a in ("pt", "other") for c in two["cases"]}
    assert again.results[("pt", "heavy[k=3.0]")]["k"] == 3.0
    assert toy_setup.CALLS["point"] == 3


def test_evaluate_at_another_design_step_and_cases(toy_folder, toy_run):
    out, _ = toy_folder
    folder = RunFolder(out)
    ev = folder.evaluate({"a": 1.0, "b": 0.0}, step="one", cases=["heavy"])
    assert ev.step == "one" and {c.case for c in ev.criteria} == {"heavy[k=2.0]", "heavy[k=3.0]"}
    left = {c.case: c.value for c in ev.criteria if c.name == "left"}
    c = folder.step("one").values["c"]     # not given: the step's recorded value
    assert left["heavy[k=3.0]"] == pytest.approx(3.0 * c**2)
    # the same from the run file alone: tunables not given take their start values (c = 0.5)
    direct = evaluate_design(toy_run(TOY_RUN), {"a": 1.0, "b": 0.0}, "one", ["heavy"])
    assert {c.case: c.value for c in direct.criteria if c.name == "left"}["heavy[k=3.0]"] == pytest.approx(3.0 * 0.25)
    with pytest.raises(KeyError, match="no tunables zz"):
        folder.evaluate({"zz": 1.0})
    with pytest.raises(KeyError, match="no step 'nine'"):
        folder.evaluate(step="nine")
