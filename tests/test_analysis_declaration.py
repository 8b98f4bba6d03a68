"""The analysis declaration (``mops.core.analysis``): names or a law's table, the default of an undecorated
function, and refusals."""

from __future__ import annotations

import math
import pickle
from dataclasses import dataclass

import pytest

from mops.core.analysis import AnalysisDeclaration, TunableDeclaration, analysis, declaration_of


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
