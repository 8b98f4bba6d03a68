"""The analysis declaration (``mops.core.analysis``): names or a law's table, the default of an undecorated
function, refusals; and in the engine, what each analysis receives (declared tunables, held values) and
in which form."""

from __future__ import annotations

import math
import pickle
from dataclasses import dataclass, replace

import pytest

from mops.core.analysis import AnalysisDeclaration, TunableDeclaration, analysis, declaration_of
from mops.core.held import Held, HeldSource


@dataclass(frozen=True)
class _Row:  # a law's parameter-table row, as models.parameters.Parameter has it (duck-typed)
    name: str
    lower: float
    upper: float
    unit: str


def test_names_and_table_rows_become_tunable_declarations():
    @analysis(tunables=["k_p", "k_i"])
    def by_names(tunables, case):
        return 0.0

    @analysis(batched=True, cost="expensive", tunables=[_Row("k_p", 0.0, 2.0, "1"), _Row("tau", -math.inf, 5.0, "s")])
    def by_table(points, cases):
        return []

    names = declaration_of(by_names)
    assert names == AnalysisDeclaration(tunables=(TunableDeclaration("k_p"), TunableDeclaration("k_i")))
    assert names.takes("k_i") and not names.takes("tau")
    table = declaration_of(by_table)
    assert table.batched and table.cost == "expensive"
    # an infinite bound of a table is no bound
    assert table.tunables == (TunableDeclaration("k_p", 0.0, 2.0, "1"), TunableDeclaration("tau", None, 5.0, "s"))
    assert table.select({"tau": 1.0, "k_i": 2.0, "k_p": 3.0}) == {"tau": 1.0, "k_p": 3.0}


def test_an_undecorated_function_takes_every_tunable_in_the_one_pair_form():
    d = declaration_of(len)
    assert d == AnalysisDeclaration() and not d.batched and d.cost is None
    assert d.takes("anything") and d.select({"a": 1.0, "b": 2.0}) == {"a": 1.0, "b": 2.0}


def test_a_declaration_survives_pickling_with_its_names():
    d = AnalysisDeclaration(tunables=(TunableDeclaration("a"),))
    back = pickle.loads(pickle.dumps(d))
    assert back == d and back.takes("a") and not back.takes("b")


@pytest.mark.parametrize("kwargs, message", [
    ({"cost": "pricey"}, "cost"),
    ({"tunables": ["a", "b", "a"]}, "twice: a"),
    ({"tunables": [3.0]}, "neither a name"),
])
def test_bad_declarations_are_refused(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        analysis(**kwargs)


# -- in the engine: what each analysis receives ----------------------------------------------------------
SEEN: list[tuple[str, dict[str, float]]] = []  # (analysis, the tunables it received), one entry per pair

RUN = """\
run: declared
modules: [test_analysis_declaration]
tunables:
  a: {start: 0.5, lower: -2.0, upper: 2.0, unit: "-"}
  b: {start: 0.25, lower: -2.0, upper: 2.0, unit: "-"}
  c: {start: 3.0, lower: 0.1, upper: 10.0, unit: s}
cases:
  nominal: {params: {}}
  other: {params: {}}
analyses:
  two: {function: "test_analysis_declaration:two"}
  every: {function: "test_analysis_declaration:every"}
  pairs: {function: "test_analysis_declaration:pairs"}
setups:
  ab:
    tunables: [a, b]
    criteria:
      a2: {analysis: two, function: "test_analysis_declaration:total", unit: "-"}
      ab: {analysis: pairs, function: "test_analysis_declaration:total", unit: "-"}
  c:
    tunables: [c]
    criteria:
      all: {analysis: every, function: "test_analysis_declaration:total", unit: "-"}
steps:
  - {name: one, setups: [ab, c], solver: {method: sqp}}
"""


@analysis(tunables=["a", "b"])
def two(tunables, case):
    """Declares two tunables; records what it receives."""
    SEEN.append(("two", dict(tunables)))
    return sum(tunables.values())


def every(tunables, case):
    """Undeclared: takes every tunable."""
    SEEN.append(("every", dict(tunables)))
    return sum(tunables.values())


@analysis(batched=True, tunables=["a", "b", "h"])
def pairs(points, cases):
    """Batched, declared by names (one of them held in the tests); records the size of each call too."""
    SEEN.append(("pairs call", {"pairs": float(len(points))}))
    SEEN.extend(("pairs", dict(p)) for p in points)
    return [sum(p.values()) for p in points]


def total(result):
    """The analysis result itself."""
    return float(result)


def _problem(tmp_path, held=None):
    from mops.engine.problem import build_step
    from mops.runfile import load_run

    path = tmp_path / "declared.yaml"
    path.write_text(RUN)
    problem = build_step(load_run(path), 0, {"a": 0.5, "b": 0.25, "c": 3.0})
    return problem if held is None else replace(problem, held=held)


def _received(points, problem):
    from mops.engine.evaluation import Evaluator

    SEEN.clear()
    Evaluator(problem).evaluate_many(points)
    return SEEN


def test_an_analysis_receives_exactly_the_tunables_it_declares_an_undeclared_one_all(tmp_path):
    points = [{"a": 0.5, "b": 0.25, "c": 3.0}, {"a": -1.0, "b": 1.5, "c": 2.0}]
    seen = _received(points, _problem(tmp_path))
    by = {name: [t for n, t in seen if n == name] for name in ("two", "every", "pairs")}
    # two cases per point: one call per (point, case) pair of the one-pair analyses
    assert by["two"] == [{"a": p["a"], "b": p["b"]} for p in points for _ in range(2)]
    assert by["every"] == [p for p in points for _ in range(2)]
    assert by["pairs"] == [{"a": p["a"], "b": p["b"]} for p in points for _ in range(2)]


def test_a_batched_declaration_runs_in_the_batched_form(tmp_path):
    problem = _problem(tmp_path)
    assert problem.analyses["pairs"].batched and not problem.analyses["two"].batched
    seen = _received([{"a": 0.1 * k, "b": 0.0, "c": 1.0} for k in range(3)], problem)
    # the 3 points x 2 cases of one batch go to the batched analysis in one call
    assert [t["pairs"] for n, t in seen if n == "pairs call"] == [6.0]


def test_held_values_reach_the_analyses_beneath_the_current_ones(tmp_path):
    held = Held({"h": 7.0, "a": 99.0}, (HeldSource("/elsewhere/result.json", "last", "0" * 64, ("h", "a")),))
    point = {"a": 0.5, "b": 0.25, "c": 3.0}
    seen = _received([point], _problem(tmp_path, held))
    got = {n: t for n, t in seen}
    assert got["pairs"] == {"h": 7.0, "a": 0.5, "b": 0.25}  # a held value never overrides the point's
    assert got["every"] == {"h": 7.0, **point}
    assert got["two"] == {"a": 0.5, "b": 0.25}  # not declared: not received
