"""The YAML run file: schema (pydantic), loading with file/line/key error messages, cross-checks.

Shape (normative, docs/run-file.md): ``run``, ``modules``, ``tunables``, ``cases``, ``analyses``, ``setups``
(each with its ``tunables`` and ``criteria``), ``steps`` and optionally ``report`` and ``assessment``.
Every error names the file, the line and the key path, and all of them are raised before any computation.
"""

from __future__ import annotations

import fnmatch
import hashlib
import importlib
import inspect
import itertools
import math
import os
import re
import sys
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from mops import registry
from mops.core.batching import is_batched
from mops.core.cases import Case
from mops.errors import MopsError
from mops.core.scaling import DEFAULT_EPS, Scaling
from mops.core.tunables import check_tunable

__all__ = [
    "RunConfig",
    "ConfigError",
    "load_run",
    "LoadedRun",
    "resolve_function",
    "json_schema",
    "overrides_for",
    "effective",
    "Effective",
    "analysis_args",
    "tuning_seeds",
]

Role = Literal["objective", "inequality", "equality", "passive"]
ADDED = "added"  # the family of the cases earlier steps' worst-case loops added


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class TunableConfig(_Strict):
    """A tunable: start value, finite bounds, optional log scale, unit (required), description."""

    start: float
    lower: float
    upper: float
    scale: Literal["linear", "log"] = "linear"
    unit: str
    description: str = ""

    @model_validator(mode="after")
    def _bounds(self) -> TunableConfig:
        check_tunable(self.start, self.lower, self.upper, self.scale)
        return self


class Linspace(_Strict):
    """``{linspace: [first, last, count]}`` in a grid."""

    linspace: tuple[float, float, int]

    @field_validator("linspace")
    @classmethod
    def _count(cls, v: tuple[float, float, int]) -> tuple[float, float, int]:
        if v[2] < 1:
            raise ValueError(f"linspace needs a count of at least 1, got {v[2]}")
        return v

    def values(self) -> list[float]:
        """The grid values: ``count`` evenly spaced from ``first`` to ``last`` inclusive."""
        a, b, n = self.linspace
        return [float(v) for v in np.linspace(a, b, n)]


class CaseConfig(_Strict):
    """Named parameters (``params``) or a ``grid`` expanding to ``family[p=v,...]`` cases.

    ``params`` of a grid entry are shared by all its members; grid values are lists or linspaces.
    """

    params: dict[str, float] = Field(default_factory=dict)
    grid: dict[str, list[float] | Linspace] | None = None

    @field_validator("grid")
    @classmethod
    def _non_empty(cls, v: dict[str, list[float] | Linspace] | None) -> dict[str, list[float] | Linspace] | None:
        for name, values in (v or {}).items():
            if isinstance(values, list) and not values:
                raise ValueError(f"grid axis {name!r} has no values")
        return v

    def count(self) -> int:
        """How many cases this entry stands for (without expanding a grid)."""
        return math.prod(g.linspace[2] if isinstance(g, Linspace) else len(g) for g in (self.grid or {}).values())

    def expand(self, name: str) -> list[Case]:
        """The cases this entry stands for (one for plain params, the product for a grid)."""
        if not self.grid:
            return [Case(name, self.params)]
        keys = list(self.grid)
        axes = [g.values() if isinstance(g, Linspace) else [float(v) for v in g] for g in self.grid.values()]
        labels = [_labels(axis) for axis in axes]
        out = []
        for idx in itertools.product(*(range(len(a)) for a in axes)):
            label = ",".join(f"{k}={labels[j][i]}" for j, (k, i) in enumerate(zip(keys, idx)))
            values = {k: axes[j][i] for j, (k, i) in enumerate(zip(keys, idx))}
            out.append(Case(f"{name}[{label}]", {**self.params, **values}))
        return out


def _labels(axis: list[float]) -> list[str]:
    """Short labels of grid values (6 significant digits, '2.0' style), exact reprs if those collide."""
    short = [f"{v:.6g}" for v in axis]
    short = [s + ".0" if s.lstrip("-").isdigit() else s for s in short]
    return short if len(set(short)) == len(short) else [repr(v) for v in axis]


class AnalysisConfig(_Strict):
    """An analysis: ``function`` as ``"module:name"``, fixed ``args``, its ``cost`` and form.

    ``cost: expensive`` analyses go out in parallel batches when the run has more than one job;
    ``cheap`` ones (the default) always run in-process. ``batched: true``: the function takes every
    uncached (design, case) pair of a batch in one call, ``f(points, cases, **args) -> list``
    (:mod:`mops.core.batching`).
    """

    function: str
    args: dict[str, Any] = Field(default_factory=dict)
    cost: Literal["cheap", "expensive"] = "cheap"
    batched: bool = False


class StepAnalysisConfig(_Strict):
    """A step's change to an analysis: ``args`` given here replace the run-level ones of the same name."""

    args: dict[str, Any] = Field(default_factory=dict)


class ScalingOverride(_Strict):
    """A step's change to a criterion's good/bad values or eps: only the fields given change; the
    merged scaling is checked (a step may move one side's good value alone)."""

    good_low: float | None = None
    bad_low: float | None = None
    good_high: float | None = None
    bad_high: float | None = None
    eps: float = DEFAULT_EPS


class ScalingFields(ScalingOverride):
    """Good/bad values and the softplus eps of a criterion; all optional, checked together."""

    @model_validator(mode="after")
    def _order(self) -> ScalingFields:
        self.scaling()
        return self

    def scaling(self) -> Scaling:
        """The :class:`Scaling` these fields describe (raises ValueError if inconsistent)."""
        return Scaling(self.good_low, self.bad_low, self.good_high, self.bad_high, self.eps)


class CriterionConfig(ScalingFields):
    """A criterion of a set-up: which analysis feeds it, which function computes it, how it counts."""

    analysis: str
    function: str
    args: dict[str, Any] = Field(default_factory=dict)
    unit: str | None = None
    role: Role = "objective"
    demand: float = 1.0
    target: float | None = None
    cases: Literal["all"] | list[str] = "all"
    failure_value: float = 10.0
    description: str = ""


class SetupConfig(_Strict):
    """A set-up: the tunables it owns and its criteria."""

    tunables: list[str]
    criteria: dict[str, CriterionConfig]
    description: str = ""


class SolverConfig(_Strict):
    """The step's solver: ``method`` (a registered back-end: sqp, pattern or a plug-in),
    ``max_evals`` (per start) and the back-end's options (checked against its schema)."""

    method: str = Field(default="sqp", examples=["sqp", "pattern"])
    max_evals: int | None = Field(default=None, gt=0)
    options: dict[str, Any] = Field(default_factory=dict)


class WorstCaseConfig(_Strict):
    """A step's worst-case loop (mops/commands/worst.py): after the optimisation, find the worst case over the
    corners of the uncertain ``parameters`` (names or patterns), add it, re-tune; ``rounds`` at most;
    ``method: search`` refines the worst corner by NOMAD with ``budget`` evaluations; above 10
    parameters a seeded random subset of ``max_corners`` corners is evaluated."""

    parameters: list[str] = Field(min_length=1)
    rounds: int = Field(default=3, ge=1)
    method: Literal["corners", "search"] = "corners"
    budget: int = Field(default=50, gt=0)
    max_corners: int = Field(default=64, gt=0)


class StepConfig(_Strict):
    """One step: set-ups optimised together, active cases and per-step overrides.

    ``roles``, ``demands``, ``targets`` and ``scalings`` are keyed by ``setup.criterion`` names or
    shell-style patterns (``"sca.*"``); later keys win over earlier ones. ``analyses`` overrides
    analysis args by analysis name (e.g. ``{mc: {args: {n: 100}}}``). ``must_meet`` false marks a
    stepping stone whose later steps carry on from its result: ending infeasible is reported but does
    not make the run unmet (failed criteria always do).
    """

    name: str
    setups: list[str]
    cases: list[str] | None = None
    roles: dict[str, Role] = Field(default_factory=dict)
    demands: dict[str, float] = Field(default_factory=dict)
    targets: dict[str, float] = Field(default_factory=dict)
    scalings: dict[str, ScalingOverride] = Field(default_factory=dict)
    analyses: dict[str, StepAnalysisConfig] = Field(default_factory=dict)
    solver: SolverConfig = Field(default_factory=SolverConfig)
    worst_case: WorstCaseConfig | None = None
    must_meet: bool = Field(True, description="false: a stepping stone that later steps carry on from; ending "
                                              "infeasible does not make the run unmet (failed criteria do)")


class ReportConfig(_Strict):
    """Report options: registered figure names drawn by ``mops report``."""

    figures: list[str] = Field(default_factory=list)


class AssessStatisticsConfig(_Strict):
    """The statistic functions of the assessment, each ``"module:name"`` resolved as a criterion's:
    ``limit`` (normal model, decides) and ``tail`` (beside it) ``f(result, name, *, probability, side) ->
    value``, ``tail_interval`` the same returning (low, high), ``exceedance`` ``f(result, name, *, limit,
    side) -> probability``, ``stdev`` ``f(result, name) -> value``, ``failed`` ``f(result, name) -> share``
    and ``curve`` ``f(values) -> (sorted values, log10 probability of exceedance)``; ``args`` gives
    more keyword arguments by statistic, e.g. ``{tail_interval: {n_boot: 50}}``."""

    limit: str
    tail: str
    tail_interval: str
    exceedance: str
    stdev: str
    failed: str
    curve: str
    args: dict[Literal["limit", "tail", "tail_interval", "exceedance", "stdev", "failed", "curve"],
               dict[str, Any]] = Field(default_factory=dict)

    def call(self, kind: str, *args: Any, **kwargs: Any) -> Any:
        """Statistic ``kind`` resolved and called with ``args``, ``kwargs`` and its extra ``args``."""
        return resolve_function(getattr(self, kind))(*args, **kwargs, **self.args.get(kind, {}))


class AssessQuantityConfig(_Strict):
    """A risk quantity: the analysis result's quantity ``sample``, its certification ``limit`` (in
    ``unit``) on ``side`` (``upper``: values above are forbidden) and the ``probability`` it may be passed with."""

    sample: str
    limit: float
    side: Literal["upper", "lower"] = "upper"
    probability: float = Field(default=1e-6, gt=0.0, lt=1.0)
    unit: str
    description: str = ""


class AssessProbabilityConfig(_Strict):
    """A probability to estimate: of ``sample`` beyond ``value`` (in ``unit``) on ``side``."""

    sample: str
    value: float
    side: Literal["upper", "lower"] = "upper"
    unit: str
    description: str = ""


class AssessmentConfig(_Strict):
    """The certification assessment ``mops assess`` runs at the final design (docs/assess.md): the run
    file's ``analysis`` (with ``args`` over its own; it must take ``n``, ``seed``, ``indices`` and
    ``log``) on ``landings`` samples of ``seed``, a seed no step tunes with; the risk ``quantities``,
    the ``probabilities`` to estimate, and for each quantity the ``closest`` samples to its limit
    re-simulated with the ``log`` signals on ``case`` (default the last step's first active case)."""

    analysis: str
    args: dict[str, Any] = Field(default_factory=dict)
    seed: int
    landings: int = Field(default=2000, gt=1)
    case: str | None = None
    statistics: AssessStatisticsConfig
    quantities: dict[str, AssessQuantityConfig] = Field(min_length=1)
    probabilities: dict[str, AssessProbabilityConfig] = Field(default_factory=dict)
    log: list[str] = Field(default_factory=list)
    closest: int = Field(default=10, ge=0)


class TunableOverride(_Strict):
    """An including file's change to an included tunable: only the fields given change."""

    start: float | None = None
    lower: float | None = None
    upper: float | None = None


class IncludeConfig(_Strict):
    """``include:`` entry: another run file (path relative to the including file) whose ``tunables``,
    ``analyses`` and ``setups`` (and ``modules``) join this run; ``rename`` gives its analyses other
    names here (the criteria follow), ``tunables`` changes start values or bounds of its tunables,
    ``cases`` (case or family names of the including file) are the cases its criteria apply to where
    they name none of their own (default: all a step's active cases)."""

    file: str
    rename: dict[str, str] = Field(default_factory=dict)
    tunables: dict[str, TunableOverride] = Field(default_factory=dict)
    cases: list[str] | None = None


DEFAULT_MAX_CASES = 10_000


class RunConfig(_Strict):
    """The whole run file.

    ``modules`` are imported first, with the run file's folder on the import path; ``max_cases``
    bounds the number of model cases (grids expanded), checked before the grids are expanded.
    ``include`` is resolved before validation (:func:`load_run`): the fields hold the merged content.
    """

    run: str
    description: str = ""
    include: list[str | IncludeConfig] = Field(default_factory=list)
    modules: list[str] = Field(default_factory=list)
    max_cases: int = Field(default=DEFAULT_MAX_CASES, gt=0)
    tunables: dict[str, TunableConfig]
    cases: dict[str, CaseConfig] = Field(default_factory=lambda: {"nominal": CaseConfig()})
    uncertain: dict[str, tuple[float, float]] = Field(default_factory=dict)  # case parameter -> [low, high]
    uncertain_from: str | None = None  # a registered model whose parameter table gives the box
    analyses: dict[str, AnalysisConfig]
    setups: dict[str, SetupConfig]
    steps: list[StepConfig] = Field(min_length=1)
    report: ReportConfig = Field(default_factory=ReportConfig)
    assessment: AssessmentConfig | None = None

    @field_validator("run")
    @classmethod
    def _name(cls, v: str) -> str:
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", v):
            raise ValueError("run name may contain letters, digits, '_', '.', '-' only")
        return v

    @field_validator("uncertain")
    @classmethod
    def _box(cls, v: dict[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
        for name, (low, high) in v.items():
            if not low < high:
                raise ValueError(f"uncertain parameter {name!r}: low {low} must be below high {high}")
        return v


def json_schema() -> dict[str, Any]:
    """The JSON Schema of run files (for editors; ``mops schema`` prints it)."""
    return RunConfig.model_json_schema()


# ----------------------------------------------------------------------------------------------
# errors with file, line and key


class ConfigError(MopsError, ValueError):
    """One or more problems in a run file; each line of the message names file, line and key."""

    def __init__(self, problems: Sequence[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


class _Lines:
    """Line numbers of YAML nodes by key path, from ``yaml.compose``."""

    def __init__(self, text: str):
        self.root = yaml.compose(text, Loader=yaml.SafeLoader)

    def line(self, path: Sequence[str | int]) -> int:
        """Line (1-based) of the deepest node of ``path`` that exists in the file."""
        node, line = self.root, 1
        for key in path:
            if node is None:
                break
            line = node.start_mark.line + 1
            if isinstance(node, yaml.MappingNode):
                nxt = None
                for k, v in node.value:
                    if k.value == str(key):
                        nxt, line = v, k.start_mark.line + 1
                        break
                node = nxt
            elif isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
                node = node.value[key]
                line = node.start_mark.line + 1
            else:
                break
        return line


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe loader that refuses a key given twice in one mapping (plain YAML keeps the last)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} given twice (first on line {seen[key]})", key_node.start_mark)
            seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


def _located(path: Path, lines: _Lines, found: Sequence[tuple[Sequence[str | int], str]],
             origins: _Origins | None = None) -> list[str]:
    """``file:line: key: message`` for each (key path, message), sorted by file and line, duplicates
    dropped; ``origins`` sends the entries that came from included files to the file and line they
    were written on (under their key path there)."""
    origins = origins or _Origins(path, lines)
    rows = sorted({(*origins.locate(loc), msg) for loc, msg in found},
                  key=lambda r: (r[0] != str(path), r[0], r[1], r[2], r[3]))
    return [f"{file}:{line}: {key}: {msg}" for file, line, key, msg in rows]


@dataclass(frozen=True)
class _Source:
    """Where an entry of the merged run file was written: the file, its lines and the key path there."""

    path: Path
    lines: _Lines
    prefix: tuple[str | int, ...]


class _Origins:
    """Key paths of the merged run file -> (file, line, key path) where they were written."""

    def __init__(self, path: Path, lines: _Lines):
        self.main = _Source(path, lines, ())
        self.entries: dict[tuple[str, str], _Source] = {}  # (section, name) -> where the entry came from

    def source(self, section: str, name: str) -> _Source:
        """Where entry ``name`` of ``section`` was written (this file unless it was included)."""
        return self.entries.get((section, name), _Source(self.main.path, self.main.lines, (section, name)))

    def locate(self, loc: Sequence[str | int]) -> tuple[str, int, str]:
        """(file, line, key path in that file) of the key path ``loc`` of the merged run file."""
        if len(loc) >= 2 and (loc[0], loc[1]) in self.entries:
            src = self.entries[(str(loc[0]), str(loc[1]))]
            where = [*src.prefix, *loc[2:]]
        else:
            src, where = self.main, list(loc)
        return str(src.path), src.lines.line(where), _key(where)


def _key(path: Sequence[str | int]) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(top level)"


def _pydantic_path(loc: Sequence[Any]) -> list[str | int]:
    # drop pydantic's union-branch tags such as 'list[float]' or 'Linspace'
    return [p for p in loc if isinstance(p, int) or not re.match(r"^(list|dict|function-|tuple|Linspace|literal)", str(p))]


# ----------------------------------------------------------------------------------------------
# functions named in the run file


def resolve_function(spec: str) -> Callable[..., Any]:
    """Import ``"package.module:name"`` and return the callable (ValueError with a clear message).

    Parameters
    ----------
    spec : str
        ``"package.module:name"``.

    Returns
    -------
    callable
        The function.
    """
    if ":" not in spec:
        raise ValueError(f"function {spec!r} must be written as 'module:name'")
    mod_name, _, attr = spec.partition(":")
    try:
        module = importlib.import_module(mod_name)
    except Exception as exc:  # noqa: BLE001 - a module that raises on import is named with file and line
        raise ValueError(f"{_import_failure(mod_name, exc)} (function {spec!r})") from None
    fn = getattr(module, attr, None)
    if fn is None or not callable(fn):
        raise ValueError(f"module {mod_name!r} has no function {attr!r}")
    return fn


@dataclass
class LoadedRun:
    """A validated run file: the config, its source path and text hash, the expanded cases and the
    ``resolved`` text (the text itself, or with its ``include:`` files merged in: a run folder's ``run.yaml``)."""

    config: RunConfig
    path: Path
    text: str
    sha256: str
    cases: dict[str, Case]
    families: dict[str, list[str]]
    resolved: str = ""

    def with_cases(self, cases: Mapping[str, Mapping[str, float]], family: str | None = None) -> LoadedRun:
        """This run with more cases (name -> parameters), each its own family and all in ``family``."""
        added = {n: Case(n, p) for n, p in cases.items()}
        families = self.families | {n: [n] for n in added} | ({family: list(added)} if family else {})
        return replace(self, cases=self.cases | added, families=families)

    def case_names(self, selection: Sequence[str] | None) -> list[str]:
        """Expand case or family names (``None`` = every case) to case names, in declaration order."""
        if selection is None:
            return list(self.cases)
        out: list[str] = []
        for name in selection:
            for c in self.families.get(name, [name] if name in self.cases else []):
                if c not in out:
                    out.append(c)
        return out


@dataclass(frozen=True)
class Effective:
    """A criterion's role, demand, target and scaling as they hold in one step (after overrides)."""

    role: Role
    demand: float
    target: float | None
    scaling: Scaling


def effective(step: StepConfig, key: str, c: CriterionConfig) -> Effective:
    """Apply the step's overrides (later matching keys win) to criterion ``c`` named ``key``
    (``setup.criterion``); ValueError if the overridden scaling is inconsistent."""
    role = (overrides_for(key, step.roles) or [c.role])[-1]
    demand = (overrides_for(key, step.demands) or [c.demand])[-1]
    target = (overrides_for(key, step.targets) or [c.target])[-1]
    scaling = c.scaling()
    for s in overrides_for(key, step.scalings):
        scaling = replace(scaling, **s.model_dump(exclude_unset=True))
    return Effective(role, float(demand), target, scaling)


def _bind_error(fn: Callable[..., Any], leading: tuple, args: Mapping[str, Any]) -> str | None:
    try:
        inspect.signature(fn).bind(*leading, **args)
    except TypeError as exc:
        return f"args do not fit {fn.__module__}:{fn.__qualname__}{inspect.signature(fn)}: {exc}"
    except ValueError:  # no signature (a builtin): nothing to check
        pass
    return None


def _on_import_path(folder: Path) -> None:
    """Put ``folder`` first on the import path of this process and of the worker processes it starts
    (``PYTHONPATH``), unless it is there already."""
    entry = str(folder.resolve())
    if entry not in sys.path:
        sys.path.insert(0, entry)
    paths = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if entry not in paths:
        os.environ["PYTHONPATH"] = os.pathsep.join([entry, *paths])


def _import_failure(mod: str, exc: BaseException) -> str:
    """``cannot import module ...`` with the file and line where the import failed."""
    if isinstance(exc, SyntaxError) and exc.filename:
        where = f"{exc.filename}:{exc.lineno}"
    else:
        frames = traceback.extract_tb(exc.__traceback__)
        inside = [f for f in frames if "importlib" not in f.filename and not f.filename.startswith("<frozen")]
        where = f"{inside[-1].filename}:{inside[-1].lineno}" if inside else ""
    return f"cannot import module {mod!r}: {type(exc).__name__}: {exc}" + (f" (at {where})" if where else "")


def _check_modules(cfg: RunConfig) -> Iterator[tuple[list, str]]:
    for i, mod in enumerate(cfg.modules):
        try:
            importlib.import_module(mod)
        except Exception as exc:  # noqa: BLE001 - any import failure is a config error to report
            yield ["modules", i], _import_failure(mod, exc)
    known = set(registry.names("figures"))
    for i, name in enumerate(cfg.report.figures):
        if name not in known:
            yield ["report", "figures", i], f"no report figure named {name!r} (known: {', '.join(sorted(known)) or 'none'})"


def analysis_args(step: StepConfig, name: str, a: AnalysisConfig) -> dict[str, Any]:
    """The args of analysis ``name`` in ``step``: the run-level ones with the step's replacing them."""
    return {**a.args, **(step.analyses[name].args if name in step.analyses else {})}


def _check_analyses(cfg: RunConfig) -> Iterator[tuple[list, str]]:
    for aname, a in cfg.analyses.items():
        try:
            fn = resolve_function(a.function)
        except ValueError as exc:
            yield ["analyses", aname, "function"], str(exc)
            continue
        if a.batched != is_batched(fn):
            yield (["analyses", aname, "batched"], f"{a.function} does not accept the batched form "
                   "f(points, cases, **args) -> list (declare it with mops.core.batching.batched, or wrap a one-pair "
                   "analysis with mops.core.batching.per_pair)") if a.batched else (
                   ["analyses", aname, "function"], f"{a.function} is a batched analysis f(points, cases, **args): "
                   "give it batched: true")
            continue
        leading = ([], []) if a.batched else ({}, None)
        err = _bind_error(fn, leading, a.args)
        if err:
            yield ["analyses", aname, "args"], err
        for i, step in enumerate(cfg.steps):
            if aname in step.analyses and not err:
                err_step = _bind_error(fn, leading, analysis_args(step, aname, a))
                if err_step:
                    yield ["steps", i, "analyses", aname, "args"], err_step


def tuning_seeds(cfg: RunConfig, analysis: str) -> set[int]:
    """The ``seed`` values the steps of a run call ``analysis`` with (its run-level args, each step's
    overrides, else the function's default)."""
    a = cfg.analyses[analysis]
    default = inspect.signature(resolve_function(a.function)).parameters.get("seed")
    fallback = {} if default is None or default.default is inspect.Parameter.empty else {"seed": default.default}
    return {int(args["seed"]) for step in cfg.steps if "seed" in (args := {**fallback, **analysis_args(step, analysis, a)})}


def _check_assessment(cfg: RunConfig, known_cases: set[str]) -> Iterator[tuple[list, str]]:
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
        err = _bind_error(fn, leading, {**a.args, **block.args, **extra})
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


def _check_setups(cfg: RunConfig, known_cases: set[str]) -> Iterator[tuple[list, str]]:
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
                    yield [*where, "unit"], f"unit {c.unit!r} differs from the unit {declared!r} that {c.function} declares"
                err = _bind_error(fn, (None,), c.args)
                if err:
                    yield [*where, "args"], err
            if c.cases != "all":
                for i, n in enumerate(c.cases):
                    if n not in known_cases:
                        yield [*where, "cases", i], f"unknown case {n!r}"


def _check_steps(cfg: RunConfig, known_cases: set[str]) -> Iterator[tuple[list, str]]:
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
            if not any(_matches(pat, n) for n in cfg.uncertain):
                yield ["steps", i, "worst_case", "parameters", j], f"{pat!r} matches no parameter of uncertain"
        for field in ("roles", "demands", "targets", "scalings"):
            for pat in getattr(step, field):
                if not any(_matches(pat, p) for p in patterns):
                    yield ["steps", i, field, pat], f"{pat!r} matches no criterion (criteria are named 'setup.criterion')"
        if not step.must_meet and i == len(cfg.steps) - 1:
            yield ["steps", i, "must_meet"], ("the last step's result is the run's result: it must be met "
                                              "(must_meet: false is for a step that later steps carry on from)")
        yield from _check_solver(step.solver, ["steps", i, "solver"])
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


def _check_solver(solver: SolverConfig, where: list) -> Iterator[tuple[list, str]]:
    """The method is a registered back-end; its options fit the back-end's schema."""
    from mops.solvers import OptionError, options_of, solvers
    from mops.engine.step import ENGINE_OPTIONS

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


def _check_case_parameters(cfg: RunConfig, run: LoadedRun) -> Iterator[tuple[list, str]]:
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


def _matches(pattern: str, name: str) -> bool:
    return fnmatch.fnmatchcase(name, pattern)


def _read_yaml(path: Path) -> tuple[str, Any, _Lines]:
    """The text, parsed data and line index of a run file (ConfigError naming file and line)."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError([f"{path}: cannot read the run file: {exc.strerror or exc}"]) from None
    if b"\0" in raw:
        raise ConfigError([f"{path}: a binary file (it holds NUL bytes), not a YAML run file"])
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ConfigError([f"{path}:{line}: not UTF-8 text (byte {exc.start}: {exc.reason}); save the run file "
                           f"as UTF-8"]) from None
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
        lines = _Lines(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark else 1
        raise ConfigError([f"{path}:{line}: YAML syntax error: {exc}"]) from None
    if not isinstance(data, dict):
        raise ConfigError([f"{path}:1: the run file must be a mapping with keys run, tunables, ..."])
    return text, data, lines


INCLUDED = ("tunables", "analyses", "setups")
"""The sections an ``include:`` takes from another run file (with its ``modules``)."""
_SINGULAR = {"tunables": "tunable", "analyses": "analysis", "setups": "set-up"}


def _with_criteria(setup: Any, change: Callable[[dict], dict]) -> Any:
    """A set-up's raw mapping with ``change`` applied to each criterion's mapping (others left as they are)."""
    criteria = setup.get("criteria") if isinstance(setup, dict) else None
    if not isinstance(criteria, dict):
        return setup
    return {**setup, "criteria": {n: change(c) if isinstance(c, dict) else c for n, c in criteria.items()}}


def _included_setup(setup: Any, inc: IncludeConfig) -> Any:
    """An included set-up's raw mapping: its criteria's ``analysis`` renamed as ``inc`` renames it, and
    ``inc.cases`` given to each criterion that names no cases of its own."""
    if inc.rename:
        setup = _with_criteria(setup, lambda c: {**c, "analysis": inc.rename.get(c.get("analysis"), c.get("analysis"))})
    if inc.cases is not None:
        setup = _with_criteria(setup, lambda c: {**c, "cases": list(inc.cases)} if c.get("cases", "all") == "all" else c)
    return setup


def _include_assessment(data: dict, merged: dict, origins: _Origins, inc: IncludeConfig, inc_data: dict,
                        inc_origins: _Origins, at: tuple[Path, _Lines, int]) -> list[str]:
    """Take the ``assessment:`` block of an included file into ``merged`` (its analysis renamed as the
    include renames it), unless the including file declares its own; a second, different block from
    another included file is an error at that ``include:`` entry. Returns the problems."""
    block = inc_data.get("assessment")
    if "assessment" in data or not isinstance(block, dict) or not block:
        return []
    if "analysis" in block:
        block = {**block, "analysis": inc.rename.get(block["analysis"], block["analysis"])}
    if "assessment" in merged:
        if merged["assessment"] == block:
            return []
        first = origins.source("assessment", next(iter(merged["assessment"]))).path.name
        path, lines, i = at
        return _located(path, lines, [(["include", i], f"{inc.file} declares another assessment: block than "
                                                         f"{first}; declare the one to use in this file")])
    merged["assessment"] = block
    for key in block:
        origins.entries[("assessment", key)] = inc_origins.source("assessment", key)
    return []


def _include(path: Path, data: dict, lines: _Lines, chain: tuple[Path, ...] = ()) -> tuple[dict, _Origins]:
    """``data`` with the ``tunables``, ``analyses``, ``setups`` and ``modules`` of its ``include:`` files
    merged in (recursively, paths relative to the including file), their ``assessment:`` block where this
    file has none (:func:`_include_assessment`), and where each entry came from.

    A name defined twice is an error naming both places, unless the definitions are identical (then
    they are one: two set-ups sharing an analysis). ConfigError on every problem found."""
    origins = _Origins(path, lines)
    entries = data.get("include")
    if not entries or not isinstance(entries, list):
        return data, origins  # absent, or wrong: the schema says so
    merged = dict(data)
    for section in INCLUDED:
        merged[section] = dict(data[section]) if isinstance(data.get(section), dict) else {}
    modules = list(data.get("modules") or []) if isinstance(data.get("modules"), list) else []
    problems: list[str] = []
    for i, entry in enumerate(entries):
        try:
            inc = IncludeConfig(file=entry) if isinstance(entry, str) else IncludeConfig.model_validate(entry)
        except ValidationError as exc:
            problems += _located(path, lines, [(["include", i, *_pydantic_path(e["loc"])], e["msg"]) for e in exc.errors()])
            continue
        inc_path = path.parent / inc.file
        if inc_path.resolve() in (*chain, path.resolve()):
            problems += _located(path, lines, [(["include", i], f"{inc.file} includes itself (through "
                                                f"{' -> '.join(p.name for p in (*chain, path))})")])
            continue
        try:
            _, inc_data, inc_lines = _read_yaml(inc_path)
            inc_data, inc_origins = _include(inc_path, inc_data, inc_lines, (*chain, path.resolve()))
        except ConfigError as exc:
            problems += exc.problems
            continue
        sections = {s: inc_data.get(s) if isinstance(inc_data.get(s), dict) else {} for s in INCLUDED}
        for key, section, given in (("rename", "analyses", inc.rename), ("tunables", "tunables", inc.tunables)):
            problems += _located(path, lines, [(["include", i, key, name], f"{inc.file} has no {_SINGULAR[section]} {name!r}")
                                               for name in given if name not in sections[section]])
        for section in INCLUDED:
            for name, value in sections[section].items():
                new = inc.rename.get(name, name) if section == "analyses" else name
                src = inc_origins.source(section, name)
                if section == "setups":
                    value = _included_setup(value, inc)
                if section == "tunables" and name in inc.tunables and isinstance(value, dict):
                    value = {**value, **inc.tunables[name].model_dump(exclude_none=True)}
                    src = _Source(path, lines, ("include", i, "tunables", name))
                if new in merged[section]:
                    if merged[section][new] != value:
                        f_file, f_line, _ = origins.locate([section, new])
                        problems += _located(src.path, src.lines, [(list(src.prefix), (
                            f"{_SINGULAR[section]} {new!r} is defined also in {f_file}:{f_line} (names must not collide "
                            f"across included run files; identical definitions are one)"))])
                    continue
                merged[section][new] = value
                origins.entries[(section, new)] = src
        modules += [m for m in inc_data.get("modules") or [] if isinstance(m, str) and m not in modules]
        problems += _include_assessment(data, merged, origins, inc, inc_data, inc_origins, (path, lines, i))
    if problems:
        raise ConfigError(problems)
    if modules:
        merged["modules"] = modules
    return merged, origins


def load_run(path: str | Path) -> LoadedRun:
    """Read, validate and cross-check a run file; raise :class:`ConfigError` naming file, line and key.

    ``include:`` files are merged first (:func:`_include`); errors in what they contribute name the
    included file and its line.

    Parameters
    ----------
    path : str or Path
        The run file (YAML, docs/run-file.md).

    Returns
    -------
    LoadedRun
        The validated run: its config, path, text, SHA-256 of the text and the expanded cases.
    """
    path = Path(path)
    text, data, lines = _read_yaml(path)
    data, origins = _include(path, data, lines)
    try:
        cfg = RunConfig.model_validate(data)
    except ValidationError as exc:
        found = []
        for err in exc.errors():
            msg = err["msg"].removeprefix("Value error, ")
            found.append((_pydantic_path(err["loc"]), "unknown key" if err["type"] == "extra_forbidden" else msg))
        raise ConfigError(_located(path, lines, found, origins)) from None
    n_cases = sum(c.count() for c in cfg.cases.values())
    if n_cases > cfg.max_cases:
        raise ConfigError(_located(path, lines, [(["cases"], (
            f"{n_cases} cases (grids expanded) exceed max_cases = {cfg.max_cases}; every evaluation runs the "
            f"analyses on each active case: give fewer, or raise max_cases: if this is meant"))]))
    if cfg.modules:
        _on_import_path(path.parent)
    cases: dict[str, Case] = {}
    families: dict[str, list[str]] = {}
    for name, c in cfg.cases.items():
        expanded = c.expand(name)
        families[name] = [e.name for e in expanded]
        cases.update({e.name: e for e in expanded})
    resolved = text if not cfg.include else _resolved_text(path, data)
    run = LoadedRun(cfg, path, text, hashlib.sha256(text.encode()).hexdigest(), cases, families, resolved)
    known = set(families) | set(cases)
    found = [*_check_modules(cfg), *_check_analyses(cfg), *_check_setups(cfg, known), *_check_steps(cfg, known),
             *_check_assessment(cfg, known)]
    if not found:  # the case check resolves the functions and names the checks above validated
        found = list(_check_case_parameters(cfg, run))
    if found:
        raise ConfigError(_located(path, lines, found, origins))
    return run


def _resolved_text(path: Path, data: Mapping[str, Any]) -> str:
    """The run file with its includes merged in, as YAML (what a run folder records as ``run.yaml``)."""
    body = yaml.safe_dump({k: v for k, v in data.items() if k != "include"}, sort_keys=False, width=120,
                          allow_unicode=True)
    return f"# {path.name} with its include: files merged in (mops run records this)\n{body}"


def overrides_for(name: str, table: Mapping[str, Any]) -> list[Any]:
    """Values of ``table`` whose key (a name or pattern) matches ``name``, in file order."""
    return [v for pat, v in table.items() if _matches(pat, name)]
