"""The typed result of a run: ``result.json`` as dataclasses (format: docs/run-folder.md).

:class:`RunResult` is the whole file, :class:`StepResult` one ``steps[i]`` entry and :class:`Criterion` one
criterion on one case. The runner writes them (:mod:`mops.record.writer`), :mod:`mops.record.reader`
reads them. ``to_dict`` gives the file's keys in their order; ``from_dict`` reads files of earlier
versions (keys they lack take their defaults) and keeps keys it does not know in ``extra``, so that a
file read and written again loses nothing.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from mops.core.held import NOTHING_HELD, Held, HeldSource
from mops.solvers import COMMON_OPTIONS

if TYPE_CHECKING:
    from mops.engine.problem import StepProblem

__all__ = ["Criterion", "StepResult", "RunResult", "Perturbation", "feas_tol", "held_to_dict", "held_from_dict"]


def feas_tol(problem: StepProblem) -> float:
    """The constraint violation the step still counts feasible (solver option ``feas_tol``)."""
    return float(problem.config.solver.options.get("feas_tol", COMMON_OPTIONS["feas_tol"].default))


@dataclass(frozen=True)
class Criterion:
    """One criterion on one case, as recorded or re-evaluated.

    ``value`` is the raw number in ``unit`` (None where it failed), ``scaled`` the scaled value c^
    (dimensionless; the failure value where it failed); ``demand`` (inequality) and ``target``
    (equality, in ``unit``) as they held in the step.
    """

    setup: str
    name: str
    case: str
    role: str
    unit: str
    value: float | None
    scaled: float
    demand: float | None = None
    target: float | None = None
    scaling: Mapping[str, float] | None = None
    error: str | None = None

    @property
    def key(self) -> str:
        """``setup.criterion``, the name step overrides and regression tolerances match."""
        return f"{self.setup}.{self.name}"

    @property
    def failed(self) -> bool:
        """True where the analysis or the criterion failed."""
        return self.error is not None

    def status(self, feas_tol: float = 1e-6) -> str:
        """``ok``, ``NOT MET`` (objective above 1, inequality above its demand), ``off`` (equality away
        from its target), ``FAILED``, or ``""`` for a passive criterion; constraints judged with the
        solver's feasibility tolerance ``feas_tol`` (the criterion's unit for equalities)."""
        if self.failed:
            return "FAILED"
        if self.role == "passive":
            return ""
        if self.role == "equality":
            return "ok" if self.value is not None and abs(self.value - float(self.target)) <= feas_tol else "off"
        if self.role == "inequality":
            return "ok" if self.scaled - (1.0 if self.demand is None else self.demand) <= feas_tol else "NOT MET"
        return "ok" if self.scaled <= 1.0 else "NOT MET"

    def violates(self, feas_tol: float = 1e-6) -> bool:
        """True where the criterion fails or misses its demand (see :meth:`status`)."""
        return self.status(feas_tol) in ("NOT MET", "off", "FAILED")

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Criterion:
        """From a ``criteria`` entry of ``result.json`` or of :func:`mops.record.recorder.read_history`."""
        error = d.get("error") or ("failed" if d.get("failed") else None)
        return cls(d["setup"], d["name"], d["case"], d["role"], d.get("unit", ""), d.get("value"), float(d["scaled"]),
                   d.get("demand"), d.get("target"), d.get("scaling"), error)

    def to_dict(self) -> dict[str, Any]:
        """The ``criteria`` entry of ``result.json`` (``error``: only where it failed)."""
        return {"setup": self.setup, "case": self.case, "name": self.name, "role": self.role, "unit": self.unit,
                "value": self.value, "scaled": self.scaled, "demand": self.demand, "target": self.target,
                "scaling": None if self.scaling is None else dict(self.scaling), "failed": self.failed,
                **({"error": self.error} if self.error is not None else {})}


def held_to_dict(held: Held) -> dict[str, Any]:
    """``steps[i].held`` of ``result.json``: ``values`` by name and ``sources`` (path, step, sha256, tunables)."""
    return {"values": dict(held.values),
            "sources": [{"path": s.path, "step": s.step, "sha256": s.sha256, "tunables": list(s.tunables)}
                        for s in held.sources]}


def held_from_dict(d: Mapping[str, Any] | None) -> Held:
    """The :class:`~mops.core.held.Held` of a ``steps[i].held`` entry (none where the file has no entry)."""
    if not d:
        return NOTHING_HELD
    return Held(d.get("values", {}), tuple(HeldSource(s["path"], s["step"], s["sha256"], tuple(s["tunables"]))
                                           for s in d.get("sources", [])))


# keys a step writes only where they have a value (older files may lack them, a step without a
# worst-case loop has no added_cases)
_OPTIONAL = ("status", "starts", "start", "timings", "added_cases", "worst_case")


@dataclass
class StepResult:
    """One completed step: a ``steps[i]`` entry of ``result.json``.

    ``minmax`` is the largest scaled objective (None where not finite), ``max_violation`` the largest
    constraint violation (None where not finite), both dimensionless; ``tunables`` the physical values
    of all tunables at the result, ``free`` the names the step tuned; ``held`` the tunables held at
    other runs' results; ``timings`` wall times in s (:func:`mops.commands.runner.timings`).
    """

    name: str
    solver: str
    minmax: float | None
    max_violation: float | None
    feasible: bool
    tunables: dict[str, float]
    criteria: list[Criterion]
    failed_criteria: list[str] = field(default_factory=list)
    feas_tol: float = 1e-6
    nfev: int = 0
    success: bool = False
    status: str | None = None
    message: str = ""
    starts: list[Any] | None = None
    must_meet: bool = True
    setups: list[str] = field(default_factory=list)
    cases: list[str] = field(default_factory=list)
    free: list[str] = field(default_factory=list)
    start: Mapping[str, Any] | None = None
    timings: Mapping[str, Any] | None = None
    added_cases: dict[str, dict[str, float]] | None = None
    worst_case: Any = None
    held: Held = NOTHING_HELD
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> StepResult:
        """From a ``steps[i]`` entry (of any version of ``result.json`` or of the record)."""
        known = {"name", "solver", "minmax", "max_violation", "feasible", "tunables", "criteria", "failed_criteria",
                 "feas_tol", "nfev", "success", "message", "must_meet", "setups", "cases", "free", "held", *_OPTIONAL}
        return cls(
            d["name"], d["solver"], d.get("minmax"), d.get("max_violation"), bool(d.get("feasible")),
            {k: float(v) for k, v in d["tunables"].items()}, [Criterion.from_dict(c) for c in d["criteria"]],
            list(d.get("failed_criteria", [])), float(d.get("feas_tol", 1e-6)), int(d.get("nfev", 0)),
            bool(d.get("success")), d.get("status"), str(d.get("message", "")), d.get("starts"),
            bool(d.get("must_meet", True)), list(d.get("setups", [])), list(d.get("cases", [])),
            list(d.get("free", [])), d.get("start"), d.get("timings"), d.get("added_cases"), d.get("worst_case"),
            held_from_dict(d.get("held")), {k: v for k, v in d.items() if k not in known})

    def to_dict(self) -> dict[str, Any]:
        """The ``steps[i]`` entry of ``result.json``, keys in the file's order."""
        out = {"name": self.name, "solver": self.solver, "minmax": self.minmax, "max_violation": self.max_violation,
               "feasible": self.feasible, "failed_criteria": list(self.failed_criteria), "feas_tol": self.feas_tol,
               "nfev": self.nfev, "success": self.success, "status": self.status, "message": self.message,
               "starts": self.starts, "must_meet": self.must_meet, "setups": list(self.setups),
               "cases": list(self.cases), "free": list(self.free), "tunables": dict(self.tunables),
               "criteria": [c.to_dict() for c in self.criteria], "start": self.start, "timings": self.timings,
               "added_cases": self.added_cases, "worst_case": self.worst_case, "held": held_to_dict(self.held)}
        return {k: v for k, v in out.items() if v is not None or k not in _OPTIONAL} | self.extra


@dataclass(frozen=True)
class Perturbation:
    """Start values perturbed for a run (``mops run --perturb-starts REL --perturb-seed K``): each
    tunable's start multiplied by (1 + ``rel`` u), u uniform in [-1, 1], clipped into its bounds;
    ``starts`` the physical start values so made, by name."""

    rel: float
    seed: int
    starts: Mapping[str, float]

    def to_dict(self) -> dict[str, Any]:
        """``perturbation`` of ``result.json``."""
        return {"rel": self.rel, "seed": self.seed, "starts": dict(self.starts)}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Perturbation:
        """From ``perturbation`` of ``result.json`` (or of the record)."""
        return cls(float(d["rel"]), int(d["seed"]), {k: float(v) for k, v in d["starts"].items()})


@dataclass
class RunResult:
    """``result.json`` of a run: its name, the run file's ``sha256``, the ``machine`` it ran on (cores,
    load averages), the completed ``steps`` and, where the start values were perturbed, ``perturbation``."""

    run: str
    sha256: str | None
    steps: list[StepResult]
    machine: Mapping[str, Any] | None = None
    perturbation: Perturbation | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> RunResult:
        """From the content of a ``result.json`` of any version."""
        p = d.get("perturbation")
        return cls(str(d.get("run", "")), d.get("sha256"), [StepResult.from_dict(s) for s in d.get("steps", [])],
                   d.get("machine"), None if p is None else Perturbation.from_dict(p),
                   {k: v for k, v in d.items() if k not in {"run", "sha256", "machine", "steps", "perturbation"}})

    def to_dict(self) -> dict[str, Any]:
        """The content of ``result.json`` (``machine`` and ``perturbation`` only where known)."""
        out: dict[str, Any] = {"run": self.run, "sha256": self.sha256}
        if self.machine is not None:
            out["machine"] = self.machine
        out["steps"] = [s.to_dict() for s in self.steps]
        if self.perturbation is not None:
            out["perturbation"] = self.perturbation.to_dict()
        return out | self.extra
