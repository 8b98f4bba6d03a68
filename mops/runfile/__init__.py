"""The run-file loader: the YAML schema, line-located errors, includes, load-time checks and run queries.

One job per module: :mod:`~mops.runfile.schema` (pydantic models, :func:`json_schema`),
:mod:`~mops.runfile.assessment` (the ``assessment:`` block's models), :mod:`~mops.runfile.yamltext` (YAML with
line numbers, :class:`ConfigError`), :mod:`~mops.runfile.include` (``include:``), :mod:`~mops.runfile.checks`
(cross-checks), :mod:`~mops.runfile.declared` (the analyses' declarations: form, cost, tunables checked),
:mod:`~mops.runfile.hold` (``hold:``, the held result files read), :mod:`~mops.runfile.loaded`
(:class:`LoadedRun` and the run queries) and :mod:`~mops.runfile.load` (:func:`load_run`). Function lookup
is :mod:`mops.core.functions`'.
"""

from mops.runfile.assessment import (AssessmentConfig, AssessProbabilityConfig, AssessQuantityConfig,
                                     AssessStatisticsConfig)
from mops.runfile.load import load_run
from mops.runfile.loaded import Effective, LoadedRun, analysis_args, effective, overrides_for, tuning_seeds
from mops.runfile.schema import (ADDED, AnalysisConfig, CaseConfig, CriterionConfig, Role, RunConfig, SetupConfig,
                                 SolverConfig, StepAnalysisConfig, StepConfig, TunableConfig, json_schema)
from mops.runfile.yamltext import ConfigError

__all__ = ["load_run", "LoadedRun", "ConfigError", "RunConfig", "json_schema", "effective", "Effective",
           "analysis_args", "overrides_for", "tuning_seeds", "ADDED", "Role", "AnalysisConfig", "CaseConfig",
           "CriterionConfig", "SetupConfig", "SolverConfig", "StepAnalysisConfig", "StepConfig", "TunableConfig",
           "AssessmentConfig", "AssessProbabilityConfig", "AssessQuantityConfig", "AssessStatisticsConfig"]
