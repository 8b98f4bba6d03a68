"""Run-file validation: every error names file, line and key, before any computation."""

import json

import jsonschema
import pytest
import yaml

from conftest import TOY_RUN
from mops.runfile import ConfigError, json_schema, load_run


def _error(toy_run, old, new):
    text = TOY_RUN.replace(old, new, 1)
    assert text != TOY_RUN, f"edit {old!r} did not apply"
    path = toy_run(text)
    with pytest.raises(ConfigError) as exc:
        load_run(path)
    return path, str(exc.value), text


def _line_of(text, fragment):
    return next(i + 1 for i, line in enumerate(text.splitlines()) if fragment in line)


@pytest.mark.parametrize("old,new,key,msg", [
    ('b: {start: 0.5, lower: -2.0', 'b: {start: 0.5, lowr: -2.0', "tunables.b.lowr", "unknown key"),
    ('a: {start: 1.5, lower: -2.0, upper: 2.0', 'a: {start: 1.5, lower: 3.0, upper: 2.0', "tunables.a", "must be below"),
    ('a: {start: 1.5,', 'a: {start: 2.5,', "tunables.a", "outside"),
    ('{analysis: pt, function: "toy_setup:sq_dist", args: {c0', '{analysis: ptt, function: "toy_setup:sq_dist", args: {c0',
     "setups.second.criteria.near.analysis", "unknown analysis 'ptt'"),
    ('"toy_setup:coord", args: {name: s}', '"toy_setup:nope", args: {name: s}',
     "setups.second.criteria.sum.function", "has no function 'nope'"),
    ('good_low: 0.2, bad_low: 0.1', 'good_low: 0.1, bad_low: 0.2', "setups.second.criteria.bpos", "bad_low"),
    ('unit: "-", cases: [nominal]', 'unit: "-", cases: [nominall]', "setups.second.criteria.near.cases[0]", "unknown case"),
    ('setups: [first], cases: [nominal]', 'setups: [first], cases: [heavyy]', "steps[0].cases[0]", "unknown case"),
    ('roles: {"first.*": inequality}', 'roles: {"frist.*": inequality}', "steps[1].roles.frist.*", "matches no criterion"),
    ('roles: {"first.*": inequality}', 'roles: {"first.*": inequalty}', "steps[1].roles.first.*", "Input should be"),
    ('solver: {method: sqp}}\n  - {name: two', 'solver: {method: sqp, options: {ftl: 1.0e-6}}}\n  - {name: two',
     "steps[0].solver.options.ftl", "unknown solver option 'ftl'"),
    ('{analysis: pt, function: "toy_setup:sq_dist", args: {a0: 1.0}, unit: "-"}',
     '{analysis: pt, function: "toy_setup:unit_db", unit: "deg"}', "setups.first.criteria.left.unit", "declares"),
    ('"toy_setup:coord", args: {name: s}', '"toy_setup:coord", args: {nme: s}',
     "setups.second.criteria.sum.args", "missing a required argument: 'name'"),
    ('pt: {function: "toy_setup:point"}', 'pt: {function: "toy_setup:point", args: {sleep: 1}}',
     "analyses.pt.args", "unexpected keyword argument 'sleep'"),
    ('b: {start: 0.5, lower: -2.0', 'b: {start: 0.5, lower: -.inf', "tunables.b", "bounds must be finite"),
    ('heavy: {grid: {k: [2.0, 3.0]}}', 'heavy: {grid: {k: []}}', "cases.heavy.grid", "has no values"),
    ('heavy: {grid: {k: [2.0, 3.0]}}', 'heavy: {grid: {k: {linspace: [1, 2, 0]}}}', "cases.heavy.grid.k.linspace",
     "count of at least 1"),
    ('roles: {"first.*": inequality}', 'roles: {"first.*": inequality, "second.near": passive}', "steps[1].name",
     "has no objective criterion"),
    ('roles: {"first.*": inequality}', 'roles: {"first.*": inequality, "second.sum": equality}', "steps[1].roles",
     "equality criterion without a target"),
    ('roles: {"first.*": inequality}', 'roles: {"first.*": inequality}, scalings: {"second.bpos": {good_low: 0.05}}',
     "steps[1].scalings", "second.bpos: bad_low (0.1) must be below good_low (0.05)"),
])
def test_error_names_file_line_key(toy_run, old, new, key, msg):
    path, err, text = _error(toy_run, old, new)
    # the error points at the line of the offending key (for a mapping-level error: the mapping's key)
    line = _line_of(text, "bpos:" if key.endswith("bpos") else new[:40])
    assert f"{path}:{line}: {key}: " in err, err
    assert msg in err


def test_several_errors_reported_together(toy_run):
    text = TOY_RUN.replace("lower: -2.0", "lowr: -2.0", 1).replace("function: \"toy_setup:other\"", "function: \"toy_setup:x\"")
    with pytest.raises(ConfigError) as exc:
        load_run(toy_run(text))
    # schema errors stop before cross-checks; the schema error is reported with its line
    msgs = exc.value.problems
    assert any("tunables.a.lowr: unknown key" in m for m in msgs)
    assert any("tunables.a.lower: Field required" in m for m in msgs)
    assert not any("toy_setup:x" in m for m in msgs)
    text = TOY_RUN.replace('"toy_setup:other"', '"toy_setup:x"').replace("analysis: ptt", "").replace(
        '{analysis: pt, function: "toy_setup:sq_dist", args: {c0', '{analysis: ptt, function: "toy_setup:sq_dist", args: {c0')
    with pytest.raises(ConfigError) as exc:
        load_run(toy_run(text, "two.yaml"))
    assert len(exc.value.problems) == 2


def test_step_changes_one_side_of_a_scaling(toy_run):
    from mops.runfile import effective

    path = toy_run(TOY_RUN.replace('roles: {"first.*": inequality}',
                                   'roles: {"first.*": inequality}, scalings: {"second.bpos": {good_low: 0.3}}'))
    run = load_run(path)
    step = run.config.steps[1]
    s = effective(step, "second.bpos", run.config.setups["second"].criteria["bpos"]).scaling
    assert (s.good_low, s.bad_low) == (0.3, 0.1)
    assert effective(run.config.steps[0], "second.bpos", run.config.setups["second"].criteria["bpos"]).scaling.good_low == 0.2


def test_unknown_report_figure(toy_run):
    path = toy_run(TOY_RUN + "report: {figures: [toy_tunables, nosuch]}\n")
    line = len(TOY_RUN.splitlines()) + 1
    with pytest.raises(ConfigError, match=rf"{path}:{line}: report.figures\[1\]: no report figure named 'nosuch'"):
        load_run(path)


def test_duplicate_key_is_an_error(toy_run):
    path = toy_run(TOY_RUN.replace("  b: {start: 0.5", "  a: {start: 0.2, lower: 0.0, upper: 1.0, unit: s}\n  b: {start: 0.5", 1))
    with pytest.raises(ConfigError, match=rf"{path}:5: YAML syntax error: .*key 'a' given twice \(first on line 4\)"):
        load_run(path)


def test_case_parameters_checked_against_the_analysis(toy_run, monkeypatch):
    import toy_setup

    monkeypatch.setattr(toy_setup.point, "case_parameters", ("k",), raising=False)
    load_run(toy_run())  # every case has exactly k
    path = toy_run(TOY_RUN.replace("heavy: {grid: {k: [2.0, 3.0]}}", "heavy: {grid: {kk: [2.0, 3.0]}}"), "bad.yaml")
    with pytest.raises(ConfigError) as exc:
        load_run(path)
    assert f"{path}:9: cases.heavy: case parameters do not fit analysis 'pt'" in str(exc.value)
    assert "unknown ['kk']; missing ['k']" in str(exc.value)


def test_yaml_syntax_error_has_line(toy_run):
    path = toy_run(TOY_RUN.replace("tunables:\n", "tunables:\n  a: [1,\n", 1))
    with pytest.raises(ConfigError, match=rf"{path}:\d+: YAML syntax error"):
        load_run(path)


def test_grid_expands_to_named_cases(toy_run):
    text = TOY_RUN.replace("heavy: {grid: {k: [2.0, 3.0]}}",
                           "family: {grid: {gain: {linspace: [0.5, 2.0, 4]}, delay_s: [0.0, 0.05]}, params: {k: 1.0}}")
    run = load_run(toy_run(text))
    fam = run.families["family"]
    assert len(fam) == 8
    assert fam[0] == "family[gain=0.5,delay_s=0.0]"
    assert "family[gain=2.0,delay_s=0.05]" in fam
    assert run.cases[fam[1]].params == {"delay_s": 0.05, "gain": 0.5, "k": 1.0}


def test_schema_exports():
    """The exported JSON Schema (for editors) accepts the toy run file and rejects what load_run rejects."""
    schema = json.loads(json.dumps(json_schema()))
    assert schema["additionalProperties"] is False
    assert {"run", "tunables", "analyses", "setups", "steps"} <= set(schema["required"])
    validator = jsonschema.Draft202012Validator(schema)
    assert list(validator.iter_errors(yaml.safe_load(TOY_RUN))) == []
    for old, new, where in (("lower: -2.0", "lowr: -2.0", ["tunables", "a"]),  # misspelt key
                            ("start: 1.5", "start: fast", ["tunables", "a", "start"]),  # not a number
                            ("method: sqp", "method: 3", ["steps", 0, "solver", "method"])):  # not a name (back-ends are plug-ins)
        errors = list(validator.iter_errors(yaml.safe_load(TOY_RUN.replace(old, new, 1))))
        assert errors and list(errors[0].absolute_path) == where, (old, [e.message for e in errors])
