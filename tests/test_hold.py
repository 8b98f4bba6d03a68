"""``hold:``: tunables held at other runs' recorded results, read when the run file loads (docs/run-file.md
"Held tunables"): values, sources with the file's SHA-256, paths relative to the run file, includes, and
the refusals (missing file or step, a held name the run tunes) with file, line and key."""

import hashlib
import json
import os
import textwrap
from pathlib import Path

import pytest

from mops.core.held import NOTHING_HELD
from mops.runfile import ConfigError, load_run

RESULT = {"run": "earlier", "steps": [{"name": "coarse", "tunables": {"g": 0.25, "h": 3.0}},
                                      {"name": "fine", "tunables": {"g": 0.5, "h": 4.0, "k": -1.0}}]}
OTHER = {"run": "other", "steps": [{"name": "only", "tunables": {"h": 7.0}}]}

RUN = """\
run: holder
modules: [toy_setup]
tunables:
  a: {start: 1.5, lower: -2.0, upper: 2.0, unit: "-"}
  c: {start: 0.5, lower: 0.1, upper: 10.0, scale: log, unit: s}
analyses:
  pt: {function: "toy_setup:point"}
setups:
  first:
    tunables: [a]
    hold: [{from: results/earlier.json, step: coarse}]
    criteria:
      left: {analysis: pt, function: "toy_setup:sq_dist", args: {a0: 1.0}, unit: "-"}
  second:
    tunables: [c]
    criteria:
      near: {analysis: pt, function: "toy_setup:sq_dist", args: {c0: 2.0}, unit: "-"}
steps:
  - {name: one, setups: [first]}
  - name: two
    setups: [first, second]
    hold:
      - {from: results/earlier.json}
      - {from: results/other.json, step: only}
  - {name: three, setups: [second]}
"""


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """A run file in ``runs/`` with its held results in ``runs/results/``."""
    (tmp_path / "runs" / "results").mkdir(parents=True)
    (tmp_path / "runs" / "results" / "earlier.json").write_text(json.dumps(RESULT))
    (tmp_path / "runs" / "results" / "other.json").write_text(json.dumps(OTHER))
    return tmp_path / "runs"


def _write(folder: Path, text: str, name: str = "holder.yaml") -> Path:
    path = folder / name
    path.write_text(textwrap.dedent(text))
    return path


def _line_of(path: Path, fragment: str, after: int = 0) -> int:
    return next(i + 1 for i, line in enumerate(path.read_text().splitlines()) if i >= after and fragment in line)


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_each_step_holds_its_setups_and_its_own_entries_the_later_winning(folder, tmp_path, monkeypatch):
    path = _write(folder, RUN)
    monkeypatch.chdir(tmp_path)  # paths are relative to the run file's folder, not to the working directory
    run = load_run(os.path.relpath(path))
    earlier, other = folder / "results" / "earlier.json", folder / "results" / "other.json"

    one = run.held_for(0)
    assert dict(one.values) == {"g": 0.25, "h": 3.0}
    assert [(s.path, s.step, s.sha256, s.tunables) for s in one.sources] == [
        (str(earlier.resolve()), "coarse", _sha(earlier), ("g", "h"))]

    two = run.held_for(1)  # the set-up's entry, then the step's: last (named fine) and other's only
    assert dict(two.values) == {"g": 0.5, "h": 7.0, "k": -1.0}
    assert [(Path(s.path).name, s.step) for s in two.sources] == [
        ("earlier.json", "coarse"), ("earlier.json", "fine"), ("other.json", "only")]
    assert two.sources[2].sha256 == _sha(other)

    assert run.held_for(2) == NOTHING_HELD and not run.held_for(2)


def test_a_recorded_run_file_holds_the_same_values_read_from_anywhere(folder, tmp_path):
    run = load_run(_write(folder, RUN))
    elsewhere = tmp_path / "run_folder"
    elsewhere.mkdir()
    (elsewhere / "run.yaml").write_text(run.resolved)  # what mops run records: hold paths made absolute
    again = load_run(elsewhere / "run.yaml")
    assert [again.held_for(i) for i in range(3)] == [run.held_for(i) for i in range(3)]


def test_values_are_read_at_load_so_a_later_change_of_the_file_does_not_reach_a_loaded_run(folder):
    run = load_run(_write(folder, RUN))
    before = run.held_for(0)
    (folder / "results" / "earlier.json").write_text(json.dumps(
        {"steps": [{"name": "coarse", "tunables": {"g": 9.0, "h": 3.0}}]}))
    assert run.held_for(0) == before
    after = load_run(folder / "holder.yaml").held_for(0)
    assert after.values["g"] == 9.0 and after.sources[0].sha256 != before.sources[0].sha256


def test_a_missing_file_is_refused_with_file_line_and_key(folder):
    path = _write(folder, RUN.replace("results/other.json", "results/absent.json"))
    with pytest.raises(ConfigError) as err:
        load_run(path)
    line = _line_of(path, "results/absent.json")
    assert f"{path}:{line}: steps[1].hold[1].from: cannot read the held result file" in str(err.value)
    assert "absent.json" in str(err.value)


def test_a_missing_step_is_refused_naming_the_steps_the_file_has(folder):
    path = _write(folder, RUN.replace("step: coarse", "step: medium"))
    with pytest.raises(ConfigError) as err:
        load_run(path)
    line = _line_of(path, "step: medium")
    assert f"{path}:{line}: setups.first.hold[0].step:" in str(err.value)
    assert "no step 'medium' (its steps: coarse, fine; or last)" in str(err.value)


def test_a_file_that_is_no_result_file_is_refused(folder):
    (folder / "results" / "other.json").write_text("[1, 2]")
    with pytest.raises(ConfigError, match=r"steps\[1\]\.hold\[1\]\.from: .*is not a result file"):
        load_run(_write(folder, RUN))


def test_a_held_name_the_step_frees_is_refused_at_the_hold_entry(folder):
    path = _write(folder, RUN.replace('"h": 7.0', '"c": 7.0'))
    (folder / "results" / "other.json").write_text(json.dumps(
        {"steps": [{"name": "only", "tunables": {"c": 7.0}}]}))
    with pytest.raises(ConfigError) as err:
        load_run(path)
    line = _line_of(path, "results/other.json")
    assert f"{path}:{line}: steps[1].hold[1]: " in str(err.value)
    assert "holds c, which step 'two' frees: a tunable is held or tuned, not both" in str(err.value)


def test_a_held_name_the_run_declares_but_the_step_does_not_free_is_refused(folder):
    (folder / "results" / "earlier.json").write_text(json.dumps(
        {"steps": [{"name": "coarse", "tunables": {"c": 1.0}}]}))
    path = _write(folder, RUN)  # step one holds it through set-up first, which frees a only
    with pytest.raises(ConfigError) as err:
        load_run(path)
    line = _line_of(path, "hold: [{from: results/earlier.json")
    assert f"{path}:{line}: setups.first.hold[0]: " in str(err.value)
    assert "tunables of this run: the run's values, not the held ones, would reach the analyses" in str(err.value)


def test_an_unknown_key_of_a_hold_entry_is_refused(folder):
    path = _write(folder, RUN.replace("step: coarse", "step: coarse, steps: 2"))
    with pytest.raises(ConfigError, match=r"setups\.first\.hold\[0\]\.steps: unknown key"):
        load_run(path)


def test_an_include_takes_a_setup_without_its_hold_so_the_including_run_may_tune_what_it_held(folder):
    _write(folder, RUN, "part.yaml")
    main = _write(folder, """\
        run: sequential
        include: [part.yaml]
        tunables:
          g: {start: 0.3, lower: 0.0, upper: 1.0, unit: "-"}
        setups:
          third:
            tunables: [g]
            criteria:
              far: {analysis: pt, function: "toy_setup:sq_dist", args: {a0: 2.0}, unit: "-"}
        steps:
          - {name: both, setups: [first, third]}
        """)
    run = load_run(main)  # part.yaml's first holds g: here a tunable the step frees
    assert run.held_for(0) == NOTHING_HELD
    assert "hold:" not in run.resolved
