"""The solver back-end interface: options as a schema, capabilities, status codes.

A back-end is an object with

``name`` : str
    the ``method`` that selects it (``solve_minmax(method=...)``, ``solver.method`` in a run file);
``options`` : dict[str, Option]
    its own options (the common ones, :data:`COMMON_OPTIONS`, hold for every back-end);
``capabilities`` : Capabilities
    what it needs and guarantees;
``solve(ev, x0, opts) -> Outcome``
    minimise ``max f`` from ``x0`` (already evaluated, ``ev.sizes`` set) asking for points only
    through ``ev`` (:class:`mops.solvers.points.PointEvaluator`: cache, batch hook, failure value,
    budget); ``opts`` holds every option, validated, defaults filled in. It returns how it stopped;
    the caller picks the best evaluated point;
``step_options(n_free, expensive) -> dict`` (optional)
    defaults the engine sets for a run-file step with ``n_free`` free tunables, ``expensive`` if
    an analysis of the step is expensive or batched (chosen from the run file alone, never from ``--jobs``).

Back-ends register under the plug-in kind ``solvers`` (:func:`mops.registry.register_solver`, or
the entry-point group ``mops.solvers`` naming the back-end object).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import Enum
from typing import Any, Protocol

import numpy as np

from mops.solvers.points import PointEvaluator, Vector

__all__ = ["Option", "Capabilities", "Status", "Outcome", "Solver", "COMMON_OPTIONS", "OptionError",
           "check_options", "positive", "positive_int", "non_negative_int", "one_of", "boolean", "number"]


class Status(str, Enum):
    """How a solve ended (``MinmaxResult.status``, ``result.json`` ``steps[i].status``)."""

    CONVERGED = "converged"  # the back-end's own stopping test held
    MAX_EVALS = "max_evals"  # the budget of calls ran out
    STOPPED = "stopped"  # the back-end stopped otherwise (iteration limit, abnormal stop)
    NO_START = "no_start"  # the start point could not be evaluated
    NO_FREE = "no_free"  # nothing to optimise: x0 evaluated only


@dataclass(frozen=True)
class Outcome:
    """What a back-end's ``solve`` reports: iterations, status and a message."""

    nit: int
    status: Status
    message: str


@dataclass(frozen=True)
class Capabilities:
    """What a back-end needs and guarantees.

    ``needs_finite_bounds``: refuses infinite bounds; ``handles_equalities``: honours ``eq``;
    ``deterministic``: the same call gives the same points, so a resumed run retraces its record.
    """

    needs_finite_bounds: bool = False
    handles_equalities: bool = True
    deterministic: bool = True


@dataclass(frozen=True)
class Option:
    """One option: ``default``, a ``check`` that returns the value (converted) or raises ValueError,
    and a one-line ``doc`` (with its unit)."""

    default: Any
    doc: str
    check: Callable[[Any], Any] | None = None


class Solver(Protocol):
    """The protocol of a back-end (see the module docstring)."""

    name: str
    options: Mapping[str, Option]
    capabilities: Capabilities

    def solve(self, ev: PointEvaluator, x0: Vector, opts: Mapping[str, Any]) -> Outcome:
        """Minimise from x0 through ev."""
        ...


class OptionError(ValueError):
    """A bad solver option; ``key`` names it."""

    def __init__(self, key: str, message: str):
        self.key = key
        super().__init__(message)

    def __reduce__(self):  # as a worker process sends it back
        return type(self), (self.key, str(self))


# -- checks for option values ----------------------------------------------------------------------
def number(v: Any) -> float:
    """A finite real number."""
    if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating) or not math.isfinite(v):
        raise ValueError(f"must be a finite number, got {v!r}")
    return float(v)


def positive(v: Any) -> float:
    """A finite number > 0."""
    if not number(v) > 0:
        raise ValueError(f"must be > 0, got {v!r}")
    return float(v)


def positive_int(v: Any) -> int:
    """An integer >= 1."""
    if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 1:
        raise ValueError(f"must be an integer >= 1, got {v!r}")
    return int(v)


def non_negative_int(v: Any) -> int:
    """An integer >= 0."""
    if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 0:
        raise ValueError(f"must be an integer >= 0, got {v!r}")
    return int(v)


def boolean(v: Any) -> bool:
    """True or False."""
    if not isinstance(v, bool):
        raise ValueError(f"must be true or false, got {v!r}")
    return v


def one_of(*choices: str) -> Callable[[Any], str]:
    """A check that the value is one of ``choices``."""
    def check(v: Any) -> str:
        if v not in choices:
            raise ValueError(f"must be one of {', '.join(map(repr, choices))}, got {v!r}")
        return v
    return check


def _optional(check: Callable[[Any], Any]) -> Callable[[Any], Any]:
    return lambda v: None if v is None else check(v)


def _callable(v: Any) -> Any:
    if v is not None and not callable(v):
        raise ValueError(f"must be callable, got {v!r}")
    return v


def _integer(v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int | np.integer):
        raise ValueError(f"must be an integer, got {v!r}")
    return int(v)


COMMON_OPTIONS: dict[str, Option] = {
    "max_evals": Option(None, "budget of objectives calls per start (default: the back-end's)",
                        _optional(positive_int)),
    "starts": Option(1, "starts: x0 plus starts - 1 scrambled Sobol points within the bounds; the best kept",
                     positive_int),
    "seed": Option(0, "seed of the Sobol start points and of randomised back-ends", _integer),
    "feas_tol": Option(1e-6, "constraint violation still counted feasible (ineq and |eq|)", positive),
    "failure_value": Option(1e10, "value that replaces a failed evaluation", number),
    "jobs": Option(1, "joblib loky processes per batch (1 = serial); ignored with batch", positive_int),
    "batch": Option(None, "callable(list of x) -> list of objective arrays, once per batch", _callable),
    "display": Option(False, "progress printed by the back-end on stdout", boolean),
}


def check_options(solver: Solver, given: Mapping[str, Any],
                  others: Mapping[str, Solver] | None = None) -> dict[str, Any]:
    """Every option of ``solver`` (common and own), the given ones checked, the rest defaulted.

    Raises :class:`OptionError` for an unknown option (naming the back-end it belongs to, if one of
    ``others`` has it) or a bad value.
    """
    schema = {**COMMON_OPTIONS, **solver.options}
    out: dict[str, Any] = {}
    for key, value in given.items():
        if key not in schema:
            owners = sorted(name for name, s in (others or {}).items() if key in s.options)
            hint = (f"it is an option of {', '.join(map(repr, owners))}" if owners
                    else f"known: {', '.join(sorted(schema))}")
            raise OptionError(key, f"unknown solver option {key!r} for {solver.name!r} ({hint})")
        check = schema[key].check
        try:
            out[key] = check(value) if check is not None else value
        except ValueError as exc:
            raise OptionError(key, f"option {key} {exc}") from None
    return {**{k: o.default for k, o in schema.items()}, **out}
