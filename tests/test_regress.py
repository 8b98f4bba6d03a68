"""mops regress: an unchanged tree passes; a changed criterion function, model parameter or scaling fails."""

import json
import os
import pickle
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

import criteria.time
from mops.cli import main
from mops.runfile import ConfigError
from mops.errors import StartPointFailure
from mops.solvers.base import OptionError
from models.jsbsim.xmldoc import Node, UnsupportedElement
from mops.commands.regress import load_suite, regress

REPO = Path(__file__).resolve().parents[1]
SETUPS = REPO / "setups"


def _suite(tmp_path: Path, entry: str, run_file: Path | None = None, *, more: tuple[str, ...] = (),
           **changes) -> Path:
    """A copy of the repository's suite in ``tmp_path`` with ``entry`` (its ``changes`` applied, no re-tuning)
    and the entries ``more`` as they are, their files named by absolute paths."""
    spec = yaml.safe_load((SETUPS / "regress.yaml").read_text())
    entries = {name: spec["entries"][name] for name in (entry, *more)}
    entries[entry].pop("rerun", None)
    for e in entries.values():
        e["run"] = str(SETUPS / e["run"])
        e["baseline"] = str(SETUPS / e["baseline"])
        for d in e["designs"].values():
            if "result" in d:
                d["result"] = str(SETUPS / d["result"])
    if run_file:
        entries[entry]["run"] = str(run_file)
    entries[entry] |= changes
    path = tmp_path / "suite.yaml"
    path.write_text(yaml.safe_dump({"suite": "test", "entries": entries}))
    return path


def test_the_repository_suite_names_committed_files():
    """``setups/regress.yaml`` (which ``.ci/run`` runs as its own step after the tests, so the suite does not run it
    again) validates, and every run file, result and baseline it names is in the repository."""
    suite = load_suite(SETUPS / "regress.yaml")
    named = [p for e in suite.entries.values()
             for p in (e.run, e.baseline, *(d.result for d in e.designs.values() if d.result))]
    assert named and [p for p in named if not (SETUPS / p).is_file()] == []


def test_json_and_junit_count_every_check(tmp_path, capsys):
    """On an unchanged tree: one JSON line, and a JUnit test case per (design, criterion, case), none failed;
    a progress line per entry on stderr."""
    junit = tmp_path / "junit.xml"
    assert main(["regress", str(_suite(tmp_path, "flutter_damping", more=("sca_longitudinal",))), "--json",
                 "--junit", str(junit)]) == 0
    printed = capsys.readouterr()
    line = json.loads(printed.out)
    assert set(line) == {"suite", "checked", "changed", "new_violations", "pass"}
    assert line["pass"] and line["changed"] == 0 and line["new_violations"] == 0
    assert re.findall(r"regress: (\w+) re-evaluated \((\d/2), \d+ s\)", printed.err) == [
        ("flutter_damping", "1/2"), ("sca_longitudinal", "2/2")]
    # flutter: 1 design x (4 x 30 + 10); sca_longitudinal: 14 criteria x 3 cases
    cases = ET.parse(junit).getroot().findall(".//testcase")
    assert len(cases) == line["checked"] == 130 + 14 * 3
    assert not ET.parse(junit).getroot().findall(".//failure")


def test_entries_in_worker_processes_give_the_checks_of_one_process(tmp_path):
    """``--jobs 2`` re-evaluates the entries in two loky workers: every check, its baseline and current numbers,
    is the serial run's, in the suite's order."""
    suite = _suite(tmp_path, "flutter_damping", more=("sca_longitudinal",))
    serial, parallel = regress(suite), regress(suite, jobs=2)
    assert serial.passed and [c.entry for c in serial.checks][-1] == "sca_longitudinal"
    assert parallel.checks == serial.checks
    # a run file's error comes back from the worker whole, as in one process (file, line and key)
    bad = tmp_path / "bad" / "example.yaml"
    bad.parent.mkdir()
    bad.write_text((SETUPS / "example.yaml").read_text().replace("run: example\n", "run: example\nrunn: 1\n", 1))
    with pytest.raises(ConfigError) as err:
        regress(_suite(tmp_path / "bad", "example", bad), jobs=2)
    assert err.value.problems == [f"{bad}:6: runn: unknown key"]


def test_a_missing_baseline_is_refused_before_any_entry_is_re_evaluated(tmp_path, monkeypatch):
    monkeypatch.setattr("mops.commands.regress._entry_now", lambda *a: pytest.fail("re-evaluated"))
    with pytest.raises(FileNotFoundError, match="no baseline for entry 'example'"):
        regress(_suite(tmp_path, "example", baseline=str(tmp_path / "none.json")))


@pytest.mark.parametrize("error", [ConfigError(["run file line 3: x: unknown key", "line 4: y"]),
                                   StartPointFailure("no start", "Traceback ..."), OptionError("max_evals", "bad"),
                                   UnsupportedElement(Node("gain", {}, "aircraft file", 7), "not imported")])
def test_the_errors_a_worker_may_raise_come_back_whole(error):
    """Worker processes (``--jobs``) send errors back pickled: type, message and fields survive."""
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error) and str(back) == str(error) and vars(back) == vars(error)


def test_changed_criterion_function_fails(tmp_path, monkeypatch, capsys):
    overshoot = criteria.time.overshoot
    monkeypatch.setattr(criteria.time, "overshoot", lambda res, **kw: 1.001 * overshoot(res, **kw))
    out = regress(_suite(tmp_path, "example"))
    bad = [c for c in out.checks if not c.passed]
    assert not out.passed and bad and {c.key for c in bad} == {"loop.OS"}
    assert all(c.now == pytest.approx(1.001 * c.base) for c in bad)
    assert main(["regress", str(tmp_path / "suite.yaml")]) == 1
    text = capsys.readouterr().out
    assert "loop.OS" in text and text.strip().splitlines()[-1].endswith("FAIL")


def test_changed_scaling_fails(tmp_path):
    text = (SETUPS / "example.yaml").read_text()
    assert "good_low: 0.7, bad_low: 0.5" in text
    changed = tmp_path / "example.yaml"
    changed.write_text(text.replace("good_low: 0.7, bad_low: 0.5", "good_low: 0.72, bad_low: 0.5"))
    out = regress(_suite(tmp_path, "example", changed))
    bad = [c for c in out.checks if not c.passed]
    assert bad and {c.key for c in bad} == {"loop.DAMP"}
    # raw equal (to rounding: the baseline may come from another machine), scaled moved
    assert all(c.now == pytest.approx(c.base, rel=1e-12) and c.now_scaled != c.base_scaled for c in bad)


def test_new_violation_fails_even_within_tolerance(tmp_path):
    text = (SETUPS / "example.yaml").read_text()
    changed = tmp_path / "example.yaml"   # a demanding gain margin: 20 dB good, 18 dB bad
    changed.write_text(text.replace("good_low: 6.0, bad_low: 4.0", "good_low: 20.0, bad_low: 18.0"))
    wide = {"*": {"abs": 1e9, "rel": 1e9, "scaled": 1e9}}
    out = regress(_suite(tmp_path, "example", changed, tolerances=wide))
    assert not out.passed and out.summary()["changed"] == 0 and out.summary()["new_violations"] > 0
    assert {c.key for c in out.checks if c.new_violation} == {"loop.gmU"}


def test_changed_model_parameter_fails(tmp_path):
    """The flutter section's structural damping 0.02 -> 0.021, in a fresh process."""
    suite = _suite(tmp_path, "flutter_damping")
    code = ("import dataclasses, sys; import models.flutter.section as s; p = s.PARAMETERS._params; "
            "p['structural_damping'] = dataclasses.replace(p['structural_damping'], nominal=0.021); "
            "from mops.cli import main; sys.exit(main(sys.argv[1:]))")
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, "-c", code, "regress", str(suite), "--json"], env=env, cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, proc.stderr
    line = json.loads(proc.stdout)
    assert not line["pass"] and line["changed"] > 0


def test_update_writes_the_baseline_and_then_passes(tmp_path):
    suite = _suite(tmp_path, "example", baseline=str(tmp_path / "base.json"))
    with pytest.raises(FileNotFoundError, match="--update"):
        regress(suite)
    first = regress(suite, update=True)
    assert first.updated == [tmp_path / "base.json"] and first.passed
    assert regress(suite).passed
    base = json.loads((tmp_path / "base.json").read_text())
    assert set(base["designs"]) == {"tuned", "start"} and base["step"] == "robust"


def test_designs_under_runs_are_refused_with_file_and_line(tmp_path):
    suite = _suite(tmp_path, "example")
    spec = yaml.safe_load(suite.read_text())
    spec["entries"]["example"]["designs"]["tuned"]["result"] = "runs/example/result.json"
    suite.write_text(yaml.safe_dump(spec))
    with pytest.raises(ConfigError, match=r"suite.yaml:\d+: entries.example.designs.tuned.result: .*runs/"):
        load_suite(suite)


def test_unknown_tunable_in_a_design_is_a_clear_error(tmp_path, capsys):
    suite = _suite(tmp_path, "example")
    spec = yaml.safe_load(suite.read_text())
    spec["entries"]["example"]["designs"]["start"]["tunables"]["kd"] = 1.0
    suite.write_text(yaml.safe_dump(spec))
    assert main(["regress", str(suite)]) == 2
    assert "entry 'example': run 'example' has no tunables kd" in capsys.readouterr().err
