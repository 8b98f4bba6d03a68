"""Load-time checks of a run file's tunables against the tables its analyses declare
(``@analysis(tunables=...)``): an unknown name with a did-you-mean, a range outside the law's, a unit other
than the law's, all refused with file, line and key before any analysis runs; undeclared analyses not
checked; the declared form and cost where the run file gives none."""

import re
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

from mops.core.analysis import analysis
from mops.runfile import ConfigError, load_run
from mops.runfile.declared import same_unit

CALLS: list[str] = []  # analyses that ran: none may run while a run file loads


@dataclass(frozen=True)
class _Row:
    """A row of a law's parameter table as models/ writes them (read by duck typing)."""

    name: str
    nominal: float
    unit: str
    lower: float = float("-inf")
    upper: float = float("inf")


LAW = (_Row("fl_K_RW", 0.05, "rad/(m/s)", 0.0, 1.0), _Row("fl_tau_h", 3.9, "s", 0.5, 15.0),
       _Row("fl_K_FW", 1.0, "1", 0.0, 2.0), _Row("fl_H_bias", 1.4, "m"))


@analysis(tunables=LAW, cost="expensive")
def flare_landing(tunables, case):
    """Declares the law's table."""
    CALLS.append("flare_landing")
    return sum(tunables.values())


@analysis(batched=True, tunables=["fl_K_RW", "fl_tau_h"])
def flare_pairs(points, cases):
    """Declares names only (no ranges, no units), batched."""
    CALLS.append("flare_pairs")
    return [sum(p.values()) for p in points]


def anything(tunables, case):
    """Undeclared: takes every tunable."""
    CALLS.append("anything")
    return sum(tunables.values())


def total(result):
    return float(result)


RUN = """\
run: declared
modules: [test_tunable_checks]
tunables:
  fl_K_RW:   {start: 0.057, lower: 0.0, upper: 0.2, unit: rad/(m/s)}
  fl_tau_h:  {start: 4.0, lower: 0.5, upper: 15.0, unit: s}
  fl_K_FW:   {start: 1.0, lower: 0.5, upper: 1.5, unit: "-"}
  fl_H_bias: {start: 1.4, lower: -50.0, upper: 50.0, unit: m}
analyses:
  landing: {function: "test_tunable_checks:flare_landing"}
  pairs: {function: "test_tunable_checks:flare_pairs"}
  free: {function: "test_tunable_checks:anything"}
setups:
  flare:
    tunables: [fl_K_RW, fl_tau_h, fl_K_FW, fl_H_bias]
    criteria:
      touchdown: {analysis: landing, function: "test_tunable_checks:total", unit: "-"}
      pair: {analysis: pairs, function: "test_tunable_checks:total", unit: "-"}
steps:
  - {name: one, setups: [flare], solver: {method: sqp}}
"""


def _load(tmp_path, text=RUN):
    path = tmp_path / "declared.yaml"
    path.write_text(textwrap.dedent(text))
    CALLS.clear()
    try:
        return path, load_run(path)
    finally:
        assert CALLS == [], "an analysis ran while the run file loaded"


def _refused(tmp_path, text):
    with pytest.raises(ConfigError) as err:
        _load(tmp_path, text)
    return tmp_path / "declared.yaml", str(err.value)


def _line(path, fragment):
    return next(i + 1 for i, line in enumerate(path.read_text().splitlines()) if fragment in line)


def test_a_run_file_within_the_declared_tables_loads_with_the_declared_form_and_cost(tmp_path):
    _, run = _load(tmp_path)
    analyses = run.config.analyses
    assert (analyses["landing"].batched, analyses["landing"].cost) == (False, "expensive")
    assert (analyses["pairs"].batched, analyses["pairs"].cost) == (True, "cheap")
    assert (analyses["free"].batched, analyses["free"].cost) == (False, "cheap")


def test_the_run_file_keys_override_the_declared_cost(tmp_path):
    text = RUN.replace('landing: {function: "test_tunable_checks:flare_landing"}',
                       'landing: {function: "test_tunable_checks:flare_landing", cost: cheap}')
    assert _load(tmp_path, text)[1].config.analyses["landing"].cost == "cheap"


def test_a_name_the_law_does_not_have_is_refused_with_a_did_you_mean(tmp_path):
    text = RUN.replace("fl_K_RW", "fl_K_RWW")
    path, message = _refused(tmp_path, text)
    line = _line(path, "tunables: [fl_K_RWW")
    assert (f"{path}:{line}: setups.flare.tunables[0]: no analysis of set-up 'flare' takes tunable 'fl_K_RWW' "
            "(its criteria use landing, pairs, which declare their tunables): "
            "did you mean 'fl_K_RW' or 'fl_K_FW'?") in message
    assert message.count("\n") == 0  # the one problem


def test_an_unknown_name_is_not_refused_where_an_undeclared_analysis_may_take_it(tmp_path):
    text = RUN.replace("fl_K_RW", "fl_K_RWW").replace(
        'pair: {analysis: pairs,', 'pair: {analysis: free,')
    _load(tmp_path, text)


def test_a_range_outside_the_laws_is_refused_at_the_bound(tmp_path):
    text = RUN.replace("fl_tau_h:  {start: 4.0, lower: 0.5, upper: 15.0", "fl_tau_h:  {start: 4.0, lower: 0.1, "
                       "upper: 15.0").replace("upper: 1.5, unit", "upper: 2.5, unit")
    path, message = _refused(tmp_path, text)
    rows = message.splitlines()
    assert rows == [
        (f"{path}:{_line(path, 'fl_tau_h:  {')}: tunables.fl_tau_h.lower: lower 0.1 is below the range [0.5, 15] s "
         "that analysis 'landing' (test_tunable_checks:flare_landing) declares for 'fl_tau_h'"),
        (f"{path}:{_line(path, 'fl_K_FW:')}: tunables.fl_K_FW.upper: upper 2.5 is above the range [0, 2] 1 "
         "that analysis 'landing' (test_tunable_checks:flare_landing) declares for 'fl_K_FW'"),
    ]


def test_a_unit_other_than_the_laws_is_refused_and_dimensionless_spellings_are_one(tmp_path):
    path, message = _refused(tmp_path, RUN.replace("unit: rad/(m/s)}", "unit: deg/(m/s)}"))
    assert (f"{path}:{_line(path, 'fl_K_RW:')}: tunables.fl_K_RW.unit: unit 'deg/(m/s)' differs from the unit "
            "'rad/(m/s)' that analysis 'landing' (test_tunable_checks:flare_landing) declares") in message
    assert same_unit("-", "1") and same_unit("", " - ") and not same_unit("1", "s")


def test_an_include_override_outside_the_law_is_refused_at_the_include_entry(tmp_path):
    (tmp_path / "flare.yaml").write_text(RUN)
    path = tmp_path / "combined.yaml"
    path.write_text(textwrap.dedent("""\
        run: combined
        include:
          - file: flare.yaml
            tunables:
              fl_K_RW: {upper: 1.2}
        steps:
          - {name: one, setups: [flare]}
        """))
    with pytest.raises(ConfigError) as err:
        load_run(path)
    assert f"{path}:5: include[0].tunables.fl_K_RW.upper: upper 1.2 is above the range [0, 1]" in str(err.value)


ROOT = Path(__file__).resolve().parents[1]


def _flare(tmp_path, change):
    """setups/flare.yaml changed by ``change`` (its held results found from the temporary folder)."""
    text = (ROOT / "setups" / "flare.yaml").read_text()
    text = text.replace("{from: results/", f"{{from: {ROOT / 'setups' / 'results'}/")
    path = tmp_path / "flare.yaml"
    path.write_text(change(text))
    return path


def test_the_flare_run_file_names_a_tunable_the_flare_law_does_not_have(tmp_path):
    path = _flare(tmp_path, lambda text: re.sub(r"\bfl_K_RW\b", "fl_K_RV", text))
    with pytest.raises(ConfigError) as err:
        load_run(path)
    rows = str(err.value).splitlines()
    line = _line(path, "    tunables: [fl_H_flare")
    assert len(rows) == 1 and f"{path}:{line}: setups.flare.tunables[3]: " in rows[0]
    assert "takes tunable 'fl_K_RV'" in rows[0] and "did you mean 'fl_K_RW'" in rows[0]


def test_the_flare_run_file_gives_a_range_outside_the_flare_laws(tmp_path):
    # models/laws/flare.py: fl_K_RW in [0, 1] rad/(m/s)
    wider = r"(fl_K_RW: +\{start: [0-9.]+, +lower: [0-9.]+, +upper: )[0-9.]+"
    path = _flare(tmp_path, lambda text: re.sub(wider, r"\g<1>1.5", text))
    with pytest.raises(ConfigError) as err:
        load_run(path)
    assert str(err.value) == (f"{path}:{_line(path, 'fl_K_RW:')}: tunables.fl_K_RW.upper: upper 1.5 is above the "
                              "range [0, 1] rad/(m/s) that analyses 'nom', 'mc' declare for 'fl_K_RW'")
