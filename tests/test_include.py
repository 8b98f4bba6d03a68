"""Run files that include others (``include:``): merging, collisions, errors at the included file's line,
the recorded step definition, and the run's ``machine`` and ``timings`` in ``result.json``."""

import io
import json
import textwrap

import pytest

from conftest import TOY_RUN, reproducible
from mops.runfile import ConfigError, load_run
from mops.engine.problem import build_step, tunable_objects
from mops.record.reader import RunFolder
from mops.record.runfolder import RecordMismatch
from mops.commands.runner import run

PART_A = """\
modules: [toy_setup]
tunables:
  a: {start: 1.5, lower: -2.0, upper: 2.0, unit: "-"}
  b: {start: 0.5, lower: -2.0, upper: 2.0, unit: "-"}
analyses:
  pt: {function: "toy_setup:point", args: {sleep_s: 0.002}}
setups:
  first:
    tunables: [a, b]
    criteria:
      left:  {analysis: pt, function: "toy_setup:sq_dist", args: {a0: 1.0}, unit: "-"}
      right: {analysis: pt, function: "toy_setup:sq_dist", args: {a0: -1.0}, unit: "-"}
"""
PART_B = """\
run: second_alone
modules: [toy_setup]
tunables:
  c: {start: 0.5, lower: 0.1, upper: 10.0, scale: log, unit: s}
analyses:
  pt: {function: "toy_setup:point", args: {sleep_s: 0.002}}
  other: {function: "toy_setup:other"}
setups:
  second:
    tunables: [c]
    criteria:
      near: {analysis: pt, function: "toy_setup:sq_dist", args: {c0: 2.0}, unit: "-", cases: [nominal]}
      bpos: {analysis: pt, function: "toy_setup:coord", args: {name: b}, unit: "-",
             good_low: 0.2, bad_low: 0.1, role: inequality}
      sum:  {analysis: other, function: "toy_setup:coord", args: {name: s}, unit: "-", role: passive}
steps:
  - {name: alone, setups: [second]}
"""
MAIN = """\
run: toy
include: [parts/a.yml, parts/b.yml]
cases:
  nominal: {params: {k: 1.0}}
  heavy: {grid: {k: [2.0, 3.0]}}
steps:
  - {name: one, setups: [first], cases: [nominal], solver: {method: sqp, max_evals: 20}}
  - {name: two, setups: [first, second], roles: {"first.*": inequality}, demands: {"first.*": 5.0},
     solver: {method: sqp, max_evals: 20}}
"""


@pytest.fixture
def parts(tmp_path):
    """Write the main file and its two parts (in a sub-folder: paths are relative to the including file)."""

    def make(main: str = MAIN, a: str = PART_A, b: str = PART_B):
        (tmp_path / "parts").mkdir(exist_ok=True)
        (tmp_path / "parts" / "a.yml").write_text(a)
        (tmp_path / "parts" / "b.yml").write_text(b)
        (tmp_path / "main.yml").write_text(textwrap.dedent(main))
        return tmp_path / "main.yml"

    return make


def _line_of(text: str, fragment: str) -> int:
    return next(i + 1 for i, line in enumerate(text.splitlines()) if fragment in line)


def test_included_sections_merge_to_the_one_file_run(parts, toy_run):
    merged = load_run(parts()).config
    whole = load_run(toy_run(TOY_RUN.replace('pt: {function: "toy_setup:point"}',
                                             'pt: {function: "toy_setup:point", args: {sleep_s: 0.002}}'))).config
    for section in ("tunables", "analyses", "setups", "cases"):
        assert getattr(merged, section) == getattr(whole, section), section
    assert merged.modules == ["toy_setup"]  # the parts' modules, once


def test_a_name_defined_differently_twice_names_both_files_and_lines(parts, tmp_path):
    b = PART_B.replace('other: {function: "toy_setup:other"}', 'other: {function: "toy_setup:other"}\n'
                       '  pt: {function: "toy_setup:point"}').replace(
        '  pt: {function: "toy_setup:point", args: {sleep_s: 0.002}}\n', "", 1)
    with pytest.raises(ConfigError) as exc:
        load_run(parts(b=b))
    line_b, line_a = _line_of(b, 'pt: {function: "toy_setup:point"}'), _line_of(PART_A, "pt: {")
    assert str(exc.value) == (f"{tmp_path}/parts/b.yml:{line_b}: analyses.pt: analysis 'pt' is defined also in "
                              f"{tmp_path}/parts/a.yml:{line_a} (names must not collide across included run "
                              f"files; identical definitions are one)")


def test_errors_in_included_content_name_the_included_file_and_its_line(parts, tmp_path):
    b = PART_B.replace("good_low: 0.2, bad_low: 0.1", "good_low: 0.1, bad_low: 0.2").replace(
        '"toy_setup:coord", args: {name: s}', '"toy_setup:nope", args: {name: s}')
    with pytest.raises(ConfigError) as exc:
        load_run(parts(b=b))
    assert exc.value.problems == [
        f"{tmp_path}/parts/b.yml:{_line_of(b, 'bpos:')}: setups.second.criteria.bpos: bad_low (0.2) must be below "
        f"good_low (0.1)",
    ]  # the schema's errors come first; once fixed, the cross-checks point into the part as well
    b = PART_B.replace('"toy_setup:coord", args: {name: s}', '"toy_setup:nope", args: {name: s}')
    with pytest.raises(ConfigError) as exc:
        load_run(parts(b=b))
    assert exc.value.problems == [f"{tmp_path}/parts/b.yml:{_line_of(b, 'sum:')}: setups.second.criteria.sum.function: "
                                  f"module 'toy_setup' has no function 'nope'"]
    # and a key of the including file's own still names that file
    with pytest.raises(ConfigError) as exc:
        load_run(parts(main=MAIN.replace("setups: [first], cases", "setups: [frist], cases")))
    assert str(exc.value).startswith(f"{tmp_path}/main.yml:{_line_of(MAIN, 'name: one')}: steps[0].setups[0]: "
                                     f"unknown set-up 'frist'")


def test_rename_and_tunable_overrides_and_their_errors(parts, tmp_path):
    main = MAIN.replace("include: [parts/a.yml, parts/b.yml]",
                        "include:\n  - {file: parts/a.yml, tunables: {a: {start: -0.5, upper: 1.0}}}\n"
                        "  - {file: parts/b.yml, rename: {other: other_b}}")
    cfg = load_run(parts(main=main)).config
    assert (cfg.tunables["a"].start, cfg.tunables["a"].upper, cfg.tunables["a"].lower) == (-0.5, 1.0, -2.0)
    assert "other_b" in cfg.analyses and "other" not in cfg.analyses
    assert cfg.setups["second"].criteria["sum"].analysis == "other_b"
    bad = main.replace("start: -0.5", "start: 1.5").replace("rename: {other: other_b}", "rename: {othr: x}")
    with pytest.raises(ConfigError) as exc:
        load_run(parts(main=bad))
    line = _line_of(main, "parts/b.yml")
    assert exc.value.problems == [f"{tmp_path}/main.yml:{line}: include[1].rename.othr: parts/b.yml has no analysis 'othr'"]
    with pytest.raises(ConfigError) as exc:
        load_run(parts(main=main.replace("start: -0.5", "start: 1.5")))
    line = _line_of(main, "parts/a.yml")
    assert str(exc.value).startswith(f"{tmp_path}/main.yml:{line}: include[0].tunables.a: ") and "outside" in str(exc.value)


def test_an_include_narrows_its_criteria_to_the_cases_it_names(parts, tmp_path):
    main = MAIN.replace("include: [parts/a.yml, parts/b.yml]",
                        "include:\n  - {file: parts/a.yml, cases: [nominal]}\n  - {file: parts/b.yml, cases: [heavy]}")
    run = load_run(parts(main=main))
    start = {name: t.start for name, t in tunable_objects(run).items()}
    on = {}
    for c in build_step(run, 1, start).criteria:  # step two: every case active
        on.setdefault(f"{c.setup}.{c.name}", []).append(c.case)
    heavy = run.case_names(["heavy"])
    assert len(heavy) == 2 and on["first.left"] == on["first.right"] == ["nominal"]
    assert on["second.bpos"] == heavy and on["second.near"] == ["nominal"]  # a criterion's own cases win
    plain = build_step(load_run(parts()), 1, start).criteria
    assert sorted({c.case for c in plain if c.setup == "first"}) == sorted(["nominal", *heavy])
    with pytest.raises(ConfigError, match="hevy"):
        load_run(parts(main=main.replace("cases: [heavy]", "cases: [hevy]")))


def test_an_include_cycle_is_refused(parts, tmp_path):
    with pytest.raises(ConfigError, match=r"parts/a.yml:1: include\[0\]: ../main.yml includes itself"):
        load_run(parts(a="include: [../main.yml]\n" + PART_A))


def test_run_records_the_included_criteria_and_sees_a_change_in_an_included_file(parts, tmp_path):
    path, out = parts(), tmp_path / "out"
    result = run(path, out, progress=None, report=False)
    recorded = RunFolder(out)
    assert "second" in recorded.config.setups and recorded.config.include == []  # run.yaml: merged, self-contained
    definition = json.loads(recorded_definition(out, 1))
    assert any(c[0] == "second.bpos" for c in definition["criteria"])
    # machine and timings (docs/run-folder.md)
    m = result["machine"]
    assert m["cores"] >= 1 and len(m["load_avg_start"]) == len(m["load_avg_end"]) == 3
    for step in result["steps"]:
        t = step["timings"]
        pt = t["analyses"]["pt"]
        assert t["nfev"] >= 1 and t["resumed"] == 0 and pt["pairs"] >= t["nfev"]
        assert pt["seconds"] >= 0.002 * pt["pairs"]  # the toy analysis sleeps 2 ms per pair
        parts_s = [a["seconds"] for a in t["analyses"].values()] + [t["criteria_s"], t["other_s"]]
        assert t["wall_s"] >= sum(parts_s) - 0.5e-3 * (len(parts_s) + 1) - 1e-9  # each figure rounded to the ms
        assert step["start"]["minmax"] >= step["minmax"]
    # a change inside an included file is a change of the run: refused without --force, then only the
    # step whose criteria changed is re-run
    (tmp_path / "parts" / "b.yml").write_text(PART_B.replace("good_low: 0.2, bad_low: 0.1", "good_low: 0.3, bad_low: 0.1"))
    with pytest.raises(RecordMismatch):
        run(path, out, resume=True, progress=None, report=False)
    lines = io.StringIO()
    again = run(path, out, resume=True, force=True, progress=lines, report=False)
    assert reproducible(again)[0] == reproducible(result)[0]
    assert "[one]" not in lines.getvalue() and "[two]" in lines.getvalue()
    assert again["steps"][1]["criteria"] != result["steps"][1]["criteria"]


def recorded_definition(out, index: int) -> str:
    import sqlite3

    with sqlite3.connect(out / "history.sqlite") as db:
        return db.execute("SELECT definition FROM steps WHERE step_index = ?", (index,)).fetchone()[0]
