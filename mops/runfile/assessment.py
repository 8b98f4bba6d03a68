"""The schema of the run file's ``assessment:`` block (``mops assess``, docs/assess.md)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from mops.core.functions import resolve_function
from mops.runfile.section import Section

__all__ = ["AssessmentConfig", "AssessStatisticsConfig", "AssessQuantityConfig", "AssessProbabilityConfig"]


class AssessStatisticsConfig(Section):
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


class AssessQuantityConfig(Section):
    """A risk quantity: the analysis result's quantity ``sample``, its certification ``limit`` (in
    ``unit``) on ``side`` (``upper``: values above are forbidden) and the ``probability`` it may be passed with."""

    sample: str
    limit: float
    side: Literal["upper", "lower"] = "upper"
    probability: float = Field(default=1e-6, gt=0.0, lt=1.0)
    unit: str
    description: str = ""


class AssessProbabilityConfig(Section):
    """A probability to estimate: of ``sample`` beyond ``value`` (in ``unit``) on ``side``."""

    sample: str
    value: float
    side: Literal["upper", "lower"] = "upper"
    unit: str
    description: str = ""


class AssessmentConfig(Section):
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
