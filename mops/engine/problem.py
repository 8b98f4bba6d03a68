"""Formulation of one step: the criteria c_ijk (set-up i, case j, criterion k) with their roles.

The min-max problem (thesis eq. 6.9) over the step's free tunables T:
minimise max over objectives of c^_ijk(T) subject to c^_ijk(T) <= demand for inequality criteria and
c_ijk(T) = target for equality criteria. Passive criteria are computed and recorded only.

Each analysis receives the tunables it declares (:mod:`mops.core.analysis`; undeclared: all of them), the
step's held values (:class:`~mops.core.held.Held`) beneath the point's own (:meth:`AnalysisSpec.inputs`).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from mops.core.analysis import declaration_of
from mops.core.cases import Case
from mops.core.held import NOTHING_HELD, Held
from mops.core.functions import resolve_function
from mops.runfile import LoadedRun, Role, StepConfig, analysis_args, effective
from mops.core.scaling import Scaling
from mops.core.tunables import Tunable, TunableSpace

__all__ = ["CriterionInstance", "AnalysisSpec", "StepProblem", "build_step", "tunable_objects"]


@dataclass(frozen=True)
class AnalysisSpec:
    """An analysis as it runs in a step: its ``function`` (``"module:name"``), ``args`` (with the step's
    overrides), ``cost`` and whether it is ``batched`` (:mod:`mops.core.batching`), as the loaded run has them;
    ``takes`` the tunable names its function declares (None: every tunable)."""

    name: str
    function: str
    args: Mapping[str, Any]
    cost: str
    call: Callable[..., Any]  # ``function`` resolved (in-process); workers resolve the string again
    batched: bool = False
    takes: frozenset[str] | None = None

    def inputs(self, point: Mapping[str, float], held: Mapping[str, float]) -> dict[str, float]:
        """The tunables the analysis receives at ``point`` (name -> physical value): the ``held`` values
        beneath the point's, only the names it takes."""
        merged = {**held, **point}
        return merged if self.takes is None else {k: v for k, v in merged.items() if k in self.takes}

    @property
    def definition(self) -> list[Any]:
        """What makes the analysis's results: its function and args."""
        return [self.function, dict(self.args)]


@dataclass(frozen=True)
class CriterionInstance:
    """One criterion on one case, with the role, scaling and demand that hold in this step."""

    setup: str
    name: str
    case: str
    analysis: str
    function: Callable[..., float]
    args: Mapping[str, Any]
    unit: str
    role: Role
    scaling: Scaling
    demand: float
    target: float | None
    failure_value: float
    spec: str = ""  # the function as the run file names it, "module:name"
    analysis_definition: list[Any] | None = None  # AnalysisSpec.definition of its analysis in this step

    @property
    def definition(self) -> str:
        """What makes the numbers of this criterion: function, args, scaling, failure value and its
        analysis's function and args (JSON)."""
        s = self.scaling
        return json.dumps([self.spec, self.args, [s.good_low, s.bad_low, s.good_high, s.bad_high, s.eps],
                           self.failure_value, self.analysis_definition], sort_keys=True, default=str)

    @property
    def key(self) -> str:
        """``setup.criterion``: the name that step overrides match."""
        return f"{self.setup}.{self.name}"


@dataclass
class StepProblem:
    """A step ready to evaluate: free tunables, criteria per case, the analyses they need and the tunables
    it holds at another run's result (``held``, passed to the analyses beneath the point's values)."""

    index: int
    config: StepConfig
    space: TunableSpace
    criteria: list[CriterionInstance]
    analyses: dict[str, AnalysisSpec]
    cases: dict[str, Case]
    modules: list[str]
    held: Held = NOTHING_HELD

    def role_index(self, role: str) -> np.ndarray:
        """Indices of the criteria with ``role``, in criterion order."""
        return np.array([i for i, c in enumerate(self.criteria) if c.role == role], dtype=int)

    @cached_property
    def needed(self) -> list[tuple[str, str]]:
        """The distinct (analysis, case) pairs the criteria need, in first-use order."""
        return list(dict.fromkeys((c.analysis, c.case) for c in self.criteria))


def tunable_objects(run: LoadedRun) -> dict[str, Tunable]:
    """The run's tunables as :class:`Tunable` objects.

    Parameters
    ----------
    run : LoadedRun
        The validated run file.

    Returns
    -------
    dict of str to Tunable
        The tunables by name.
    """
    return {n: Tunable(n, t.start, t.lower, t.upper, t.unit, t.scale, t.description)
            for n, t in run.config.tunables.items()}


def _criterion_unit(fn: Callable[..., Any], declared_in_file: str | None) -> str:
    return declared_in_file if declared_in_file is not None else (getattr(fn, "unit", None) or "")


def _spec(name: str, function: str, args: Mapping[str, Any], cost: str, batched: bool) -> AnalysisSpec:
    call = resolve_function(function)
    declared = declaration_of(call).tunables
    return AnalysisSpec(name, function, args, cost, call, batched,
                        None if declared is None else frozenset(t.name for t in declared))


def build_step(run: LoadedRun, index: int, current: Mapping[str, float]) -> StepProblem:
    """Build step ``index`` of ``run`` starting from the physical tunable values ``current``.

    Parameters
    ----------
    run : LoadedRun
        The validated run file.
    index : int
        The step's position in ``steps``.
    current : mapping of str to float
        Physical values of the tunables the step starts from (those it does not free stay at these values).

    Returns
    -------
    StepProblem
        Free tunables, criteria per case with their roles, the analyses they need, the held tunables.
    """
    cfg = run.config
    step = cfg.steps[index]
    active = run.case_names(step.cases)
    free_names = list(dict.fromkeys(t for s in step.setups for t in cfg.setups[s].tunables))
    all_tunables = tunable_objects(run)
    space = TunableSpace(
        [all_tunables[n] for n in free_names],
        {n: v for n, v in current.items() if n not in free_names},
    )
    analyses = {name: _spec(name, a.function, analysis_args(step, name, a), a.cost, a.batched)
                for name, a in cfg.analyses.items()}
    criteria: list[CriterionInstance] = []
    for sname in step.setups:
        for cname, c in cfg.setups[sname].criteria.items():
            key = f"{sname}.{cname}"
            eff = effective(step, key, c)
            fn = resolve_function(c.function)
            on = active if c.cases == "all" else [n for n in run.case_names(c.cases) if n in active]
            for case in on:
                criteria.append(
                    CriterionInstance(sname, cname, case, c.analysis, fn, dict(c.args), _criterion_unit(fn, c.unit),
                                      eff.role, eff.scaling, eff.demand, eff.target, c.failure_value, c.function,
                                      analyses[c.analysis].definition)
                )
    analyses = {name: a for name, a in analyses.items() if any(c.analysis == name for c in criteria)}
    return StepProblem(index, step, space, criteria, analyses, {n: run.cases[n] for n in active}, list(cfg.modules),
                       run.held_for(index))
