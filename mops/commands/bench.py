"""``mops bench minmax``: the solvers on the standard minimax problems, and the engine's overhead.

Solvers: per problem the error to f* and the calls of ``objectives`` for ``sqp``, ``pattern`` and, in
the same run, plain SciPy SLSQP on the epigraph form (the baseline). Overhead: a run of
3 set-ups x 4 cases x 20 criteria with trivial analyses, evaluated in-process with the on-disk
recorder; the median time per evaluation (target: under 1 ms).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["minmax", "engine_overhead_ms", "trivial_analysis", "trivial_criterion"]


def trivial_analysis(tunables: dict[str, float], case: Any) -> dict[str, float]:
    """An analysis that costs nothing: the tunables, scaled by the case parameter ``k``."""
    k = case.params["k"]
    return {n: k * v for n, v in tunables.items()}


def trivial_criterion(result: dict[str, float], *, name: str, offset: float) -> float:
    """A criterion that costs nothing: one entry of the result plus an offset."""
    return result[name] + offset


def _overhead_run_text(n_setups: int = 3, n_cases: int = 4, n_criteria: int = 20) -> str:
    lines = ["run: overhead", "modules: [mops.commands.bench]", "tunables:"]
    for s in range(n_setups):
        lines.append(f"  t{s}: {{start: 1.0, lower: 0.1, upper: 10.0, unit: '-'}}")
    lines.append("cases:")
    lines.append(f"  fam: {{grid: {{k: {{linspace: [1.0, 2.0, {n_cases}]}}}}}}")
    lines.append("analyses:")
    for s in range(n_setups):
        lines.append(f"  a{s}: {{function: 'mops.commands.bench:trivial_analysis'}}")
    lines.append("setups:")
    roles = ["objective", "inequality", "passive", "objective"]
    for s in range(n_setups):
        lines += [f"  s{s}:", f"    tunables: [t{s}]", "    criteria:"]
        for c in range(n_criteria):
            lines.append(f"      c{c}: {{analysis: a{s}, function: 'mops.commands.bench:trivial_criterion', "
                         f"args: {{name: t{s}, offset: {c / 10}}}, unit: '-', good_high: 5.0, bad_high: 20.0, "
                         f"role: {roles[c % 4]}}}")
    lines.append("steps:")
    lines.append(f"  - {{name: all, setups: [{', '.join(f's{s}' for s in range(n_setups))}]}}")
    return "\n".join(lines) + "\n"


def engine_overhead_ms(n_evals: int = 300, repeats: int = 5) -> dict[str, float]:
    """Median time per evaluation [ms] of the evaluator plus on-disk recorder on the trivial run."""
    from mops.runfile import load_run
    from mops.engine.evaluation import Evaluator
    from mops.engine.problem import build_step
    from mops.record.recorder import Recorder

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "overhead.yaml"
        path.write_text(_overhead_run_text())
        loaded = load_run(path)
        start = {n: t.start for n, t in loaded.config.tunables.items()}
        problem = build_step(loaded, 0, start)
        rng = np.random.default_rng(0)
        per_eval = []
        for r in range(repeats):
            rec = Recorder(Path(tmp) / f"h{r}.sqlite", run="overhead", sha256=loaded.sha256)
            ev = Evaluator(problem, on_evaluation=lambda e, p=problem, rec=rec: rec.record(p, e))
            zs = rng.uniform(0, 1, size=(n_evals, len(problem.space.free)))
            t0 = time.perf_counter()
            for z in zs:
                ev.at(z)
            per_eval.append((time.perf_counter() - t0) / n_evals * 1e3)
            rec.close()
        return {"overhead_ms": float(np.median(per_eval)), "overhead_criteria": len(problem.criteria)}


def minmax(argv: list[str]) -> dict[str, Any]:
    """Benchmark ``mops bench minmax``: solver comparison and engine overhead; prints a table on stderr.

    The ``--json`` line holds per method (``sqp``, ``pattern``, ``baseline`` = plain SciPy SLSQP on the
    epigraph form) ``solved``, ``problems`` and ``evaluations``, whether sqp solves every problem the
    baseline solves (``sqp_covers_baseline``) in fewer evaluations in total, the problems' sources and
    the per-problem rows.
    """
    from mops.solvers.testproblems import SOURCES, compare_solvers

    p = argparse.ArgumentParser(prog="mops bench minmax")
    p.add_argument("--skip-overhead", action="store_true")
    a = p.parse_args(argv)
    cmp = compare_solvers()
    err = sys.stderr
    err.write(f"{'problem':<16}{'n':>3} {'f*':>11} | {'sqp err':>9} {'calls':>6} | {'pattern err':>11} {'calls':>6} | "
              f"{'SLSQP err':>9} {'calls':>6}\n")
    for r in cmp["rows"]:
        err.write(f"{r['problem']:<16}{r['n']:>3} {r['fstar']:>11.5g} | {r['sqp_error']:>9.2e} {r['sqp_calls']:>6} | "
                  f"{r['pattern_error']:>11.2e} {r['pattern_calls']:>6} | "
                  f"{r['baseline_error']:>9.2e} {r['baseline_calls']:>6}\n")
    m = cmp["methods"]
    err.write("solved: " + "; ".join(f"{k} {v['solved']}/{v['problems']} in {v['evaluations']} calls"
                                     for k, v in m.items()) + " (baseline: plain SLSQP on the epigraph form)\n")
    missed = [r["problem"] for r in cmp["rows"] if r["baseline_solved"] and not r["sqp_solved"]]
    out: dict[str, Any] = {"methods": m, "problems": cmp["problems"], "sqp_covers_baseline": not missed,
                           "sqp_missed": missed,
                           "sqp_fewer_evaluations": m["sqp"]["evaluations"] < m["baseline"]["evaluations"]}
    if not a.skip_overhead:
        out.update(engine_overhead_ms())
        err.write(f"engine overhead: {out['overhead_ms']:.3f} ms per evaluation "
                  f"({out['overhead_criteria']} criteria, in-process, on-disk recorder; target < 1 ms)\n")
    out["sources"] = SOURCES
    out["rows"] = cmp["rows"]
    return out
