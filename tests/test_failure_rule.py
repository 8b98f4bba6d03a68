"""Failures are not success; bad input is named (run file, modules, --out, dask options, case count)."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import TOY_RUN

from criteria import montecarlo
from criteria.types import SampleSet
from mops import registry
from mops.cli import main
from mops.runfile import ConfigError, load_run
from mops.errors import EXIT_ERROR, EXIT_UNMET, MopsError, StartPointFailure
from mops.commands.runner import run

TESTS = Path(__file__).parent


def _cli(*args: str, cwd: Path | None = None, tests_on_path: bool = True) -> subprocess.CompletedProcess:
    path = [str(TESTS)] if tests_on_path else []
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([*path, os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "mops.cli", *args], env=env, capture_output=True, text=True,
                          timeout=120, cwd=cwd)


# -- the failure rule ---------------------------------------------------------------------------------
def test_failed_criteria_at_the_result_make_the_step_infeasible_and_the_exit_code_1(toy_run, tmp_path):
    # a passive criterion that fails near the optimum a = 0 (not at the start a = 1.5)
    # (step one alone: step two would start at that result, where the criterion fails on every case)
    text = TOY_RUN.replace('      right: {analysis: pt', '      low: {analysis: pt, function: "toy_setup:fails_below", '
                           'args: {name: a, limit: 0.5}, unit: "-", role: passive}\n      right: {analysis: pt')
    path = toy_run(text[:text.index("  - {name: two")])
    p = _cli("run", str(path), "--out", str(tmp_path / "out"), "--no-report")
    assert p.returncode == EXIT_UNMET, p.stderr
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("mops: not met: step one: 1 failed criteria (first.low on nominal)"), last
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    one = result["steps"][0]
    assert one["feasible"] is False and one["failed_criteria"] == ["first.low on nominal"]
    assert one["max_violation"] == 0.0    # feasible by its constraints: infeasible by the failure alone


def test_infeasible_step_exits_1_naming_the_step(toy_run, tmp_path):
    text = TOY_RUN.replace('demands: {"first.*": 5.0}', 'demands: {"first.*": 0.01}')
    p = _cli("run", str(toy_run(text)), "--out", str(tmp_path / "out"), "--no-report", "--json")
    assert p.returncode == EXIT_UNMET, p.stderr
    assert "mops: not met: step two: infeasible (max violation" in p.stderr.strip().splitlines()[-1]
    summary = json.loads(p.stdout)
    assert [s["feasible"] for s in summary["steps"]] == [True, False] and summary["unmet"][0].startswith("step two")


_STEP_TWO = """  - {name: two, setups: [first, second], roles: {"first.*": inequality}, demands: {"first.*": 5.0},
     solver: {method: sqp}}
"""


def _with_stone(text: str = TOY_RUN, demand: str = "0.01") -> str:
    """The toy run with step two an infeasible stepping stone (demand ``demand``, ``must_meet: false``)
    and a step three that carries on from it with step two's original, met demand."""
    assert text.endswith(_STEP_TWO)
    stone = _STEP_TWO.replace("{name: two,", "{name: two, must_meet: false,").replace('5.0}', f'{demand}}}')
    return text[: -len(_STEP_TWO)] + stone + _STEP_TWO.replace("{name: two,", "{name: three,")


def test_infeasible_stepping_stone_is_shown_and_recorded_but_does_not_fail_the_run(toy_run, tmp_path):
    """``must_meet: false`` on an infeasible intermediate step, a met step after it: exit 0, the stone
    shown INFEASIBLE (must_meet: false) and recorded so, in result.json, the --json line and the record."""
    from mops.record.reader import RunFolder

    p = _cli("run", str(toy_run(_with_stone())), "--out", str(tmp_path / "out"), "--no-report")
    assert p.returncode == 0, p.stderr
    assert "INFEASIBLE (must_meet: false)" in p.stdout and "not met" not in p.stderr
    steps = json.loads((tmp_path / "out" / "result.json").read_text())["steps"]
    assert [(s["feasible"], s["must_meet"]) for s in steps] == [(True, True), (False, False), (True, True)]
    assert [s.must_meet for s in RunFolder(tmp_path / "out").steps] == [True, False, True]
    # the same run file without the key: step two makes the run unmet
    plain = _cli("run", str(toy_run(_with_stone().replace(" must_meet: false,", ""), "plain.yaml")),
                 "--out", str(tmp_path / "plain"), "--no-report", "--json")
    assert plain.returncode == EXIT_UNMET and json.loads(plain.stdout)["unmet"][0].startswith("step two")
    assert [s["must_meet"] for s in json.loads(plain.stdout)["steps"]] == [True, True, True]


def test_stepping_stone_with_failed_criteria_still_fails_the_run(toy_run, tmp_path):
    """Failed criteria always count: a stone whose result has them exits 1 and is shown FAILED."""
    text = TOY_RUN.replace('      right: {analysis: pt', '      low: {analysis: pt, function: "toy_setup:fails_below", '
                           'args: {name: a, limit: 0.5}, unit: "-", role: passive}\n      right: {analysis: pt')
    text = text.replace("{name: one,", "{name: one, must_meet: false,")
    after = "  - {name: two, setups: [second], solver: {method: sqp}}\n"  # without the failing criterion
    p = _cli("run", str(toy_run(text[:text.index("  - {name: two")] + after)), "--out", str(tmp_path / "out"),
             "--no-report")
    assert p.returncode == EXIT_UNMET, p.stderr
    assert "step one: 1 failed criteria" in p.stderr.strip().splitlines()[-1]
    assert any(line.startswith("step one") and "FAILED" in line for line in p.stdout.splitlines())


def test_stepping_stone_key_on_the_last_step_is_refused_with_its_line(toy_run):
    text = TOY_RUN.replace("{name: two,", "{name: two, must_meet: false,")
    with pytest.raises(ConfigError, match=r"toy.yaml:\d+: steps\[1\]\.must_meet: the last step's result"):
        load_run(toy_run(text))


def test_resume_takes_a_switched_stepping_stone_key_without_solving_again(toy_run, tmp_path):
    """``must_meet`` changes no evaluation: a finished run resumes with it switched (no new evaluation,
    the same numbers) and the verdict follows the run file now."""
    from mops.record.reader import RunFolder

    out = tmp_path / "out"
    first = _cli("run", str(toy_run(_with_stone().replace(" must_meet: false,", ""))), "--out", str(out),
                 "--no-report")
    assert first.returncode == EXIT_UNMET, first.stderr
    n_before = len(RunFolder(out).evaluations)
    again = _cli("run", str(toy_run(_with_stone())), "--out", str(out), "--resume", "--no-report")
    assert again.returncode == 0, again.stderr
    folder = RunFolder(out)
    assert len(folder.evaluations) == n_before and [s.must_meet for s in folder.steps] == [True, False, True]


def test_start_point_failure_stops_with_traceback_and_exit_2(toy_run, tmp_path):
    text = TOY_RUN.replace('pt: {function: "toy_setup:point"}', 'pt: {function: "toy_setup:point", args: {fail_above: 1.0}}')
    p = _cli("run", str(toy_run(text)), "--out", str(tmp_path / "out"), "--no-report")
    assert p.returncode == EXIT_ERROR
    assert "Traceback" in p.stderr and "toy_setup.py" in p.stderr
    assert p.stderr.strip().splitlines()[-1].startswith("mops: [one] first.left failed on every case (1)")


def test_passive_criterion_failing_on_every_case_at_the_start_does_not_stop_the_run(toy_run, tmp_path):
    # fails wherever a < 2, the start a = 1.5 included: shown and listed, but nothing the solver uses
    text = TOY_RUN.replace('      right: {analysis: pt', '      low: {analysis: pt, function: "toy_setup:fails_below", '
                           'args: {name: a, limit: 2.0}, unit: "-", role: passive}\n      right: {analysis: pt')
    # (step one alone: step two makes every criterion of "first" an inequality, which must stop)
    result = run(toy_run(text[:text.index("  - {name: two")]), tmp_path / "out", report=False, progress=None)
    one = result["steps"][0]
    assert one["failed_criteria"] == ["first.low on nominal"] and one["feasible"] is False
    assert one["tunables"]["a"] == pytest.approx(0.0, abs=1e-4)  # the objectives were still min-maxed


def test_unknown_name_in_a_criterion_is_reported_with_the_names_the_result_has(toy_run, tmp_path):
    text = TOY_RUN.replace('  other: {function: "toy_setup:other"}', '  other: {function: "toy_setup:other"}\n'
                           '  mc: {function: "toy_setup:samples"}')
    text = text.replace('      right:', '      spread: {analysis: mc, function: "criteria.montecarlo:mean", '
                        'args: {name: xx}, unit: "-", role: passive}\n      right:')
    with pytest.raises(StartPointFailure, match=r"first.spread failed .*no quantity 'xx'; it has \['x'\]"):
        run(toy_run(text), tmp_path / "out", report=False, progress=None)


def test_monte_carlo_criteria_with_every_sample_failed_return_their_bad_value():
    s = SampleSet({"x": np.array([np.nan, 1.0, 2.0])}, failed=np.array([True, True, True]))
    assert montecarlo.exceedance_probability(s, "x", limit=0.0) == 1.0
    assert montecarlo.failed_fraction(s, "x") == 1.0
    for f in (montecarlo.mean, montecarlo.stdev, montecarlo.limit_value, montecarlo.tail_limit_gpd):
        assert f(s, "x", all_failed=500.0) == 500.0
        with pytest.raises(ValueError, match="valid samples"):
            f(s, "x")
    some = SampleSet({"x": np.array([np.nan, 1.0, 2.0])})
    assert montecarlo.mean(some, "x", all_failed=500.0) == 1.5     # not all failed: the statistic


def test_all_failed_monte_carlo_batch_at_the_start_is_a_bad_design_not_a_stop(toy_run, tmp_path):
    text = TOY_RUN.replace('  other: {function: "toy_setup:other"}', '  other: {function: "toy_setup:other"}\n'
                           '  mc: {function: "toy_setup:samples", args: {fail_all_above: 1.0}}')
    text = text.replace('      right:', '      lim: {analysis: mc, function: "criteria.montecarlo:limit_value", '
                        'args: {name: x, all_failed: 100.0}, unit: "-", good_high: 3.0, bad_high: 5.0}\n      right:')
    # pattern search leaves the flat all-failed plateau (a gradient sees none)
    text = text.replace("solver: {method: sqp}}\n  - {name: two", "solver: {method: pattern, max_evals: 200}}\n  - {name: two")
    result = run(toy_run(text), tmp_path / "out", report=False, progress=None)
    from mops.record.recorder import read_history

    first = read_history(tmp_path / "out" / "history.sqlite")[0]
    lim = next(c for c in first["criteria"] if c["name"] == "lim")
    assert first["tunables"]["a"] == 1.5 and lim["value"] == 100.0 and lim["error"] is None
    assert result["steps"][0]["tunables"]["a"] <= 1.0 + 1e-9   # the optimiser left the all-failed region


def test_engine_errors_share_one_base_class():
    from mops.record.recorder import RecordMismatch
    from mops.commands.runner import RunFolderExists, SchedulerUnavailable

    for cls in (ConfigError, RecordMismatch, RunFolderExists, registry.UnknownPlugin, SchedulerUnavailable):
        assert issubclass(cls, MopsError)


def test_cli_reports_error_types_that_plug_ins_declare(capsys):
    class GridTooCoarse(Exception):
        """A plug-in's bad-input error that is no ValueError."""

    class Model:
        def add_arguments(self, parser):
            pass

        def trim(self, args):
            raise GridTooCoarse("the trim grid is too coarse for this model")

        linearize = trim

    registry.register_model("coarse_toy", Model())
    registry.register_error(GridTooCoarse)
    assert main(["trim", "coarse_toy"]) == EXIT_ERROR
    assert capsys.readouterr().err.strip() == "mops trim: the trim grid is too coarse for this model"


# -- size -------------------------------------------------------------------------------------------
def test_too_many_cases_are_refused_before_expansion(toy_run):
    text = TOY_RUN.replace("heavy: {grid: {k: [2.0, 3.0]}}",
                           "heavy: {grid: {k: {linspace: [1, 2, 200]}, m: {linspace: [1, 2, 200]}, "
                           "n: {linspace: [1, 2, 200]}}}")
    t0 = time.perf_counter()
    with pytest.raises(ConfigError, match=r"toy.yaml:\d+: cases: 8000001 cases \(grids expanded\) exceed "
                                          r"max_cases = 10000"):
        load_run(toy_run(text))
    print(f"refused 8e6 cases in {time.perf_counter() - t0:.3f} s")
    with pytest.raises(ConfigError, match="3 cases .* exceed max_cases = 2"):
        load_run(toy_run("max_cases: 2\n" + TOY_RUN))
    assert len(load_run(toy_run("max_cases: 3\n" + TOY_RUN)).cases) == 3


def test_each_step_start_says_cases_times_analyses(toy_run, tmp_path):
    stream = io.StringIO()
    run(toy_run(), tmp_path / "out", report=False, progress=stream)
    text = stream.getvalue()
    assert "[one] 1 case x 1 analysis: 1 analysis run per evaluation" in text
    assert "[two] 3 cases x 2 analyses: 6 analysis runs per evaluation" in text


# -- dask options ---------------------------------------------------------------------------------------
def test_scheduler_without_dask_backend_is_an_error(toy_run, tmp_path):
    p = _cli("run", str(toy_run()), "--out", str(tmp_path / "out"), "--scheduler", "tcp://127.0.0.1:1")
    assert p.returncode == 2 and "--scheduler needs --backend dask" in p.stderr
    assert not (tmp_path / "out").exists()


def test_unresponsive_scheduler_fails_in_the_stated_time_and_leaves_no_record(toy_run, tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    from mops.commands import runner

    monkeypatch.setattr(runner, "SCHEDULER_TIMEOUT_S", 1.0)
    text = TOY_RUN.replace('pt: {function: "toy_setup:point"}', 'pt: {function: "toy_setup:point", cost: expensive}')
    t0 = time.perf_counter()
    with pytest.raises(runner.SchedulerUnavailable, match=r"--scheduler tcp://127.0.0.1:1: no Dask scheduler to "
                                                          r"connect to \(waited at most 1 s\)"):
        run(toy_run(text), tmp_path / "out", jobs=2, backend="dask", scheduler="tcp://127.0.0.1:1",
            report=False, progress=None)
    assert time.perf_counter() - t0 < 30.0       # the stated time plus start-up, not minutes
    assert not (tmp_path / "out").exists()


# -- messages and paths ---------------------------------------------------------------------------------
def test_module_next_to_the_run_file_needs_no_pythonpath(tmp_path):
    (tmp_path / "nearby.py").write_text((TESTS / "toy_setup.py").read_text())
    run_file = tmp_path / "toy.yaml"
    run_file.write_text(TOY_RUN.replace("toy_setup", "nearby"))
    p = _cli("run", str(run_file), "--out", str(tmp_path / "out"), "--no-report", tests_on_path=False, cwd=tmp_path.parent)
    assert p.returncode == 0, p.stderr


def test_module_raising_on_import_is_named_with_file_and_line(tmp_path):
    (tmp_path / "broken_mod.py").write_text("x = 1\n\nraise RuntimeError('half-written module')\n")
    run_file = tmp_path / "toy.yaml"
    run_file.write_text(TOY_RUN.replace("modules: [toy_setup]", "modules: [toy_setup, broken_mod]"))
    with pytest.raises(ConfigError, match=rf"cannot import module 'broken_mod': RuntimeError: half-written module "
                                          rf"\(at {tmp_path / 'broken_mod.py'}:3\)"):
        load_run(run_file)
    run_file.write_text(TOY_RUN.replace('other: {function: "toy_setup:other"}', 'other: {function: "broken_mod:other"}'))
    with pytest.raises(ConfigError, match=rf"analyses.other.function: cannot import module 'broken_mod': RuntimeError: "
                                          rf"half-written module \(at {tmp_path / 'broken_mod.py'}:3\)"):
        load_run(run_file)


@pytest.mark.parametrize(("content", "message"), [(b"run: toy\n\x00\x01\x02", "a binary file"),
                                                  (b"run: toy\ndescription: caf\xe9\n", ":2: not UTF-8 text")])
def test_binary_or_non_utf8_run_file_is_named(tmp_path, content, message):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    with pytest.raises(ConfigError, match=f"{path}{message}" if message.startswith(":") else f"{path}: {message}"):
        load_run(path)


def test_os_error_on_the_run_folder_names_out(toy_run, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    p = _cli("run", str(toy_run()), "--out", str(blocker / "sub"), "--no-report")
    assert p.returncode == 2
    assert p.stderr.strip() == f"mops: --out {blocker / 'sub'}: cannot create the run folder: Not a directory"
