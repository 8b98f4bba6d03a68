"""``mops robust``: a bracket [guaranteed, found] on each of a tuned design's criteria over the uncertain box.

*found* is the worst value a search of the box finds (a model in the box attains it); *guaranteed* is
the bound that no model in the box is worse than, from an upper bound of the structured singular value
(docs/robustness.md). The engine knows neither: a plug-in of kind ``robust`` (:mod:`mops.registry`)
declares which analysis function it covers and which criterion functions it bounds:

``robust`` plug-in
    an object with ``analysis`` (the analysis function as ``"module:name"``, as a run file names it),
    ``build(tunables, case, box, **analysis args) -> loop`` (the uncertain form of that analysis at a
    case over ``box``: parameter -> (low, high)) and ``bounds``: criterion function (``"module:name"``)
    -> bound function (``"module:name"``), ``bound(loop, **criterion args) -> mapping`` with ``found``,
    ``guaranteed`` (the criterion's unit), ``frequency`` [rad/s] (where the bound is tightest),
    ``perturbation`` (parameter -> physical value of the found worst model), ``certified`` and the curve
    of mu bounds ``t``, ``mu`` (line parameter [rad/s], bound [-]).

:func:`robust` applies every such bound to the criteria of a run folder's step at its tuned design, at
the step's first case with the box's parameters replaced; :func:`draw` plots the mu curves.
"""

from __future__ import annotations

import fnmatch
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mops import registry
from mops.core.cases import Case
from mops.core.functions import resolve_function
from mops.errors import MopsError
from mops.record.reader import RunFolder
from mops.commands.worst import select, uncertain_box

__all__ = ["RobustError", "RobustCriterion", "RobustOutcome", "robust", "draw", "table"]


class RobustError(MopsError, ValueError):
    """``mops robust`` cannot run: no uncertain box, or no criterion with a registered bound."""


@dataclass
class RobustCriterion:
    """One criterion's bracket: ``found`` (attained in the box) and ``guaranteed`` (no model in the box is
    worse), in ``unit``; ``gap`` = |found - guaranteed|; ``frequency`` [rad/s]; ``perturbation`` the found
    worst model's parameters; ``t``, ``mu`` the mu upper bounds along the region's boundary."""

    name: str
    unit: str
    found: float
    guaranteed: float
    frequency: float
    perturbation: dict[str, float]
    certified: bool
    t: list[float] = field(default_factory=list)
    mu: list[float] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def gap(self) -> float:
        return abs(self.found - self.guaranteed)


@dataclass
class RobustOutcome:
    """The brackets of a step's criteria (``criteria``), the box they hold over and the time taken [s]."""

    step: str
    case: str
    box: dict[str, tuple[float, float]]
    criteria: list[RobustCriterion]
    seconds: float

    def summary(self) -> dict[str, Any]:
        """The ``--json`` line: step, criteria (name, found, guaranteed, frequency), seconds."""
        return {"step": self.step,
                "criteria": [{"name": c.name, "found": c.found, "guaranteed": c.guaranteed, "frequency": c.frequency}
                             for c in self.criteria],
                "seconds": round(self.seconds, 3)}


def _plugins() -> list[Any]:
    return [registry.get("robust", n) for n in registry.names("robust")]


def robust(run_dir: str | Path, step: str | None = None, parameters: Sequence[str] | None = None,
           criteria: Sequence[str] | None = None) -> RobustOutcome:
    """Brackets on the criteria of a run folder's step (default the last completed) at its tuned design.

    Parameters
    ----------
    run_dir
        The run folder.
    step
        The step's name (default: the last completed).
    parameters
        Names or shell patterns of the uncertain box's parameters (default: the whole declared box).
    criteria
        Names or patterns (``setup.criterion`` or ``criterion``) of the criteria to bound (default every
        criterion a plug-in bounds).

    Returns
    -------
    RobustOutcome

    Raises
    ------
    NoSuchStep
        For a step the folder has not completed.
    RobustError
        Without an uncertain box, or when no criterion of the step has a registered bound.
    """
    start = time.perf_counter()
    folder = RunFolder(run_dir)
    done = folder.step(step)
    loaded = folder.load()  # as the run ran: the held values its steps recorded
    cfg = loaded.config
    box = uncertain_box(cfg)
    if not box:
        raise RobustError(f"{folder.path / 'run.yaml'} declares no uncertain box (uncertain: or uncertain_from:; "
                          "docs/robustness.md)")
    box = select(box, parameters) if parameters else box
    step_cfg = cfg.steps[done.index]
    case_name = loaded.case_names(step_cfg.cases)[0]
    base = loaded.cases[case_name]
    case = Case(base.name, {**base.params, **{n: 0.5 * (lo + hi) for n, (lo, hi) in box.items()}})
    plugins = {p.analysis: p for p in _plugins()}
    loops: dict[str, Any] = {}
    out: list[RobustCriterion] = []
    for setup in step_cfg.setups:
        for cname, crit in cfg.setups[setup].criteria.items():
            full = f"{setup}.{cname}"
            if criteria and not any(fnmatch.fnmatchcase(full, p) or fnmatch.fnmatchcase(cname, p) for p in criteria):
                continue
            analysis = cfg.analyses[crit.analysis]
            plugin = plugins.get(analysis.function)
            if plugin is None or crit.function not in plugin.bounds:
                continue
            t0 = time.perf_counter()
            if crit.analysis not in loops:
                args = {**analysis.args, **(step_cfg.analyses[crit.analysis].args
                                            if crit.analysis in step_cfg.analyses else {})}
                loops[crit.analysis] = plugin.build(done.values, case, box, **args)
            res = resolve_function(plugin.bounds[crit.function])(loops[crit.analysis], **crit.args)
            out.append(RobustCriterion(cname, crit.unit or "", float(res["found"]), float(res["guaranteed"]),
                                       float(res["frequency"]), dict(res["perturbation"]), bool(res["certified"]),
                                       [float(x) for x in res["t"]], [float(x) for x in res["mu"]],
                                       time.perf_counter() - t0))
    if not out:
        raise RobustError(f"no criterion of step {done.name!r} has a registered robustness bound "
                          f"(robust plug-ins cover: {', '.join(plugins) or 'none'})")
    return RobustOutcome(done.name, case_name, box, out, time.perf_counter() - start)


def draw(outcome: RobustOutcome, out_dir: str | Path) -> list[Path]:
    """One PNG per criterion, ``robust_<step>_<criterion>.png`` in ``out_dir``: the mu upper bounds along
    the region's boundary at the guaranteed value, against the line parameter (|s| or Im s, rad/s)."""
    import matplotlib  # noqa: PLC0415 - drawing only

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for c in outcome.criteria:
        t, mu = np.asarray(c.t), np.asarray(c.mu)
        keep = (t > 0) & np.isfinite(t)
        fig, ax = plt.subplots(figsize=(6.4, 3.6))
        ax.semilogx(t[keep], mu[keep], ".-", lw=1, ms=3, label="mu upper bound (each point)")
        ax.axhline(1.0, color="k", lw=0.8, ls="--")
        ax.axvline(c.frequency, color="C3", lw=0.8, ls=":", label=f"critical {c.frequency:.3g} rad/s")
        ax.set_xlabel("|s| along the region's boundary [rad/s]")
        ax.set_ylabel("mu [-]")
        ax.set_title(f"{outcome.step} {c.name}: guaranteed {c.guaranteed:.4g}, found {c.found:.4g} {c.unit}")
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        path = out / f"robust_{outcome.step}_{c.name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(path)
    return files


def table(outcome: RobustOutcome) -> str:
    """The brackets as text lines (for the terminal)."""
    lines = [f"step {outcome.step} at case {outcome.case}, box of {len(outcome.box)} parameters, "
             f"{outcome.seconds:.1f} s"]
    for c in outcome.criteria:
        worst = ", ".join(f"{k}={v:.4g}" for k, v in c.perturbation.items())
        lines.append(f"  {c.name:<8} guaranteed {c.guaranteed:.5g}  found {c.found:.5g}  gap {c.gap:.3g} {c.unit}  "
                     f"critical {c.frequency:.4g} rad/s{'' if c.certified else '  (NOT certified)'}"
                     f"  ({c.seconds:.1f} s)")
        lines.append(f"           found at {worst}")
    return "\n".join(lines)

