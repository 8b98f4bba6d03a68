"""The normal-model assessment of a run's final design (thesis Sec. 6.7, eq. 6.8).

The run file's ``assessment:`` block (docs/assess.md, docs/run-file.md) names a Monte Carlo analysis of
the run, the risk quantities with their limits, sides and probabilities, the probabilities to estimate
and the statistic functions (``"module:name"``, resolved as criteria are). :func:`assess` flies the
block's landings of a seed the run did not tune with at the design of the last completed step, through
the machinery of :func:`mops.record.reader.evaluate_design` (the statistics are the criteria of a set-up made
from the block), and judges each quantity by its normal-model limit (thesis eq. 6.8), the GPD tail
limit with its interval shown beside. For every quantity it ranks the landings by their margin to the
limit in sample standard deviations and re-simulates the closest ones from their (seed, index) with
the block's ``log`` signals. :func:`mops.commands.assess.files.write` puts the table of limits (markdown and
JSON), the failed landings, the closest landings and the figures into ``RUN_DIR/assess/``: the exceedance
panels (:mod:`mops.commands.assess.figure`), the touchdowns and the time histories by the views set-ups
register (:mod:`mops.registry`).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from mops.commands.assess.folder import AssessError, assessed, say
from mops.engine.evaluation import AnalysisFailure
from mops.record.reader import Reevaluation, evaluate_design
from mops.runfile import (ADDED, AssessmentConfig, AssessQuantityConfig, CriterionConfig, LoadedRun, SetupConfig,
                          StepAnalysisConfig, StepConfig, tuning_seeds)

__all__ = ["Assessment", "assess", "margins"]

SETUP = "assessment"  # the set-up made from the block (its statistics as passive criteria)


@dataclass
class Assessment:
    """The outcome of :func:`assess`: ``summary`` (the ``--json`` line), ``rows`` (the table of limits,
    one per quantity), ``probabilities`` (name -> estimate), ``failed`` and ``closest`` landings as
    (seed, index) with values, ``result`` (the analysis result) and ``histories`` (quantity -> the
    re-simulated closest landings), ``seconds`` per stage."""

    run: str
    step: str
    case: str
    seed: int
    landings: int
    design: dict[str, float]
    rows: list[dict[str, Any]]
    probabilities: dict[str, dict[str, Any]]
    failed: list[dict[str, int]]
    closest: dict[str, list[dict[str, Any]]]
    result: Any = field(repr=False)
    block: AssessmentConfig = field(repr=False)
    function: str = ""  # the analysis's "module:name" (its registered view draws the touchdowns)
    histories: dict[str, Any] = field(default_factory=dict, repr=False)
    seconds: dict[str, float] = field(default_factory=dict)
    subset: dict[str, dict[str, Any]] = field(default_factory=dict, repr=False)  # rows of assess_subset, drawn beside

    @property
    def passed(self) -> bool:
        """Every quantity within its limit (normal model) and no failed landing."""
        return not self.failed and all(r["met"] for r in self.rows)

    @property
    def summary(self) -> dict[str, Any]:
        """``landings``, ``seed``, ``failed`` (count), ``lim_<quantity>`` (normal-model limit),
        ``p_<probability>`` and ``pass``."""
        return {"landings": self.landings, "seed": self.seed, "failed": len(self.failed),
                **{f"lim_{r['quantity']}": r["normal"] for r in self.rows},
                **{f"p_{n}": p["estimate"] for n, p in self.probabilities.items()}, "pass": self.passed}



def _statistic(block: AssessmentConfig, kind: str, args: Mapping[str, Any], unit: str,
               description: str) -> CriterionConfig:
    return CriterionConfig(analysis=block.analysis, function=getattr(block.statistics, kind),
                           args={**args, **block.statistics.args.get(kind, {})},
                           unit=unit, role="passive", description=description)



def _criteria(block: AssessmentConfig) -> dict[str, CriterionConfig]:
    """The block's statistics as passive criteria: per quantity the normal and tail limits and the
    standard deviation, per probability its estimate, and the failed share."""
    out = {}
    for name, q in block.quantities.items():
        at = {"name": q.sample, "probability": q.probability, "side": q.side}
        out[f"{name}.normal"] = _statistic(block, "limit", at, q.unit, f"{q.description}: normal-model limit")
        out[f"{name}.gpd"] = _statistic(block, "tail", at, q.unit, f"{q.description}: GPD tail limit")
        out[f"{name}.sd"] = _statistic(block, "stdev", {"name": q.sample}, q.unit, f"{q.description}: sample sd")
        out[f"{name}.p_limit"] = _statistic(block, "exceedance", {"name": q.sample, "limit": q.limit, "side": q.side},
                                            "-", f"{q.description}: probability of passing the limit (normal)")
    for name, p in block.probabilities.items():
        out[f"p.{name}"] = _statistic(block, "exceedance", {"name": p.sample, "limit": p.value, "side": p.side}, "-",
                                      p.description)
    first = next(iter(block.quantities.values()))
    out["failed"] = _statistic(block, "failed", {"name": first.sample}, "-", "share of failed landings")
    return out



def _evaluate(loaded: LoadedRun, block: AssessmentConfig, design: Mapping[str, float], case: str,
              args: Mapping[str, Any], criteria: Mapping[str, CriterionConfig]) -> Reevaluation:
    """The block's analysis with ``args`` over its own, and ``criteria`` on it, at ``design`` on ``case``."""
    step = StepConfig(name=SETUP, setups=[SETUP], cases=[case],
                      analyses={block.analysis: StepAnalysisConfig(args={**block.args, **args})})
    config = loaded.config.model_copy(update={"setups": {SETUP: SetupConfig(tunables=[], criteria=dict(criteria))},
                                              "steps": [step]})
    return evaluate_design(dataclasses.replace(loaded, config=config), design, 0)



def _values(results: Reevaluation) -> dict[str, float | None]:
    return {c.name: c.value for c in results.criteria}



def _failed_mask(result: Any, samples: list[str]) -> np.ndarray:
    bad = np.zeros(len(np.asarray(result[samples[0]])), dtype=bool)
    if getattr(result, "failed", None) is not None:
        bad |= np.asarray(result.failed, dtype=bool)
    for s in samples:
        bad |= ~np.isfinite(np.asarray(result[s], dtype=float))
    return bad



def margins(values: np.ndarray, q: AssessQuantityConfig, sd: float) -> np.ndarray:
    """Margin of each value to the quantity's limit in sample standard deviations (negative beyond it)."""
    gap = q.limit - values if q.side == "upper" else values - q.limit
    return gap / sd if sd > 0 else np.where(gap >= 0, np.inf, -np.inf)



def _interval(block: AssessmentConfig, result: Any, q: AssessQuantityConfig) -> list[float] | None:
    try:
        lo, hi = block.statistics.call("tail_interval", result, q.sample, probability=q.probability, side=q.side)
    except (ValueError, RuntimeError):
        return None
    return [float(lo), float(hi)]



def assess(run_dir: str | Path, *, landings: int | None = None, seed: int | None = None,
           allow_tuning_seed: bool = False, histories: bool = True, stream: TextIO | None = sys.stderr) -> Assessment:
    """Assess the final design of a run folder on Monte Carlo landings (module doc).

    Parameters
    ----------
    run_dir
        The run folder (``run.yaml`` with an ``assessment:`` block, and a completed step).
    landings
        Landings to fly; default the block's ``landings``.
    seed
        The Monte Carlo seed; default the block's ``seed``. A seed the run tunes with is refused
        unless ``allow_tuning_seed``.
    histories
        Re-simulate the closest landings of each quantity (``closest`` of the block) with its ``log``.
    stream
        Where progress lines go (None: nowhere).

    Returns
    -------
    Assessment
    """
    folder, loaded, block = assessed(run_dir)
    done = folder.step(-1)
    seed = block.seed if seed is None else int(seed)
    used = tuning_seeds(loaded.config, block.analysis)
    if seed in used and not allow_tuning_seed:
        raise AssessError(f"seed {seed} is a seed the run tuned {block.analysis!r} with ({sorted(used)}): the "
                          "assessment needs landings the run has not seen; give another --seed, or "
                          "--allow-tuning-seed to assess on the tuning landings anyway")
    n = block.landings if landings is None else int(landings)
    if n < 2:
        raise AssessError(f"--landings must be at least 2, not {n}")
    added = {c: p for s in folder.steps for c, p in (s.added_cases or {}).items()}
    loaded = loaded.with_cases(added, ADDED)
    case = block.case or loaded.case_names(loaded.config.steps[done.index].cases)[0]
    design = done.values
    t0 = time.perf_counter()
    say(stream, f"{n} landings of seed {seed} at the design of step {done.name!r} on case {case} ...")
    ev = _evaluate(loaded, block, design, case, {"n": n, "seed": seed}, _criteria(block))
    result = ev.results[(block.analysis, case)]
    if isinstance(result, AnalysisFailure):
        raise AssessError(f"analysis {block.analysis!r} failed at the design: {result.error}")
    seconds = {"landings": time.perf_counter() - t0}
    say(stream, f"flown in {seconds['landings']:.1f} s")
    stats = _values(ev)
    samples = list(dict.fromkeys([q.sample for q in block.quantities.values()]
                                 + [p.sample for p in block.probabilities.values()]))
    bad = _failed_mask(result, samples)
    rows, closest = [], {}
    for name, q in block.quantities.items():
        lim, sd = stats[f"{name}.normal"], stats[f"{name}.sd"]
        met = lim is not None and (lim <= q.limit if q.side == "upper" else lim >= q.limit)
        values = np.asarray(result[q.sample], dtype=float)
        valid = np.flatnonzero(~bad)
        m = margins(values[valid], q, sd) if sd is not None else np.full(valid.size, np.nan)
        order = valid[np.argsort(m, kind="stable")][: block.closest]
        closest[name] = [{"seed": seed, "index": int(i), "value": float(values[i]),
                          "margin_sd": float(margins(values[i : i + 1], q, sd)[0]) if sd is not None else None}
                         for i in order]
        rows.append({"quantity": name, "sample": q.sample, "description": q.description, "unit": q.unit,
                     "side": q.side, "limit": q.limit, "probability": q.probability, "normal": lim,
                     "gpd": stats[f"{name}.gpd"], "gpd_interval": _interval(block, result, q), "sd": sd,
                     "p_limit": stats[f"{name}.p_limit"], "met": bool(met),
                     "beyond": int(np.sum(values[valid] > q.limit if q.side == "upper" else values[valid] < q.limit))})
    probabilities = {name: {"sample": p.sample, "value": p.value, "side": p.side, "unit": p.unit,
                            "description": p.description, "estimate": stats[f"p.{name}"]}
                     for name, p in block.probabilities.items()}
    failed = [{"seed": seed, "index": int(i)} for i in np.flatnonzero(bad)]
    out = Assessment(loaded.config.run, done.name, case, seed, n, dict(design), rows, probabilities, failed, closest,
                     result, block, loaded.config.analyses[block.analysis].function, seconds=seconds)
    if histories and block.closest:
        t1 = time.perf_counter()
        one = {"failed": _criteria(block)["failed"]}
        for name, picked in closest.items():
            if not picked:
                continue
            idx = [p["index"] for p in picked]
            say(stream, f"re-simulating the {len(idx)} landings of {name} closest to its limit ...")
            again = _evaluate(loaded, block, design, case, {"seed": seed, "indices": idx, "log": list(block.log)}, one)
            out.histories[name] = hist = again.results[(block.analysis, case)]
            sample = block.quantities[name].sample
            if not isinstance(hist, AnalysisFailure):
                redo = np.asarray(hist[sample], dtype=float)
                for p, v in zip(picked, redo, strict=True):
                    p["reproduced"] = bool(v == p["value"])
        out.seconds["histories"] = time.perf_counter() - t1
    return out
