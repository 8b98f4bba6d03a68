"""Load-time cross-checks of a validated run file: modules and figures, analysis functions and their args,
set-ups' tunables and criteria, steps' names, cases, overrides and solver options, the assessment block,
case parameters. Each check yields (key path, message) pairs; :func:`mops.runfile.load.load_run` locates them."""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable, Iterator, Mapping
from typing import Any

from mops import registry
from mops.core.analysis import declaration_of
from mops.core.functions import import_failure, resolve_function
from mops.runfile.loaded import LoadedRun, analysis_args, effective, matches, tuning_seeds
from mops.runfile.schema import ADDED, RunConfig, SolverConfig
from mops.solvers import ENGINE_OPTIONS, OptionError, options_of, solvers

__all__ = ["Found", "bind_error", "check_modules", "check_analyses", "check_assessment", "check_setups",
           "check_steps", "check_solver", "check_case_parameters"]

Found = Iterator[tuple[list, str]]
"""What a check yields: (key path in the merged run file, message)."""


def bind_error(fn: Callable[..., Any], leading: tuple, args: Mapping[str, Any]) -> str | None:
    """Why ``fn(*leading, **args)`` would not bind to ``fn``'s signature (None: it would, or ``fn`` has none)."""
    try:
        inspect.signature(fn).bind(*leading, **args)
    except TypeError as exc:
        return f"args do not fit {fn.__module__}:{fn.__qualname__}{inspect.signature(fn)}: {exc}"
    except ValueError:  # no signature (a builtin): nothing to check
        pass
    return None


def check_modules(cfg: RunConfig) -> Found:
    """The ``modules`` import; the report's figures are registered names."""
    for i, mod in enumerate(cfg.modules):
        try:
            importlib.import_module(mod)
        except Exception as exc:  # noqa: BLE001 - any import failure is a config error to report
            yield ["modules", i], import_failure(mod, exc)
    known = set(registry.names("figures"))
    for i, name in enumerate(cfg.report.figures):
        if name not in known:
            yield ["report", "figures", i], (f"no report figure named {name!r} "
                                             f"(known: {', '.join(sorted(known)) or 'none'})")



def check_analyses(cfg: RunConfig) -> Found:
    """Each analysis function resolves, its form fits ``batched``, its args (run level and each step's) bind."""
    for aname, a in cfg.analyses.items():
        try:
            fn = resolve_function(a.function)
        except ValueError as exc:
            yield ["analyses", aname, "function"], str(exc)
            continue
        if a.batched != declaration_of(fn).batched:
            yield (["analyses", aname, "batched"], f"{a.function} does not accept the batched form "
                   "f(points, cases, **args) -> list (declare it with @mops.analysis(batched=True), or wrap a "
                   "one-pair analysis with mops.core.batching.per_pair)") if a.batched else (
                   ["analyses", aname, "batched"], f"{a.function} is a batched analysis f(points, cases, **args) "
                   "(its declaration says so): drop batched: false")
            continue
        leading = ([], []) if a.batched else ({}, None)
        err = bind_error(fn, leading, a.args)
        if err:
            yield ["analyses", aname, "args"], err
        for i, step in enumerate(cfg.steps):
            if aname in step.analyses and not err:
                err_step = bind_error(fn, leading, analysis_args(step, aname, a))
                if err_step:
                    yield ["steps", i, "analyses", aname, "args"], err_step


def check_assessment(cfg: RunConfig, known_cases: set[str]) -> Found:
    """The ``assessment`` block: its analysis, the calls it makes of it, an untuned seed, its statistics and case."""
    block = cfg.assessment
    if block is None:
        return
    where = ["assessment"]
    if block.analysis not in cfg.analyses:
        yield [*where, "analysis"], f"unknown analysis {block.analysis!r} (known: {', '.join(cfg.analyses)})"
        return
    a = cfg.analyses[block.analysis]
    try:
        fn = resolve_function(a.function)
    except ValueError:
        return  # reported under analyses
    leading = ([], []) if a.batched else ({}, None)
    for extra in ({"n": block.landings, "seed": block.seed}, {"seed": block.seed, "indices": [0], "log": block.log}):
        err = bind_error(fn, leading, {**a.args, **block.args, **extra})
        if err:
            yield [*where, "args"], f"the assessment calls {block.analysis!r} with {sorted(extra)}: {err}"
    if block.seed in tuning_seeds(cfg, block.analysis):
        yield [*where, "seed"], (f"seed {block.seed} is one the run tunes {block.analysis!r} with: the assessment "
                                 "draws landings the run did not use")
    for key, spec in block.statistics.model_dump(exclude={"args"}).items():
        try:
            resolve_function(spec)
        except ValueError as exc:
            yield [*where, "statistics", key], str(exc)
    if block.case is not None and block.case not in known_cases:
        yield [*where, "case"], f"unknown case {block.case!r}"


def check_setups(cfg: RunConfig, known_cases: set[str]) -> Found:
    """Set-ups' tunables are declared; criteria name known analyses and cases, resolve, bind, fit a declared unit."""
    for sname, s in cfg.setups.items():
        for i, t in enumerate(s.tunables):
            if t not in cfg.tunables:
                yield ["setups", sname, "tunables", i], f"unknown tunable {t!r}"
        for cname, c in s.criteria.items():
            where = ["setups", sname, "criteria", cname]
            if c.analysis not in cfg.analyses:
                yield [*where, "analysis"], f"unknown analysis {c.analysis!r} (known: {', '.join(cfg.analyses)})"
            try:
                fn = resolve_function(c.function)
            except ValueError as exc:
                yield [*where, "function"], str(exc)
            else:
                declared = getattr(fn, "unit", None)
                if declared is not None and c.unit is not None and declared != c.unit:
                    yield [*where, "unit"], (f"unit {c.unit!r} differs from the unit {declared!r} that "
                                             f"{c.function} declares")
                err = bind_error(fn, (None,), c.args)
                if err:
                    yield [*where, "args"], err
            if c.cases != "all":
                for i, n in enumerate(c.cases):
                    if n not in known_cases:
                        yield [*where, "cases", i], f"unknown case {n!r}"


def check_steps(cfg: RunConfig, known_cases: set[str]) -> Found:
    """Steps: unique names, known set-ups, cases and analyses, overrides that match, a met last step, a solver,
    an objective, equality criteria with targets."""
    patterns = [f"{s}.{c}" for s, st in cfg.setups.items() for c in st.criteria]
    names = [s.name for s in cfg.steps]
    for i, step in enumerate(cfg.steps):
        if names.index(step.name) != i:
            yield ["steps", i, "name"], f"step name {step.name!r} is used twice"
        for j, s in enumerate(step.setups):
            if s not in cfg.setups:
                yield ["steps", i, "setups", j], f"unknown set-up {s!r} (known: {', '.join(cfg.setups)})"
        for j, n in enumerate(step.cases or []):
            if n not in known_cases and not (n == ADDED and any(s.worst_case for s in cfg.steps[:i])):
                yield ["steps", i, "cases", j], f"unknown case {n!r}"
        for aname in step.analyses:
            if aname not in cfg.analyses:
                yield ["steps", i, "analyses", aname], f"unknown analysis {aname!r} (known: {', '.join(cfg.analyses)})"
        for j, pat in enumerate(step.worst_case.parameters if step.worst_case and not cfg.uncertain_from else []):
            if not any(matches(pat, n) for n in cfg.uncertain):
                yield ["steps", i, "worst_case", "parameters", j], f"{pat!r} matches no parameter of uncertain"
        for field in ("roles", "demands", "targets", "scalings"):
            for pat in getattr(step, field):
                if not any(matches(pat, p) for p in patterns):
                    yield ["steps", i, field, pat], (f"{pat!r} matches no criterion (criteria are named "
                                                     "'setup.criterion')")
        if not step.must_meet and i == len(cfg.steps) - 1:
            yield ["steps", i, "must_meet"], ("the last step's result is the run's result: it must be met "
                                              "(must_meet: false is for a step that later steps carry on from)")
        yield from check_solver(step.solver, ["steps", i, "solver"])
        roles = []
        for sname in (s for s in step.setups if s in cfg.setups):
            for cname, c in cfg.setups[sname].criteria.items():
                try:
                    eff = effective(step, f"{sname}.{cname}", c)
                except ValueError as exc:
                    yield ["steps", i, "scalings"], f"{sname}.{cname}: {exc}"
                    continue
                roles.append(eff.role)
                if eff.role == "equality" and eff.target is None:
                    where = ["setups", sname, "criteria", cname] if c.role == "equality" else ["steps", i, "roles"]
                    yield where, f"{sname}.{cname} is an equality criterion without a target (give target:)"
        if roles and "objective" not in roles:
            yield ["steps", i, "name"], f"step {step.name!r} has no objective criterion: give one the role objective"


def check_solver(solver: SolverConfig, where: list) -> Found:
    """The method is a registered back-end; its options fit the back-end's schema."""
    if solver.method not in registry.names("solvers"):
        yield [*where, "method"], f"unknown solver {solver.method!r} (known: {', '.join(solvers())})"
        return
    for opt in solver.options:
        if opt in ENGINE_OPTIONS:
            yield [*where, "options", opt], (
                f"{opt!r} is set by the engine (max_evals: under solver; jobs: mops run --jobs)")
    given = {k: v for k, v in solver.options.items() if k not in ENGINE_OPTIONS}
    while True:  # every bad option, one at a time
        try:
            options_of(solver.method, given)
            return
        except OptionError as exc:
            yield [*where, "options", exc.key], str(exc)
            given.pop(exc.key)


def check_case_parameters(cfg: RunConfig, run: LoadedRun) -> Found:
    """Cases against the ``case_parameters`` an analysis function declares (a tuple of names)."""
    family_of = {c: fam for fam, members in run.families.items() for c in members}
    seen: set[tuple[str, str]] = set()
    for step in cfg.steps:
        active = set(run.case_names(step.cases))
        for sname in step.setups:
            for c in cfg.setups[sname].criteria.values():
                declared = getattr(resolve_function(cfg.analyses[c.analysis].function), "case_parameters", None)
                if declared is None:
                    continue
                on = active if c.cases == "all" else active & set(run.case_names(c.cases))
                for case in sorted(on):
                    fam = family_of[case]
                    if (c.analysis, fam) in seen:
                        continue
                    have, want = set(run.cases[case].params), set(declared)
                    if have != want:
                        seen.add((c.analysis, fam))
                        parts = [f"unknown {sorted(have - want)}" if have - want else "",
                                 f"missing {sorted(want - have)}" if want - have else ""]
                        yield ["cases", fam], (f"case parameters do not fit analysis {c.analysis!r} "
                                               f"(it takes {sorted(want)}): {'; '.join(p for p in parts if p)}")
