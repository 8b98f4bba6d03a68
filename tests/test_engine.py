"""The engine end to end on the toy set-up: roles, demands, equality, passive, failures, caching."""

import json
from collections import Counter

import numpy as np
import pytest

import toy_setup
from conftest import TOY_RUN, reproducible
from mops.record.reader import RunFolder
from mops.record.recorder import read_history
from mops.commands.runner import run


def _criteria(step, name):
    return [c for c in step["criteria"] if c["name"] == name]


def _evals_per_step(out):
    return Counter(e.step for e in RunFolder(out).evaluations)


def test_two_steps_roles_demands_passive(toy_run, tmp_path):
    result = run(toy_run(), tmp_path / "out", report=False, progress=None)
    one, two = result["steps"]
    # step 1: min-max of k((a-1)^2+b^2+c^2) and k((a+1)^2+b^2+c^2), c = 0.5 fixed: a = b = 0, value 1.25
    assert one["minmax"] == pytest.approx(1.25, abs=1e-6)
    assert one["tunables"]["a"] == pytest.approx(0.0, abs=1e-4)
    assert one["tunables"]["c"] == 0.5  # not free in step 1
    assert {c["role"] for c in one["criteria"]} == {"objective"}
    # step 2: first.* became inequalities with demand 5; near is the objective; sum is passive
    assert {c["role"] for c in _criteria(two, "left")} == {"inequality"}
    assert all(c["demand"] == 5.0 for c in _criteria(two, "left") + _criteria(two, "right"))
    assert all(c["scaled"] <= 5.0 + 1e-6 for c in _criteria(two, "left") + _criteria(two, "right"))
    assert all(c["scaled"] <= 1.0 + 1e-6 for c in _criteria(two, "bpos"))
    assert [c["case"] for c in _criteria(two, "near")] == ["nominal"]   # criterion restricted to nominal
    assert len(_criteria(two, "left")) == 3                             # nominal + heavy[k=2.0], heavy[k=3.0]
    # near = a^2 + b^2 + (c - 2)^2 pulls c up until the heavy[k=3.0] constraints bind:
    # 3 (1 + b^2 + c^2) = 5 at a = 0
    t = two["tunables"]
    assert t["c"] == pytest.approx(np.sqrt(2.0 / 3.0 - t["b"] ** 2 - t["a"] ** 2), abs=1e-4)
    assert max(c["scaled"] for c in _criteria(two, "left")) == pytest.approx(5.0, abs=1e-5)
    assert two["feasible"]
    sums = _criteria(two, "sum")
    assert {c["role"] for c in sums} == {"passive"}
    assert sums[0]["value"] == pytest.approx(two["tunables"]["a"] + two["tunables"]["b"])
    assert two["minmax"] == pytest.approx(max(c["scaled"] for c in two["criteria"] if c["role"] == "objective"))


def test_result_json_public_format(toy_run, tmp_path):
    run(toy_run(), tmp_path / "out", report=False, progress=None)
    data = json.loads((tmp_path / "out" / "result.json").read_text())
    for step in data["steps"]:
        assert {"name", "solver", "minmax", "nfev", "tunables", "criteria"} <= set(step)
        for c in step["criteria"]:
            assert {"setup", "case", "name", "role", "unit", "value", "scaled"} <= set(c)


def test_shared_analysis_computed_once_per_case_and_point(toy_run, tmp_path):
    toy_setup.CALLS.clear()
    out = tmp_path / "out"
    run(toy_run(), out, report=False, progress=None)
    n = _evals_per_step(out)
    # 'pt' feeds left, right (set-up first) and near, bpos (set-up second): one call per case and point
    assert toy_setup.CALLS["point"] == n["one"] * 1 + n["two"] * 3
    assert toy_setup.CALLS["other"] == n["two"] * 3


def test_equality_criterion_reaches_target(toy_run, tmp_path):
    text = TOY_RUN.replace(
        'sum:  {analysis: other, function: "toy_setup:coord", args: {name: s}, unit: "-", role: passive}',
        'sum:  {analysis: other, function: "toy_setup:coord", args: {name: s}, unit: "-", role: equality, target: 0.7, '
        'cases: [nominal]}')
    result = run(toy_run(text), tmp_path / "out", report=False, progress=None)
    two = result["steps"][1]
    assert two["tunables"]["a"] + two["tunables"]["b"] == pytest.approx(0.7, abs=1e-6)
    assert two["feasible"]


@pytest.mark.parametrize("kind", ["fail_above", "nan_above"])
def test_failures_get_failure_value_and_are_recorded(toy_run, tmp_path, kind):
    # the start a = 0.9 lies next to the failing region a > 1, which pattern search's first polls enter
    # (a start inside it would stop the run: every case fails there)
    text = TOY_RUN.replace("a: {start: 1.5,", "a: {start: 0.9,")
    text = text.replace("solver: {method: sqp}}\n  - {name: two", "solver: {method: pattern, max_evals: 400}}\n  - {name: two")
    text = text.replace('pt: {function: "toy_setup:point"}', f'pt: {{function: "toy_setup:point", args: {{{kind}: 1.0}}}}')
    text = text.replace('args: {a0: 1.0}, unit: "-"}', 'args: {a0: 1.0}, unit: "-", failure_value: 7.0}')
    out = tmp_path / "out"
    result = run(toy_run(text), out, report=False, progress=None)
    failed = [(c["name"], c["scaled"], c["error"], c["value"]) for h in read_history(out / "history.sqlite")
              for c in h["criteria"] if c["error"] is not None]
    assert failed, "points with a > 1.0 must fail"
    word = "RuntimeError: toy analysis fails" if kind == "fail_above" else "criterion value is nan"
    assert all(word in e for _, _, e, _ in failed)
    scaled = {n: s for n, s, _, _ in failed}
    assert scaled["left"] == 7.0 and scaled["right"] == 10.0   # configured and default failure values
    assert all(v is None for *_, v in failed)
    assert result["steps"][0]["minmax"] == pytest.approx(1.25, abs=1e-2)  # the run went on and solved


def test_existing_record_is_not_overwritten(toy_run, tmp_path):
    from mops.commands.runner import RunFolderExists

    path, out = toy_run(), tmp_path / "out"
    run(path, out, report=False, progress=None)
    with pytest.raises(RunFolderExists, match="--resume"):
        run(path, out, report=False, progress=None)
    run(path, out, report=False, progress=None, force=True)
    assert (out / "generations" / "1" / "history.sqlite").exists()


@pytest.mark.parametrize("backend", ["loky", "dask"])
def test_parallel_expensive_analyses_match_serial(toy_run, tmp_path, backend):
    text = TOY_RUN.replace('pt: {function: "toy_setup:point"}', 'pt: {function: "toy_setup:point", cost: expensive}')
    path = toy_run(text)
    toy_setup.CALLS.clear()
    serial = run(path, tmp_path / "s", report=False, progress=None)
    assert toy_setup.CALLS["point"] > 0
    toy_setup.CALLS.clear()
    parallel = run(path, tmp_path / "p", report=False, progress=None, jobs=2, backend=backend)
    assert toy_setup.CALLS["point"] == 0          # every 'pt' call ran in worker processes
    assert reproducible(serial) == reproducible(parallel)   # and gave the same numbers


def test_failure_on_every_case_at_the_start_point_stops_the_run(toy_run, tmp_path):
    from mops.errors import StartPointFailure

    text = TOY_RUN.replace('pt: {function: "toy_setup:point"}', 'pt: {function: "toy_setup:point", args: {fail_above: -10.0}}')
    with pytest.raises(StartPointFailure, match=r"\[one\] first.left failed on every case \(1\) at the step's start "
                                                r"point: analysis 'pt' failed on nominal: RuntimeError") as exc:
        run(toy_run(text), tmp_path / "out", report=False, progress=None)
    assert "Traceback" in exc.value.detail and "toy_setup.py" in exc.value.detail
    assert not (tmp_path / "out" / "result.json").exists()
