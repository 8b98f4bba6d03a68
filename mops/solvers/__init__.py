"""Min-max solver back-ends behind one interface (:mod:`mops.solvers.base`).

Built in: ``sqp`` (:mod:`mops.solvers.sqp`) and ``pattern`` (:mod:`mops.solvers.pattern`), registered
on import of this package; third-party back-ends register under the plug-in kind ``solvers``
(entry-point group ``mops.solvers``). :func:`solver` finds one by name, :func:`solvers` lists them.
"""

from __future__ import annotations

from mops import registry
from mops.solvers.base import COMMON_OPTIONS, Capabilities, Option, OptionError, Outcome, Solver, Status, check_options
from mops.solvers.pattern import SOLVER as _PATTERN
from mops.solvers.sqp import SOLVER as _SQP

__all__ = ["solver", "solvers", "Solver", "Option", "Capabilities", "Status", "Outcome", "OptionError",
           "COMMON_OPTIONS", "ENGINE_OPTIONS", "check_options", "options_of"]

# options the engine sets for a run-file step (a run file may not): max_evals lives under solver, jobs and batch
# come from mops run --jobs/--backend, start_order from the tunable names
ENGINE_OPTIONS = ("batch", "jobs", "max_evals", "start_order")

registry.register_solver("sqp", _SQP)
registry.register_solver("pattern", _PATTERN)


def solver(method: str) -> Solver:
    """The back-end registered as ``method`` (ValueError naming the known ones otherwise)."""
    try:
        return registry.get("solvers", method)
    except registry.UnknownPlugin:
        raise ValueError(f"unknown method {method!r}; choose one of {', '.join(registry.names('solvers'))}") from None


def solvers() -> dict[str, Solver]:
    """Every known back-end by name (entry points loaded)."""
    return {name: registry.get("solvers", name) for name in registry.names("solvers")}


def options_of(method: str, given: dict) -> dict:
    """The options of back-end ``method``, ``given`` checked (:class:`OptionError` naming the key,
    also for an option of another back-end), defaults filled in."""
    return check_options(solver(method), given, solvers())
