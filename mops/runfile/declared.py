"""The analyses' own declarations (:mod:`mops.core.analysis`) at load time: the form and cost class an
analysis declares where the run file gives none, and every set-up's tunables checked against the tables
of tunables its criteria's analyses declare (name, range, unit). Analyses without declared tunables are
not checked (they take every tunable).
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from typing import Any

from mops.core.analysis import AnalysisDeclaration, TunableDeclaration, declaration_of
from mops.core.functions import resolve_function
from mops.runfile.checks import Found
from mops.runfile.schema import RunConfig, TunableConfig

__all__ = ["DEFAULT_COST", "with_declared_forms", "check_declared_tunables", "same_unit"]

DEFAULT_COST = "cheap"
"""The cost class of an analysis that neither the run file nor its declaration gives one."""
_DIMENSIONLESS = {"", "-", "1"}


def same_unit(a: str, b: str) -> bool:
    """Whether two unit spellings are the same unit: equal, or both dimensionless (``-``, ``1``, empty)."""
    a, b = a.strip(), b.strip()
    return a == b or (a in _DIMENSIONLESS and b in _DIMENSIONLESS)


def _declarations(cfg: RunConfig) -> dict[str, tuple[str, AnalysisDeclaration]]:
    """Analysis name -> (function, its declaration), for the analyses whose function resolves (the others
    are reported by :func:`mops.runfile.checks.check_analyses`)."""
    out = {}
    for name, a in cfg.analyses.items():
        try:
            out[name] = (a.function, declaration_of(resolve_function(a.function)))
        except ValueError:
            continue
    return out


def with_declared_forms(cfg: RunConfig) -> RunConfig:
    """``cfg`` with each analysis's ``batched`` and ``cost`` filled in where the run file gives none: the
    function's declaration, else the one-pair form and :data:`DEFAULT_COST` (the run file's keys win)."""
    declared = _declarations(cfg)
    analyses = {}
    for name, a in cfg.analyses.items():
        d = declared.get(name, ("", AnalysisDeclaration()))[1]
        analyses[name] = a.model_copy(update={"batched": d.batched if a.batched is None else a.batched,
                                              "cost": a.cost or d.cost or DEFAULT_COST})
    return cfg.model_copy(update={"analyses": analyses})


def check_declared_tunables(cfg: RunConfig) -> Found:
    """Each set-up's tunables against the declared tables of the analyses its criteria use: a name none of
    them takes (when all of them declare their tunables), a run-file range outside a declared one, a unit
    other than the declared one."""
    declared = _declarations(cfg)
    seen: set[tuple[TunableDeclaration | str, ...]] = set()  # a row and its analyses: reported once
    for sname, setup in cfg.setups.items():
        reached = [a for a in dict.fromkeys(c.analysis for c in setup.criteria.values()) if a in declared]
        tables = {a: {t.name: t for t in declared[a][1].tunables} for a in reached
                  if declared[a][1].tunables is not None}
        if not tables:
            continue
        for i, name in enumerate(setup.tunables):
            if name not in cfg.tunables:
                continue  # an unknown tunable: checks.py
            rows = [(a, tables[a][name]) for a in tables if name in tables[a]]
            if not rows:
                if len(tables) == len(reached):
                    yield ["setups", sname, "tunables", i], _unknown(name, sname, tables)
                continue
            by_row: dict[TunableDeclaration, list[str]] = {}
            for a, row in rows:
                by_row.setdefault(row, []).append(a)
            for row, names in by_row.items():
                if (row, *names) not in seen:
                    seen.add((row, *names))
                    by = (f"analysis {names[0]!r} ({declared[names[0]][0]}) declares" if len(names) == 1 else
                          f"analyses {', '.join(map(repr, names))} declare")
                    yield from _against(name, cfg.tunables[name], row, by)


def _unknown(name: str, sname: str, tables: Mapping[str, Mapping[str, Any]]) -> str:
    """The message of a set-up tunable that none of its analyses takes, with the closest declared names."""
    names = sorted({n for table in tables.values() for n in table})
    close = difflib.get_close_matches(name, names, n=3)
    hint = f"did you mean {' or '.join(map(repr, close))}?" if close else f"they take {', '.join(names)}"
    return (f"no analysis of set-up {sname!r} takes tunable {name!r} (its criteria use {', '.join(tables)}, "
            f"which declare their tunables): {hint}")


def _against(name: str, given: TunableConfig, row: TunableDeclaration, by: str) -> Found:
    """A run-file tunable against one declared row (``by``: who declares it): bounds within the declared
    ones, the same unit."""
    declared = f"the range [{_show(row.lower)}, {_show(row.upper)}]{f' {row.unit}' if row.unit else ''} that {by}"
    if row.lower is not None and given.lower < row.lower:
        yield ["tunables", name, "lower"], f"lower {given.lower:g} is below {declared} for {name!r}"
    if row.upper is not None and given.upper > row.upper:
        yield ["tunables", name, "upper"], f"upper {given.upper:g} is above {declared} for {name!r}"
    if row.unit is not None and not same_unit(row.unit, given.unit):
        yield ["tunables", name, "unit"], (f"unit {given.unit!r} differs from the unit {row.unit!r} that {by} "
                                           f"for {name!r}")


def _show(bound: float | None) -> str:
    return "unbounded" if bound is None else f"{bound:g}"
