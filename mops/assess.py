"""``mops assess RUN_DIR``: the certification assessment of a run's final design (thesis Sec. 6.7, Fig. 6.18).

The run file's ``assessment:`` block (docs/assess.md, docs/run-file.md) names a Monte Carlo analysis of
the run, the risk quantities with their limits, sides and probabilities, the probabilities to estimate
and the statistic functions (``"module:name"``, resolved as criteria are). :func:`assess` flies the
block's landings of a seed the run did not tune with at the design of the last completed step, through
the machinery of :func:`mops.record.evaluate_design` (the statistics are the criteria of a set-up made
from the block), and judges each quantity by its normal-model limit (thesis eq. 6.8), the GPD tail
limit with its interval shown beside. For every quantity it ranks the landings by their margin to the
limit in sample standard deviations and re-simulates the closest ones from their (seed, index) with
the block's ``log`` signals. :func:`write` puts the table of limits (markdown and JSON), the failed
landings, the closest landings and the figures into ``RUN_DIR/assess/``: the exceedance panels drawn
here, the touchdowns and the time histories by the views set-ups register (:mod:`mops.registry`).

The analysis result must give ``result[sample]`` (one value per landing, landings 0 .. n - 1 of the
seed) and, where it flags them, ``result.failed``; this module imports nothing from ``criteria``,
``models`` or ``setups``.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from mops.config import (ADDED, AssessmentConfig, AssessQuantityConfig, CriterionConfig, LoadedRun, SetupConfig,
                         StepAnalysisConfig, StepConfig, load_run, tuning_seeds)
from mops.errors import MopsError
from mops.evaluation import AnalysisFailure
from mops.explore import view_for
from mops.record import Reevaluation, RunFolder, evaluate_design

__all__ = ["AssessError", "Assessment", "assess", "write", "exceedance_figure", "margins", "limits_table",
           "closest_table"]

SETUP = "assessment"  # the set-up made from the block (its statistics as passive criteria)
GRID = 200  # points of the normal model's exceedance line


class AssessError(MopsError, ValueError):
    """The assessment cannot run: no ``assessment:`` block, the run's own seed, no completed step."""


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


def _say(stream: TextIO | None, text: str) -> None:
    if stream is not None:
        print(f"assess: {text}", file=stream, flush=True)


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
    folder = RunFolder(run_dir)
    loaded = load_run(folder.path / "run.yaml")
    block = loaded.config.assessment
    if block is None:
        raise AssessError(f"{folder.path / 'run.yaml'} declares no assessment: block (docs/assess.md)")
    if not folder.steps:
        raise AssessError(f"{folder.path}: no completed step, no design to assess")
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
    _say(stream, f"{n} landings of seed {seed} at the design of step {done.name!r} on case {case} ...")
    ev = _evaluate(loaded, block, design, case, {"n": n, "seed": seed}, _criteria(block))
    result = ev.results[(block.analysis, case)]
    if isinstance(result, AnalysisFailure):
        raise AssessError(f"analysis {block.analysis!r} failed at the design: {result.error}")
    seconds = {"landings": time.perf_counter() - t0}
    _say(stream, f"flown in {seconds['landings']:.1f} s")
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
            _say(stream, f"re-simulating the {len(idx)} landings of {name} closest to its limit ...")
            again = _evaluate(loaded, block, design, case, {"seed": seed, "indices": idx, "log": list(block.log)}, one)
            out.histories[name] = hist = again.results[(block.analysis, case)]
            sample = block.quantities[name].sample
            if not isinstance(hist, AnalysisFailure):
                redo = np.asarray(hist[sample], dtype=float)
                for p, v in zip(picked, redo, strict=True):
                    p["reproduced"] = bool(v == p["value"])
        out.seconds["histories"] = time.perf_counter() - t1
    return out


# ----------------------------------------------------------------------------------------------
# figures and files


def _panel(ax: Any, block: AssessmentConfig, result: Any, row: Mapping[str, Any]) -> None:
    """One exceedance panel (thesis Fig. 6.18): P(X > x) (P(X < x) for a lower limit) against x, log
    scale, the empirical curve, the normal model, the forbidden region, the limit, the probability line."""
    q = block.quantities[row["quantity"]]
    x = np.asarray(result[q.sample], dtype=float)
    x = x[np.isfinite(x)]
    upper = q.side == "upper"
    xs, lp = block.statistics.call("curve", x if upper else -x)
    xs = xs if upper else -xs
    sign = ">" if upper else "<"
    ax.plot(xs, 10.0**lp, ".", ms=2, label=f"P({q.sample} {sign} x), {x.size} landings", gid="empirical")
    marks = [v for v in (row["normal"], row["gpd"], q.limit) if v is not None and np.isfinite(v)]
    lo, hi = min(x.min(), *marks), max(x.max(), *marks)
    pad = 0.08 * (hi - lo) or 1.0
    grid = np.linspace(lo - pad, hi + pad, GRID)
    ax.plot(grid, [block.statistics.call("exceedance", result, q.sample, limit=float(g), side=q.side) for g in grid],
            "-", lw=1,
            label="normal model", gid="normal_model")
    region = (q.limit, hi + pad) if upper else (lo - pad, q.limit)
    ax.axvspan(*region, color="r", alpha=0.12, label=f"forbidden ({sign} {q.limit:g} {q.unit})", gid="forbidden")
    ax.axvline(q.limit, color="r", lw=1.2, label=f"limit {q.limit:g} {q.unit}", gid="limit")
    ax.axhline(q.probability, color="k", ls=":", lw=1, label=f"P = {q.probability:g}", gid="probability")
    if row["normal"] is not None:
        ax.axvline(row["normal"], color="C1", ls="--", lw=1, label=f"normal limit {row['normal']:.4g} {q.unit}",
                   gid="normal_limit")
    if row["gpd"] is not None:
        iv = row["gpd_interval"]
        text = f"GPD limit {row['gpd']:.4g}" + (f" [{iv[0]:.4g}, {iv[1]:.4g}]" if iv else "")
        ax.axvline(row["gpd"], color="C2", ls="-.", lw=1, label=text, gid="gpd_limit")
        if iv:
            ax.axvspan(iv[0], iv[1], color="C2", alpha=0.12, gid="gpd_interval")
    ax.set_yscale("log")
    ax.set(xlabel=f"{q.description or q.sample} [{q.unit}]", ylabel=f"P({q.sample} {sign} x) [-]",
           ylim=(q.probability / 10.0, 1.5), xlim=(lo - pad, hi + pad),
           title=f"{row['quantity']}: {'met' if row['met'] else 'NOT MET'}")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=6, loc="lower left" if upper else "lower right")


def exceedance_figure(assessment: Assessment) -> Any:
    """The exceedance panels of every quantity in one figure (thesis Fig. 6.18)."""
    import matplotlib.pyplot as plt

    k = len(assessment.rows)
    cols = 2 if k > 1 else 1
    rows = -(-k // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.0 * cols, 4.2 * rows), layout="constrained", squeeze=False)
    for ax, row in zip(axes.flat, assessment.rows):
        _panel(ax, assessment.block, assessment.result, row)
    for ax in list(axes.flat)[k:]:
        ax.set_visible(False)
    fig.suptitle(f"{assessment.run}: {assessment.landings} landings, seed {assessment.seed}, step {assessment.step}",
                 fontsize=10)
    return fig


def _num(v: Any, fmt: str = ".4g") -> str:
    return "-" if v is None else format(v, fmt)


def limits_table(a: Assessment) -> str:
    """The table of limits (markdown): per quantity its limit, the normal-model limit that decides and
    the GPD tail limit with its interval beside; then the estimated probabilities."""
    lines = [f"# Assessment of {a.run}: {a.landings} landings, seed {a.seed}, step {a.step}, case {a.case}", "",
             f"Failed landings: {len(a.failed)}. Verdict: {'PASS' if a.passed else 'FAIL'}.", "",
             "| quantity | limit | side | probability | normal-model limit (decides) | GPD tail limit | GPD 90 % "
             "interval | P(beyond limit), normal | landings beyond | met |", "|---" * 10 + "|"]
    for r in a.rows:
        iv = r["gpd_interval"]
        lines.append(f"| {r['quantity']} ({r['description']}) | {r['limit']:g} {r['unit']} | {r['side']} | "
                     f"{r['probability']:g} | {_num(r['normal'])} | {_num(r['gpd'])} | "
                     f"{f'{iv[0]:.4g} .. {iv[1]:.4g}' if iv else '-'} | {_num(r['p_limit'], '.3g')} | {r['beyond']} | "
                     f"{'yes' if r['met'] else 'NO'} |")
    if a.probabilities:
        lines += ["", "| probability | estimate (normal model) | log10 |", "|---|---|---|"]
        for name, p in a.probabilities.items():
            e = p["estimate"]
            lg = f"{np.log10(e):.2f}" if e is not None and e > 0 else "-"
            sign = ">" if p["side"] == "upper" else "<"
            lines.append(f"| {name}: P({p['sample']} {sign} {p['value']:g} {p['unit']}) "
                         f"| {_num(e, '.3g')} | {lg} |")
    return "\n".join(lines) + "\n"


def closest_table(a: Assessment) -> str:
    """Per quantity the landings closest to its limit, by (seed, index), margin in sample sd."""
    lines = [f"# Landings closest to each limit ({a.run}, seed {a.seed})", ""]
    for r in a.rows:
        lines += [f"## {r['quantity']} (limit {r['limit']:g} {r['unit']}, {r['side']})", "",
                  "| seed | index | value | margin [sd] | re-simulated alike |", "|---|---|---|---|---|"]
        for p in a.closest[r["quantity"]]:
            same = p.get("reproduced")
            lines.append(f"| {p['seed']} | {p['index']} | {p['value']:.5g} | {_num(p['margin_sd'], '.3f')} | "
                         f"{'-' if same is None else 'yes' if same else 'NO'} |")
        lines.append("")
    return "\n".join(lines)


def write(a: Assessment, run_dir: str | Path) -> list[Path]:
    """Write ``assess/`` (module doc) and return the files written."""
    import matplotlib.pyplot as plt

    out = Path(run_dir) / "assess"
    out.mkdir(exist_ok=True)
    files = []

    def put(name: str, text: str) -> None:
        (out / name).write_text(text)
        files.append(out / name)

    def save(name: str, fig: Any) -> None:
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        files.append(out / name)

    put("limits.md", limits_table(a))
    put("limits.json", json.dumps({"run": a.run, "step": a.step, "case": a.case, "design": a.design,
                                   "summary": a.summary, "quantities": a.rows, "probabilities": a.probabilities,
                                   "seconds": a.seconds}, indent=1) + "\n")
    put("failed.json", json.dumps(a.failed) + "\n")
    put("closest.md", closest_table(a))
    put("closest.json", json.dumps(a.closest, indent=1) + "\n")
    save("exceedance.png", exceedance_figure(a))
    save("touchdowns.png", view_for(a.result, a.function)(a.result))
    for name, hist in a.histories.items():
        fig = view_for(hist)(hist)
        fig.suptitle(f"{name}: the {len(a.closest[name])} landings closest to its limit (seed {a.seed})", fontsize=10)
        save(f"closest_{name}.png", fig)
    return files
